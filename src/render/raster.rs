//! Exported mesh → image: a z-buffered rasteriser with flat Lambert shading
//! and the triangles' edges drawn, through the renderers' camera, so a mesh
//! can be seen (and checked) beside the ray-cast solid it came from.

use super::camera::Camera;
use super::shading::{shade, Hit, Style};
use super::{to_byte, Image, RenderOptions};
use crate::geom::DVec3;
use crate::mesh::Mesh;

/// How dark an edge line is, as a fraction of the face's colour.
const EDGE_SHADE: f64 = 0.45;
/// Edge lines are this wide, in pixels.
const EDGE_WIDTH: f64 = 0.75;

/// Draws `mesh` as `camera` sees it; `edges` draws each triangle's outline.
pub fn rasterize(mesh: &Mesh, camera: &Camera, style: &Style, edges: bool) -> Image {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let frame = camera.frame();
    let lights = style.lights(&frame);
    let options = RenderOptions {
        style: *style,
        ..RenderOptions::default()
    };
    let mut depth = vec![f64::INFINITY; w * h];
    let mut rgb = vec![DVec3::from(style.background); w * h];
    // Screen position and 1/z of every vertex (None behind the eye).
    let screen: Vec<Option<(f64, f64, f64)>> = mesh
        .positions
        .iter()
        .map(|&p| {
            let (x, y) = camera.project(p)?;
            Some((x, y, 1.0 / (p - camera.eye).dot(frame.forward)))
        })
        .collect();
    for t in &mesh.triangles {
        let [Some(a), Some(b), Some(c)] = t.vertices.map(|v| screen[v as usize]) else {
            continue;
        };
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area.abs() < 1e-12 {
            continue;
        }
        let p = t.vertices.map(|v| mesh.positions[v as usize]);
        let mut normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        if normal.dot(p[0] - camera.eye) > 0.0 {
            normal = -normal;
        }
        let hit = Hit {
            face: Some(0),
            normal,
            ..Hit::MISS
        };
        let color = shade(&hit, &lights, &options);
        // The pixel distance to each edge per unit of its barycentric weight.
        let lengths =
            [(b, c), (c, a), (a, b)].map(|(u, v)| ((u.0 - v.0).hypot(u.1 - v.1)).max(1e-12));
        let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as usize;
        let x1 = (a.0.max(b.0).max(c.0).ceil() as usize).min(w);
        let y0 = a.1.min(b.1).min(c.1).floor().max(0.0) as usize;
        let y1 = (a.1.max(b.1).max(c.1).ceil() as usize).min(h);
        for r in y0..y1 {
            for col in x0..x1 {
                let (x, y) = (col as f64 + 0.5, r as f64 + 0.5);
                let l = [
                    ((b.0 - x) * (c.1 - y) - (b.1 - y) * (c.0 - x)) / area,
                    ((c.0 - x) * (a.1 - y) - (c.1 - y) * (a.0 - x)) / area,
                ];
                let bary = [l[0], l[1], 1.0 - l[0] - l[1]];
                if bary.iter().any(|&l| l < 0.0) {
                    continue;
                }
                // 1/z is linear on the screen.
                let z = 1.0 / (bary[0] * a.2 + bary[1] * b.2 + bary[2] * c.2);
                let i = r * w + col;
                if z >= depth[i] {
                    continue;
                }
                depth[i] = z;
                // Distance to the nearest edge in pixels: weight × the
                // triangle's height over that edge.
                let near_edge = (0..3).any(|k| bary[k] * area.abs() / lengths[k] < EDGE_WIDTH);
                rgb[i] = if edges && near_edge {
                    color * EDGE_SHADE
                } else {
                    color
                };
            }
        }
    }
    let rgba = rgb
        .iter()
        .flat_map(|c| [to_byte(c.x), to_byte(c.y), to_byte(c.z), 255])
        .collect();
    Image {
        width: camera.width,
        height: camera.height,
        rgba,
    }
}
