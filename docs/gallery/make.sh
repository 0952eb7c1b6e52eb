#!/bin/sh
# Regenerates the README's gallery: `sh docs/gallery/make.sh` from the
# project's root, after `cargo build --release`.
set -e
tpps=target/release/tpps
out=docs/gallery
size="--width 480 --height 360 --samples 2"
for f in tetrahedron prism hexahedron pyramid cylinder-sector twisted-prism \
         cylinder cone pillow ball torus-sector; do
    $tpps render examples/$f.tpps -o $out/$f.png $size
done
$tpps render examples/hexahedron.tpps -o $out/hexahedron-edges.png $size --edges
$tpps render examples/hexahedron.tpps -o $out/hexahedron-faces.png $size --shade faces
for f in cylinder-sector torus-sector ball; do
    $tpps render examples/$f.tpps -o $out/$f-paper.png $size --method paper
done
$tpps render examples/cylinder-sector.tpps -o $out/cylinder-sector-paper-iterations.png \
    $size --method paper --shade iterations
$tpps render examples/ball.tpps -o $out/ball-section.png $size --section "z = 0.5"
$tpps render examples/twisted-prism.tpps -o $out/twisted-prism-section.png $size \
    --section "x + z = 2.3"
$tpps render examples/torus-sector.tpps -o $out/torus-sector-section.png $size \
    --section "z = 0.2"
$tpps render examples/twisted-prism.tpps -o $out/twisted-prism-turntable.gif \
    --width 240 --height 180 --turntable 36
$tpps export examples/torus-sector.tpps -o /tmp/tpps-gallery-torus.stl --resolution 24 \
    --preview $out/torus-sector-mesh.png --width 480 --height 360
$tpps render examples/scenes/pavilion.tpps -o $out/pavilion.png $size
$tpps render examples/scenes/pavilion.tpps -o $out/pavilion-faces.png $size --shade faces
$tpps render examples/scenes/stair.tpps -o $out/stair.png $size
$tpps render examples/scenes/hall.tpps -o $out/hall.png $size
$tpps render examples/scenes/bolted-joint.tpps -o $out/bolted-joint.png $size
# The page screenshot (docs/gallery/page.png) is the picture the page test reads back
# from headless Chromium: cargo test page && cp target/page-screenshot.png docs/gallery/page.png
# (and docs/gallery/page-scene.png, the stair's page cut at x = 0.6: cp
# target/page-scene-screenshot.png docs/gallery/page-scene.png)
