//! The proxies' vertices as the proxy pass's vertex stages read them:
//! the GPU forms of the plan's boxes, outlines and shell corners, and their
//! layouts.

use crate::plan::proxy::{Outline, Proxy, ShellCorner};

/// One box as `vs_proxy` reads it (`Proxy` in the skeleton), per instance.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct ProxyInstance {
    pub(super) centre: [f32; 3],
    pub(super) axes: [[f32; 3]; 3],
    pub(super) lo: [f32; 3],
    pub(super) hi: [f32; 3],
    pub(super) id: u32,
}

/// One corner of an outline's triangles as `vs_polygon` reads it
/// (`PolygonVertex` in the skeleton), with its face's plane and edges.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct PolygonCorner {
    pub(super) position: [f32; 3],
    pub(super) id: u32,
    pub(super) plane: [f32; 4],
    pub(super) edges: [[f32; 4]; 4],
}

impl PolygonCorner {
    /// The corners of an outline's two triangles (a convex quadrilateral's
    /// fan).
    pub(super) fn of(outline: &Outline) -> [PolygonCorner; 6] {
        let polygon = &outline.polygon;
        let v4 = |v: crate::geom::DVec3, w: f64| v.as_vec3().extend(w as f32).to_array();
        [0, 1, 2, 0, 2, 3].map(|k| PolygonCorner {
            position: outline.corners[k].as_vec3().to_array(),
            id: outline.id,
            plane: v4(polygon.normal, polygon.offset),
            edges: polygon.edges.map(|(inward, offset)| v4(inward, offset)),
        })
    }
}

impl From<&Proxy> for ProxyInstance {
    fn from(p: &Proxy) -> ProxyInstance {
        let f3 = |v: crate::geom::DVec3| v.as_vec3().to_array();
        ProxyInstance {
            centre: f3(p.centre),
            axes: p.axes.map(f3),
            lo: f3(p.lo),
            hi: f3(p.hi),
            id: p.id,
        }
    }
}

/// One corner of a shell's triangle as `vs_shell` reads it (`ShellVertex`
/// in the skeleton).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct ShellVertex {
    pub(super) position: [f32; 3],
    pub(super) params: [f32; 2],
    pub(super) surface: u32,
    pub(super) reach: f32,
    pub(super) facing: [f32; 4],
    pub(super) sphere: [f32; 4],
    pub(super) bulges: u32,
}

impl From<&ShellCorner> for ShellVertex {
    fn from(c: &ShellCorner) -> ShellVertex {
        ShellVertex {
            position: c.position.as_vec3().to_array(),
            params: c.params.as_vec2().to_array(),
            surface: c.surface,
            reach: c.reach as f32,
            facing: c
                .facing
                .axis
                .as_vec3()
                .extend(c.facing.spread as f32)
                .to_array(),
            sphere: c
                .sphere
                .center
                .as_vec3()
                .extend(c.sphere.radius as f32)
                .to_array(),
            bulges: u32::from(c.bulges),
        }
    }
}

/// `PolygonCorner`'s, `ShellVertex`'s and `ProxyInstance`'s layouts.
pub(super) const POLYGON_ATTRIBUTES: [wgpu::VertexAttribute; 7] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Uint32, 2 => Float32x4,
    3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
];
pub(super) const SHELL_ATTRIBUTES: [wgpu::VertexAttribute; 7] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x2, 2 => Uint32, 3 => Float32,
    4 => Float32x4, 5 => Float32x4, 6 => Uint32
];
pub(super) const BOX_ATTRIBUTES: [wgpu::VertexAttribute; 7] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3,
    4 => Float32x3, 5 => Float32x3, 6 => Uint32
];
