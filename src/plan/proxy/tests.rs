use super::shell::*;
use super::*;

/// Points of `surface` on an n × n grid over its range, out past its
/// edges by the edge tolerance, with their parameters (those where it
/// is finite).
fn samples(surface: &crate::plan::Surface, n: usize) -> Vec<(DVec2, DVec3)> {
    let [ra, rb] = surface.map.ranges;
    let slack = [ra.hi - ra.lo, rb.hi - rb.lo].map(|w| EDGE_TOLERANCE * w);
    let mut scratch = Vec::new();
    (0..n * n)
        .filter_map(|s| {
            let x = [(s % n) as f64, (s / n) as f64].map(|c| c / (n - 1) as f64);
            let a = ra.lo - slack[0] + x[0] * (ra.hi - ra.lo + 2.0 * slack[0]);
            let b = rb.lo - slack[1] + x[1] * (rb.hi - rb.lo + 2.0 * slack[1]);
            let point = surface.point(a, b, &mut scratch);
            point.is_finite().then_some((DVec2::new(a, b), point))
        })
        .collect()
}

/// A bilinear face's points, sampled densely out to the edge tolerance
/// past its edges, lie in one of its boxes; a fold cell's sphere in its
/// cube; a plane face's outline is in its plane, around it; on every
/// example.
#[test]
fn boxes_hold_their_parts() {
    let mut checked = 0;
    for (path, solid) in crate::example_solids() {
        let radius = solid.bounds().radius;
        let plan = &BoundaryPlan::of(&solid);
        let boxes = proxies(plan, radius);
        let outlines = outlines(plan, radius);
        for (k, surface) in plan.surfaces.iter().enumerate() {
            let part = id(k as u32, 0, 0);
            if surface.kind == FaceKind::Bilinear {
                for (ab, point) in samples(surface, 65) {
                    let held = boxes.iter().any(|p| p.id == part && p.holds(point, 0.0));
                    assert!(
                        held,
                        "{}: surface {k}, M{ab} outside its boxes",
                        path.display()
                    );
                    checked += 1;
                }
            }
            let Some(outline) = outlines.iter().find(|o| o.id == part) else {
                continue;
            };
            let n = outline.polygon.normal.normalize();
            for (corner, outer) in surface.corners.iter().zip(outline.corners) {
                let off = n.dot(outer - *corner);
                assert!(off.abs() <= 1e-9 * radius, "{}: {off}", path.display());
                let inside = outline
                    .polygon
                    .edges
                    .iter()
                    .all(|&(i, d)| outer.dot(i) >= d);
                let collapsed = outline.polygon.edges.iter().any(|&(i, _)| i == DVec3::ZERO);
                assert!(
                    !inside || collapsed,
                    "{}: an outline corner inside",
                    path.display()
                );
            }
        }
        for (c, cell) in plan.fold.iter().flat_map(|f| &f.cells).enumerate() {
            let part = id(FOLD_FACE as u32, c as u32, 0);
            let cube = boxes.iter().find(|p| p.id == part).expect("a cube a cell");
            for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
                for side in [-1.0, 1.0] {
                    let point = cell.sphere.center + side * cell.sphere.radius * axis;
                    assert!(cube.holds(point, 0.0), "{}: fold cell {c}", path.display());
                }
            }
        }
    }
    assert!(checked > 10_000, "only {checked} points checked");
}

/// How many times the closed surface `faces` winds round `x` (the sum
/// of the solid angles its triangles span, over 4π): ±1 inside, 0
/// outside.
pub(super) fn winding(x: DVec3, faces: &[[DVec3; 3]]) -> f64 {
    let angle: f64 = faces
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|p| p - x);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let numerator = a.dot(b.cross(c));
            let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
            2.0 * numerator.atan2(denominator)
        })
        .sum();
    angle / (4.0 * std::f64::consts::PI)
}

/// Every curved and flat face's points, sampled at twice the density
/// and between the samples its shell was measured at, out to the edge
/// tolerance past its edges, lie inside the prism of their grid square
/// (past a pole, across it: inside another's), and their outward
/// normals within the prism's cone, on every example.
#[test]
fn shells_hold_their_faces() {
    let mut checked = 0;
    for (path, solid) in crate::example_solids() {
        let plan = BoundaryPlan::of(&solid);
        let shells = shells(&plan, &solid).expect("every example's faces are finite");
        for shell in &shells {
            let surface = &plan.surfaces[shell.surface as usize];
            let [na, nb] = shell.squares;
            let lo = shell.prisms[0].params[0];
            let step = shell.prisms[0].params[2] - lo;
            let n = 2 * (SHELL_SAMPLES - 1) * na.max(nb) + 3;
            let inside = |prism: &Prism, x: DVec3| winding(x, &prism.faces()).abs() > 0.5;
            let outward = outward(surface, &solid);
            let mut scratch = Vec::new();
            for (ab, point) in samples(surface, n) {
                let square = ((ab - lo) / step).floor();
                let (i, j) = (
                    (square.x as usize).min(na - 1),
                    (square.y as usize).min(nb - 1),
                );
                let own = &shell.prisms[j * na + i];
                // Its outward normal is in its square's cone.
                let e = surface.eval(ab.x, ab.y, &mut scratch);
                let normal = outward * e.d_a.cross(e.d_b).normalize_or_zero();
                let angle = normal.dot(own.facing.axis).clamp(-1.0, 1.0).acos();
                assert!(
                    own.facing == Facing::ANY || angle <= own.facing.spread,
                    "{}: surface {}, M{ab}'s normal {angle} from its prism's axis",
                    path.display(),
                    shell.surface
                );
                let held = inside(own, point) || shell.prisms.iter().any(|p| inside(p, point));
                assert!(
                    held,
                    "{}: surface {}, M{ab} outside its shell",
                    path.display(),
                    shell.surface
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100_000, "only {checked} points checked");
}

/// The ball's outward normals point away from its centre; a folded
/// solid's faces have none.
#[test]
fn outward_normals_face_out() {
    let solids = crate::example_solids();
    let named = |name: &str| &solids.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
    let ball = named("ball.tpps");
    let ball_plan = BoundaryPlan::of(ball);
    let sphere = ball_plan
        .surfaces
        .iter()
        .find(|s| s.kind == FaceKind::Curved)
        .unwrap();
    let e = sphere.eval(1.0, 2.0, &mut Vec::new());
    let out = outward(sphere, ball) * e.d_a.cross(e.d_b);
    assert!(out.dot(e.point - ball.bounds().center) > 0.0);
    let folded = named("folded-sheet.tpps");
    assert!(BoundaryPlan::of(folded)
        .surfaces
        .iter()
        .all(|s| outward(s, folded) == 0.0));
}

/// Where only a prism's outer sheet is drawn, it is the one farther
/// from the ball's centre; the prisms by a face's border, and all of a
/// folded face's, are drawn whole.
#[test]
fn only_outer_sheets_are_drawn_inside_a_face() {
    let solids = crate::example_solids();
    let named = |name: &str| &solids.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
    let ball = named("ball.tpps");
    let centre = ball.bounds().center;
    let made = shells(&BoundaryPlan::of(ball), ball).unwrap();
    let [shell] = made.as_slice() else {
        panic!("the ball has one curved face");
    };
    let [na, nb] = shell.squares;
    let mut opened = 0;
    for (k, prism) in shell.prisms.iter().enumerate() {
        let (i, j) = (k % na, k / na);
        let inside = [i, j]
            .into_iter()
            .zip([na, nb])
            .all(|(k, n)| k >= WALL_RING && k + WALL_RING < n);
        let Some(outer) = prism.outer else {
            assert!(!inside || prism.facing == Facing::ANY, "square ({i}, {j})");
            continue;
        };
        assert!(inside, "square ({i}, {j})");
        let reach = |sheet: &[DVec3; 4]| sheet.iter().map(|c| (*c - centre).length()).sum::<f64>();
        assert!(reach(&prism.sheets[outer]) > reach(&prism.sheets[1 - outer]));
        opened += 1;
    }
    assert!(
        opened > shell.prisms.len() / 2,
        "{opened} of {}",
        shell.prisms.len()
    );
    let folded = named("folded-sheet.tpps");
    let all = shells(&BoundaryPlan::of(folded), folded)
        .into_iter()
        .flatten()
        .flat_map(|s| s.prisms);
    assert!(all.into_iter().all(|p| p.outer.is_none()));
}

/// Prisms bulge where the face is convex seen from outside: the ball's
/// sphere but at its poles, the cylinder sector's outer wall; not its
/// inner wall (a hollow), nor the torus sector's side nearest its axis
/// (a saddle), whose far side bulges.
#[test]
fn prisms_bulge_where_the_face_is_convex() {
    let solids = crate::example_solids();
    let shells_of = |name: &str| {
        let solid = &solids.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
        (
            solid.bounds().center,
            shells(&BoundaryPlan::of(solid), solid).unwrap(),
        )
    };
    let share =
        |prisms: &[&Prism]| prisms.iter().filter(|p| p.bulges).count() as f64 / prisms.len() as f64;
    let (_, ball) = shells_of("ball.tpps");
    let sphere: Vec<&Prism> = ball[0].prisms.iter().collect();
    assert!(share(&sphere) > 0.9, "the sphere: {}", share(&sphere));
    // The sector's walls are u = 0 (radius 1) and u = 1 (radius 2).
    let (_, sector) = shells_of("cylinder-sector.tpps");
    let wall = |radius: f64| -> Vec<&Prism> {
        let on = |p: &&Prism| {
            let radii = p.sheets[0].map(|c| c.truncate().length());
            radii.iter().all(|r| (r - radius).abs() < 0.02)
        };
        sector
            .iter()
            .flat_map(|s| s.prisms.iter().filter(on))
            .collect()
    };
    assert_eq!(share(&wall(2.0)), 1.0, "the outer wall");
    assert_eq!(share(&wall(1.0)), 0.0, "the inner wall");
    // The torus sector's tube about its centre circle: its side facing
    // the axis is a saddle.
    let (_, torus) = shells_of("torus-sector.tpps");
    // Its tube, not its end caps (discs).
    let tube = torus.iter().max_by_key(|s| s.prisms.len()).unwrap();
    let tube: Vec<&Prism> = tube.prisms.iter().collect();
    let axis_distance = |p: &&&Prism| p.sheets[0][0].truncate().length();
    let mut by_distance = tube.clone();
    by_distance.sort_by(|a, b| axis_distance(&a).total_cmp(&axis_distance(&b)));
    let tenth = by_distance.len() / 10;
    assert_eq!(share(&by_distance[..tenth]), 0.0, "nearest the axis");
    assert!(
        share(&by_distance[by_distance.len() - tenth..]) > 0.9,
        "farthest"
    );
}
