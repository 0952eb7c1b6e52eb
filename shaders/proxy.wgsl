// ---------------------------------------------------------------------------
// The exact method at the cost of the pixels the solid covers
// (`render::proxy`). Every part of the boundary a search visits as one
// unit (a quarter of a curved face's Newton cell, a bilinear or flat face,
// a cell of the fold) is held by boxes, its proxies, each with the part's
// id; a plane face is its own outline. Three raster passes draw the boxes' front faces with
// the depth test: the first keeps the id of the nearest box at each pixel
// (`fs_proxy_nearest`); the second the distance to the nearest box of a
// neighbour of that part (its ring: the cells around a cell on the same
// face, `fs_proxy_ring`), the third to the nearest box of any other part
// (`fs_proxy_beyond`). A root lies behind where its ray enters its part's
// box, so the full-screen pass (`fs_resolve`) needs only the nearest part:
// its nearest root is the answer where no other box starts before it, else
// with the ring searched too where nothing farther starts before the best.
// Where neither holds (silhouettes, a face seen behind another's edge) the
// pixel is discarded, and a last pass runs the whole search (`fs_main`)
// there alone (by the stencil the resolved pixels set). The answer is the
// full-screen method's but where a ray grazes the silhouette: a part's own
// search starts nearer the root, and may keep the other of two.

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
    // The point of the box, for its distance along the pixel's ray.
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) id: u32,
}

// Generated: a part's id is its surface (the fold's face for a fold cell)
// shifted by twice PROXY_AXIS_BITS, then the cell's row shifted by
// PROXY_AXIS_BITS, then its column (a fold cell: its index in both). A
// closed-form or flat face is one part, cell (0, 0).
override PROXY_AXIS_BITS: u32;
// Generated: the id where no box is (the first pass's clear value).
override PROXY_NONE: u32;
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
    return ProxyFragment(project(world), world, proxy.id);
}

// A plane face is its own proxy: its outline (moved out past the face),
// as triangles, with the face's plane n · x = d and its edges (each edge's
// direction into the face, and its offset), as `polygon_hit` tests them.
// Its fragments also pass the proxy passes' fragment stages (the face past
// what they read).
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

// A solid whose boundary is plane faces only is drawn by its outlines
// alone: each fragment meets its face's plane in one division and keeps the
// point where it is inside every edge (the CPU's test), and the depth test
// keeps the nearest, the plane's depth being the root's.
@fragment
fn fs_polygon(f: PolygonFragment) -> @location(0) vec4<f32> {
    camera = view_at(f.position.x);
    let origin = camera.eye.xyz;
    let dir = ray_direction(f.position.xy);
    let t = (f.plane.w - dot(f.plane.xyz, origin)) / dot(f.plane.xyz, dir);
    let x = origin + dir * t;
    let edges = mat4x4<f32>(f.edge_0, f.edge_1, f.edge_2, f.edge_3);
    let inside = all(vec4<f32>(x, -1.0) * edges >= vec4<f32>(0.0));
    if !inside {
        discard;
    }
    var hit = no_hit();
    hit_at(&hit, f.id >> (2u * PROXY_AXIS_BITS), t, f.plane.xyz, dir);
    hit.iterations = 1u;
    hit.solves = 1u;
    if camera.mode.x == SHADE_DEPTH {
        return depth_bytes(hit);
    }
    return vec4<f32>(shade(hit, dir), 1.0);
}

@fragment
fn fs_proxy_nearest(fragment: ProxyFragment) -> @location(0) u32 {
    return fragment.id;
}

// The part of the nearest box at the pixel.
@group(1) @binding(0) var proxy_nearest: texture_2d<u32>;

// Whether part `id` is in the ring of part `nearest`: another cell of the
// same face (not the fold's) at most one row and one column away.
fn in_ring(id: u32, nearest: u32) -> bool {
    let shift = 2u * PROXY_AXIS_BITS;
    let mask = (1u << PROXY_AXIS_BITS) - 1u;
    let surface = id >> shift;
    let apart = abs(vec2<i32>(vec2<u32>(id & mask, (id >> PROXY_AXIS_BITS) & mask)) - vec2<i32>(vec2<u32>(nearest & mask, (nearest >> PROXY_AXIS_BITS) & mask)));
    return surface == nearest >> shift && surface != FOLD_FACE && id != nearest && all(apart <= vec2<i32>(1));
}

// The distance along the pixel's ray to where it enters the box.
fn entry_distance(fragment: ProxyFragment) -> vec2<f32> {
    return vec2<f32>(length(fragment.world - view.eye.xyz));
}

@fragment
fn fs_proxy_ring(fragment: ProxyFragment) -> @location(0) vec2<f32> {
    let nearest = textureLoad(proxy_nearest, vec2<i32>(fragment.position.xy), 0).x;
    if !in_ring(fragment.id, nearest) {
        discard;
    }
    return entry_distance(fragment);
}

@fragment
fn fs_proxy_beyond(fragment: ProxyFragment) -> @location(0) vec2<f32> {
    let nearest = textureLoad(proxy_nearest, vec2<i32>(fragment.position.xy), 0).x;
    if fragment.id == nearest || in_ring(fragment.id, nearest) {
        discard;
    }
    return entry_distance(fragment);
}

// x: where the ray enters the nearest box of the ring, y: of the other
// parts; 0 where there is none.
@group(2) @binding(0) var proxy_beyond: texture_2d<f32>;

// Generated: one call of the template per boundary surface, each with its
// own index in place of the 0u.
fn resolve_faces(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, surface: u32, first: vec2<u32>, last: vec2<u32>, skip: vec2<u32>, origin: vec3<f32>, dir: vec3<f32>) {
    resolve_face(best, work, 0u, surface, first, last, skip, origin, dir);
}

// The cells [first, last) but `skip` of the proxy grid of face `face` (last
// clamped to the grid), if it is `surface`: the whole face when it has a
// closed form or is flat. `face` is a constant at every call: once inlined only that
// face's path remains.
fn resolve_face(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, surface: u32, first: vec2<u32>, last: vec2<u32>, skip: vec2<u32>, origin: vec3<f32>, dir: vec3<f32>) {
    if face != surface {
        return;
    }
    // The proxy grid halves the Newton cells: its cells are their
    // quarters, with their reach for their own quarters too (its ranges are
    // one block: no block is tested). A flat face is one part, searched
    // whole.
    let s = SURFACES[face];
    let cells = 2u * s.cells;
    var grid = CellGrid(cells, first, min(last, cells), skip, s.reach.zyz);
    if s.kind == KIND_FLAT {
        grid = newton_cells(s);
    }
    face_hit(best, work, face, grid, 0.0, origin, dir);
}

// The nearest root along the ray through pixel `pixel`, from its proxies;
// its face is below -1 where they prove nothing.
fn resolve(pixel: vec2<f32>, origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    let at = vec2<i32>(pixel);
    let nearest = textureLoad(proxy_nearest, at, 0).x;
    if nearest == PROXY_NONE {
        return no_hit();
    }
    let beyond = textureLoad(proxy_beyond, at, 0).xy;
    // What a miss leaves in `Hit::t`.
    let none = no_hit().t;
    let ring = select(none, beyond.x, beyond.x > 0.0);
    let far = select(none, beyond.y, beyond.y > 0.0);
    let shift = 2u * PROXY_AXIS_BITS;
    let mask = (1u << PROXY_AXIS_BITS) - 1u;
    let surface = nearest >> shift;
    let cell = vec2<u32>(nearest & mask, (nearest >> PROXY_AXIS_BITS) & mask);
    // Roots beyond every other box's entry cannot be shown proven.
    var best = no_hit();
    best.t = far;
    var work = vec2<u32>(0u);
    var proven = false;
    if surface == FOLD_FACE {
        var steps = 0u;
        fold_cell_hit(&best, FOLD_FACE, fold_cell(nearest & ((1u << shift) - 1u)), 0.0, origin, dir, &steps);
        work += vec2<u32>(steps, 1u);
        proven = (best.face >= 0 || far >= none) && best.t <= ring;
    } else {
        // The part's cell, then (unless that proves the root, or no box of
        // the ring starts before the best) the ring's: one call, so that a
        // driver that inlines it copies each face's path once.
        var first = cell;
        var last = cell + 1u;
        var skip = vec2<u32>(mask + 1u);
        for (var round = 0u; round < 2u; round++) {
            resolve_faces(&best, &work, surface, first, last, skip, origin, dir);
            // No box of another part starts before the root (or before
            // nothing): after the ring, of a part outside it.
            let bound = select(ring, far, round == 1u);
            proven = (best.face >= 0 || far >= none) && best.t <= bound;
            if proven || !(ring < best.t) {
                break;
            }
            first = max(cell, vec2<u32>(1u)) - 1u;
            last = cell + 2u;
            skip = cell;
        }
    }
    if !proven {
        best.face = -2;
    }
    best.iterations = work.x;
    best.solves = work.y;
    return best;
}

@fragment
fn fs_resolve(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    camera = view_at(frag.x);
    let dir = ray_direction(frag.xy);
    let hit = resolve(frag.xy, camera.eye.xyz, dir);
    if hit.face < -1 {
        discard;
    }
    if camera.mode.x == SHADE_DEPTH {
        return depth_bytes(hit);
    }
    return vec4<f32>(shade(hit, dir), 1.0);
}
