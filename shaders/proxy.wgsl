// ---------------------------------------------------------------------------
// The exact method at the cost of the pixels the solid covers
// (`render::proxy`): every boundary surface is drawn as geometry around it,
// its proxies, in one depth-tested pass, and each fragment solves only its
// own surface near where its proxy lies, writing the exact depth of what it
// finds, so that the depth test keeps the nearest root. A curved or flat
// face is a shell: its parameter grid pushed out and in along the normals
// by more than the face strays from the grid's triangles, closed at the
// face's borders (`plan::proxy::shells`), each corner carrying its
// parameters; a ray meets the face only inside the shell, so it crosses one
// of the shell's triangles before its root. The fragment starts Newton from
// the interpolated parameters, in the two free parameters with the ray as
// two planes (`fs_shell`). A bilinear face is held by boxes whose fragments
// run its closed form, a cell of the fold by a cube whose fragments search
// the cell (`fs_box`), a plane face is its own outline (`fs_polygon`).
// A shell fragment whose Newton proves nothing (it does not converge but
// where the ray passes the face's silhouette, or converges far from where
// it started: a ray that grazes the face) writes the depth where its ray crosses the shell, nearer than any root
// it may have missed, and marks its pixel and its tile; where a mark is
// nearest, a last pass runs the whole search (`fs_mark` sets the stencil
// the search's pipeline tests), both over the marked tiles alone.

// One box: its centre, a right-handed frame, and the range of each
// coordinate along the frame's axes; and the part it holds.
struct Proxy {
    @location(0) centre: vec3<f32>,
    @location(1) axis_0: vec3<f32>,
    @location(2) axis_1: vec3<f32>,
    @location(3) axis_2: vec3<f32>,
    @location(4) lo: vec3<f32>,
    @location(5) hi: vec3<f32>,
    @location(6) id: u32,
}

struct ProxyFragment {
    @builtin(position) position: vec4<f32>,
    @location(1) @interpolate(flat) id: u32,
}

// Generated: a part's id is its surface (the fold's face for a fold cell)
// shifted by twice PROXY_AXIS_BITS, then a fold cell's index (its low
// bits; 0 for a face).
override PROXY_AXIS_BITS: u32;
// Generated: the face of the fold's hits.
override FOLD_FACE: u32;

// The box's 12 triangles as corners (bit 0: hi along axis 0, bit 1: along
// axis 1, bit 2: along axis 2), anticlockwise seen from outside.
const BOX_CORNERS = array<u32, 36>(
    0u, 4u, 6u, 0u, 6u, 2u, 1u, 3u, 7u, 1u, 7u, 5u,
    0u, 1u, 5u, 0u, 5u, 4u, 2u, 6u, 7u, 2u, 7u, 3u,
    0u, 2u, 3u, 0u, 3u, 1u, 4u, 5u, 7u, 4u, 7u, 6u,
);

// The near plane's distance from the eye, in bounding radii.
override PROXY_NEAR: f32;

// The camera of `ray_direction` as a projection: a point on the ray
// through pixel p lands on p. Depth is reversed (the near plane at 1, the
// far one at infinity at 0, compared greater): its precision is best far
// off, where an f32 holds the ratio of distances best.
fn project(world: vec3<f32>) -> vec4<f32> {
    let gap = world - view.eye.xyz;
    let focal = view.eye.w;
    let x = 2.0 * focal * view.up.w / view.right.w * dot(gap, view.right.xyz);
    let y = 2.0 * focal * dot(gap, view.up.xyz);
    return vec4<f32>(x, y, PROXY_NEAR * RADIUS, dot(gap, view.forward.xyz));
}

@vertex
fn vs_proxy(@builtin(vertex_index) index: u32, proxy: Proxy) -> ProxyFragment {
    let corner = BOX_CORNERS[index];
    let at = select(proxy.lo, proxy.hi, vec3<bool>((corner & 1u) != 0u, (corner & 2u) != 0u, (corner & 4u) != 0u));
    let world = proxy.centre + proxy.axis_0 * at.x + proxy.axis_1 * at.y + proxy.axis_2 * at.z;
    return ProxyFragment(project(world), proxy.id);
}

// A plane face is its own proxy: its outline (moved out past the face),
// as triangles, with the face's plane n · x = d and its edges (each edge's
// direction into the face, and its offset), as `polygon_hit` tests them.
struct PolygonVertex {
    @location(0) position: vec3<f32>,
    @location(1) id: u32,
    @location(2) plane: vec4<f32>,
    @location(3) edge_0: vec4<f32>,
    @location(4) edge_1: vec4<f32>,
    @location(5) edge_2: vec4<f32>,
    @location(6) edge_3: vec4<f32>,
}

struct PolygonFragment {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) id: u32,
    @location(2) @interpolate(flat) plane: vec4<f32>,
    @location(3) @interpolate(flat) edge_0: vec4<f32>,
    @location(4) @interpolate(flat) edge_1: vec4<f32>,
    @location(5) @interpolate(flat) edge_2: vec4<f32>,
    @location(6) @interpolate(flat) edge_3: vec4<f32>,
}

@vertex
fn vs_polygon(v: PolygonVertex) -> PolygonFragment {
    return PolygonFragment(project(v.position), v.position, v.id, v.plane, v.edge_0, v.edge_1, v.edge_2, v.edge_3);
}

// One corner of a shell's triangle: its point, the parameters of the face
// there, the surface, and how far from the fragment's point on the shell
// a root may lie to count as its own (the same at the three corners).
// The prism's outward normals lie within `facing.w` (radians) of the
// axis `facing.xyz`; `sphere` (centre, radius) holds it; `bulges` is 1
// where its part of the face bulges out (`plan::proxy::Prism::bulges`).
struct ShellVertex {
    @location(0) position: vec3<f32>,
    @location(1) params: vec2<f32>,
    @location(2) surface: u32,
    @location(3) reach: f32,
    @location(4) facing: vec4<f32>,
    @location(5) sphere: vec4<f32>,
    @location(6) bulges: u32,
}

struct ShellFragment {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) params: vec2<f32>,
    @location(2) @interpolate(flat) surface: u32,
    @location(3) @interpolate(flat) reach: f32,
    @location(4) @interpolate(flat) bulges: u32,
}

// A prism whose every outward normal faces away from every ray that meets
// it holds no nearest root (a ray from outside the solid enters it there,
// against the normal): its corners go to one point, and it is not drawn.
@vertex
fn vs_shell(v: ShellVertex) -> ShellFragment {
    let gap = v.sphere.xyz - view.eye.xyz;
    let distance = length(gap);
    // The rays that meet the sphere, within this angle of its centre's.
    let rays = asin(min(v.sphere.w / distance, 1.0));
    let turn = v.facing.w + rays;
    let away = turn < 1.5707963 && dot(gap, v.facing.xyz) > distance * sin(turn);
    let position = select(project(v.position), vec4<f32>(0.0), away);
    return ShellFragment(position, v.position, v.params, v.surface, v.reach, v.bulges);
}

// What every fragment of the pass writes: the colour, whether the pixel
// needs the whole search (1) and the depth of `project`.
struct Drawn {
    @location(0) color: vec4<f32>,
    @location(1) mark: u32,
    @builtin(frag_depth) depth: f32,
}

// The fragment's answer: `hit` shaded at its exact depth; a miss
// discarded; where the fragment proved nothing (face below -1), a mark at
// `depth`, where its ray crosses its proxy.
fn drawn(hit: Hit, dir: vec3<f32>, depth: f32) -> Drawn {
    if hit.face == -1 {
        discard;
    }
    if hit.face < -1 {
        return Drawn(vec4<f32>(0.0), 1u, depth);
    }
    let exact = PROXY_NEAR * RADIUS / (hit.t * dot(dir, camera.forward.xyz));
    if shade_mode() == SHADE_DEPTH {
        return Drawn(depth_bytes(hit), 0u, exact);
    }
    return Drawn(vec4<f32>(shade(hit, dir), 1.0), 0u, exact);
}

// What a plane face's fragment writes: `Drawn` but the depth, which is
// the rasteriser's (the outline lies in the face's plane), so that the
// depth test may run before the fragment does.
struct DrawnFlat {
    @location(0) color: vec4<f32>,
    @location(1) mark: u32,
}

// The camera at a fragment at `position` (`view_at`), and its ray's
// direction.
fn fragment_ray(position: vec4<f32>) -> vec3<f32> {
    camera = view_at(position.x);
    return ray_direction(position.xy);
}

// A plane face: each fragment meets its face's plane in one division and
// keeps the point where it is inside every edge (the CPU's test).
@fragment
fn fs_polygon(f: PolygonFragment) -> DrawnFlat {
    let dir = fragment_ray(f.position);
    let origin = camera.eye.xyz;
    let t = (f.plane.w - dot(f.plane.xyz, origin)) / dot(f.plane.xyz, dir);
    let x = origin + dir * t;
    let edges = mat4x4<f32>(f.edge_0, f.edge_1, f.edge_2, f.edge_3);
    let inside = all(vec4<f32>(x, -1.0) * edges >= vec4<f32>(0.0));
    var hit = no_hit();
    if inside && t >= 0.0 {
        hit_at(&hit, f.id >> (2u * PROXY_AXIS_BITS), t, f.plane.xyz, dir);
        hit.iterations = 1u;
        hit.solves = 1u;
    }
    let out = drawn(hit, dir, f.position.z);
    return DrawnFlat(out.color, out.mark);
}

// Generated: one call of each template per surface of its kind (curved
// and flat faces: `shell_face`; bilinear ones: `box_face`), each with its
// own index in place of the 0u.
fn shell_faces(hit: ptr<function, Hit>, surface: u32, seed: vec2<f32>, near: vec3<f32>, reach: f32, origin: vec3<f32>, dir: vec3<f32>, bulges: bool) {
    shell_face(hit, 0u, surface, seed, near, reach, origin, dir, bulges);
}

fn box_faces(hit: ptr<function, Hit>, surface: u32, origin: vec3<f32>, dir: vec3<f32>) {
    box_face(hit, 0u, surface, origin, dir);
}

// Newton steps from a shell fragment's start, at most (`plan::proxy`).
override SHELL_STEPS: u32;

// Face `face`'s root near `near` (on its shell, with the face's parameters
// `seed` there), if it is `surface`: Newton in the two free parameters on
// the two planes through the ray, from `seed`. A converged root in front,
// within `reach` of `near` is the hit where it is on the face (within the
// edge tolerance), a miss where it is not. Newton that does not converge
// on a ray that passes the face came nearest the ray where the face turns
// edge-on to it (the silhouette seen from the eye): where the face bulges
// (`bulges`) and is edge-on at the nearest point Newton found, the ray
// passes it, a miss (so the rays through a shell beyond a silhouette, most
// of the marks, need no search); else nothing is proven (face -2): on a
// saddle or a hollow a ray that grazes the face there may cross it. The normal is the last
// step's (`take`'s, evaluated once more a little inside where the root is
// a singular point: one call of eval_face for both, which a software
// rasteriser runs only as often as some fragment of its block needs).
// `face` is a constant at every call: once inlined only that face's path
// remains.
fn shell_face(hit: ptr<function, Hit>, face: u32, surface: u32, seed: vec2<f32>, near: vec3<f32>, reach: f32, origin: vec3<f32>, dir: vec3<f32>, bulges: bool) {
    if face != surface {
        return;
    }
    let planes = across(dir);
    let e1 = planes[0];
    let e2 = planes[1];
    let tolerance = CONVERGENCE * RADIUS;
    let box_ = face_box(face);
    var ab = seed;
    var e = eval_face(face, ab.x, ab.y);
    var gap = e.point - origin;
    var off = vec2<f32>(dot(e1, gap), dot(e2, gap));
    var n = vec3<f32>(0.0);
    var steps = 0u;
    var closest = length(off);
    var closest_n = cross(e.d_a, e.d_b);
    loop {
        // Only a root at a singular point goes on once converged.
        let nudge = steps > 0u && !(length(off) >= tolerance);
        var at = mix(ab, 0.5 * (box_.lo + box_.hi), NUDGE);
        if !nudge {
            let j = mat2x2<f32>(dot(e1, e.d_a), dot(e2, e.d_a), dot(e1, e.d_b), dot(e2, e.d_b));
            let det = determinant(j);
            ab -= vec2<f32>(j[1].y * off.x - j[1].x * off.y, j[0].x * off.y - j[0].y * off.x) / det;
            at = ab;
            steps += 1u;
        }
        let next = eval_face(face, at.x, at.y);
        n = cross(next.d_a, next.d_b);
        if nudge {
            break;
        }
        e = next;
        gap = e.point - origin;
        off = vec2<f32>(dot(e1, gap), dot(e2, gap));
        let nearer = length(off) < closest;
        closest = select(closest, length(off), nearer);
        closest_n = select(closest_n, n, nearer);
        continuing {
            break if select(steps >= SHELL_STEPS, !singular(face, n), !(length(off) >= tolerance));
        }
    }
    // A flat face's t is where the ray meets its plane, exact (as in the
    // whole search): Newton's, off the plane by up to the tolerance, would
    // tie with a curved face at the rim it shares.
    let entry = surface_at(face);
    let plane = entry.plane;
    let t = select(dot(gap, dir), (plane.w - dot(plane.xyz, origin)) / dot(plane.xyz, dir), entry.kind == KIND_FLAT);
    let root = vec4<f32>(ab, t, 1.0);
    // Converged near the fragment but off the face (or behind the eye):
    // the ray crosses the surface there, past the face, a miss. (A normal
    // that is zero or not a number proves nothing.)
    var found = no_hit();
    if !(length(off) < tolerance) {
        found.face = select(-2, -1, bulges && dot(closest_n, closest_n) > 0.0 && edge_on(closest_n, dir));
    } else if !(length(e.point - near) <= reach) {
        found.face = -2;
    } else if improves(&found, box_, root, 0.0) {
        hit_at(&found, face, t, n, dir);
    }
    found.iterations = steps;
    found.solves = 1u;
    *hit = found;
}

// Bilinear face `face`'s nearest root by its closed form, if it is
// `surface`: a proven hit or miss.
fn box_face(hit: ptr<function, Hit>, face: u32, surface: u32, origin: vec3<f32>, dir: vec3<f32>) {
    if face != surface {
        return;
    }
    var work = vec2<u32>(0u);
    bilinear_hit(hit, &work, face, 0.0, origin, dir);
    (*hit).iterations = work.x;
    (*hit).solves = work.y;
}

// The root lies behind where the ray enters the prism: the depth written
// is at most the rasteriser's, which a driver may test first.
@fragment
@early_depth_test(less_equal)
fn fs_shell(f: ShellFragment) -> Drawn {
    let dir = fragment_ray(f.position);
    let origin = camera.eye.xyz;
    var hit = no_hit();
    shell_faces(&hit, f.surface, f.params, f.world, f.reach, origin, dir, f.bulges != 0u);
    if hit.face < -1 {
        let tile = vec2<u32>(f.position.xy) / MARK_TILE;
        marking_tiles[tile.y * tiles_across() + tile.x] = 1u;
    }
    return drawn(hit, dir, f.position.z);
}

// A bilinear face's box or a cell of the fold's cube: the face's closed
// form, or the cell's search (whose miss counts as proven, as the whole
// search, which runs the same, would find no more there).
@fragment
@early_depth_test(less_equal)
fn fs_box(f: ProxyFragment) -> Drawn {
    let dir = fragment_ray(f.position);
    let origin = camera.eye.xyz;
    let shift = 2u * PROXY_AXIS_BITS;
    let surface = f.id >> shift;
    var hit = no_hit();
    if surface == FOLD_FACE {
        var steps = 0u;
        fold_cell_hit(&hit, FOLD_FACE, fold_cell(f.id & ((1u << shift) - 1u)), 0.0, origin, dir, &steps);
        hit.iterations = steps;
        hit.solves = 1u;
    } else {
        box_faces(&hit, surface, origin, dir);
    }
    return drawn(hit, dir, f.position.z);
}

// Whether the forward pass marked the pixel for the whole search.
@group(1) @binding(0) var proxy_marks: texture_2d<u32>;

// The image in tiles of MARK_TILE × MARK_TILE pixels, row by row: 1 where
// a fragment of the forward pass marked a pixel of the tile (it may have
// been drawn over), else 0. The last passes draw the marked tiles alone,
// so that a frame with few marks pays for few pixels. Written by the
// forward pass, read by the last ones.
override MARK_TILE: u32;
@group(1) @binding(1) var<storage, read_write> marking_tiles: array<u32>;
@group(1) @binding(2) var<storage, read> marked_tiles: array<u32>;

// How many tiles a row of the image has.
fn tiles_across() -> u32 {
    return (u32(view.right.w) + MARK_TILE - 1u) / MARK_TILE;
}

// The two triangles' corners of a tile, in tiles (y down).
const TILE_CORNERS = array<vec2<u32>, 6>(
    vec2<u32>(0u, 0u), vec2<u32>(1u, 0u), vec2<u32>(0u, 1u),
    vec2<u32>(0u, 1u), vec2<u32>(1u, 0u), vec2<u32>(1u, 1u),
);

// The two triangles of the tile of vertex `vertex` (six a tile) where the
// tile is marked; else they lie outside the view and draw nothing. (Not
// instanced: a software rasteriser runs instances one by one.)
@vertex
fn vs_tile(@builtin(vertex_index) vertex: u32) -> @builtin(position) vec4<f32> {
    let tile = vertex / 6u;
    let across = tiles_across();
    let pixel = vec2<f32>((vec2<u32>(tile % across, tile / across) + TILE_CORNERS[vertex % 6u]) * MARK_TILE);
    let size = vec2<f32>(view.right.w, view.up.w);
    let corner = vec4<f32>(2.0 * pixel.x / size.x - 1.0, 1.0 - 2.0 * pixel.y / size.y, 0.0, 1.0);
    return select(vec4<f32>(2.0, 2.0, 0.0, 1.0), corner, marked_tiles[tile] != 0u);
}

// Keeps the marked pixels (the stencil the search tests), no colour.
@fragment
fn fs_mark(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    if textureLoad(proxy_marks, vec2<i32>(frag.xy), 0).x == 0u {
        discard;
    }
    return vec4<f32>(0.0);
}
