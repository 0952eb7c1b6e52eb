//! A compiled solid drawn into a render pass the caller owns, beside the
//! caller's own geometry: the pass's colour and depth attachments are the
//! caller's, and so is the camera (a view and a projection matrix). The
//! solid's fragments write the exact depth of each pixel's hit, so the
//! depth test sorts the solid and everything else both ways.
//!
//! What the caller must match:
//! - the colour attachment's format is the one given to
//!   [`EmbeddedSolid::new`], not sRGB (the shader applies gamma itself), one
//!   sample a pixel (no MSAA yet);
//! - the depth attachment's format is the one given, depth values as wgpu's
//!   clip space gives them (z / w in [0, 1], 0 at the near plane: not
//!   reverse-Z; a far plane at infinity is fine), test `Less`, the
//!   viewport's depth range 0..1; the caller's geometry uses the same view
//!   and projection;
//! - one view per solid per submission (`set_view` writes one buffer).
//!
//! Every pixel of the viewport runs the ray caster (a full-screen
//! triangle; writing depth turns early depth tests off).
//! - the bind group at group 0 is the solid's own
//!   ([`EmbeddedSolid::bind_group_layout`]: binding 0 the `Camera` uniform,
//!   [`super::gpu::CameraUniform`]; binding 1 the `Embedding` uniform,
//!   [`EmbeddingUniform`]; both read by the fragment stage only), set by
//!   [`EmbeddedSolid::draw`].

use super::camera::{Camera, Frame};
use super::gpu::{CameraUniform, GpuError};
use super::RenderOptions;
use crate::geom::{DMat4, DVec3};
use crate::Compiled;
use glam::DAffine3;
use std::borrow::Cow;

/// The skeleton's `Embedding` uniform, field for field (std140): the
/// caller's camera as `fs_embed` reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct EmbeddingUniform {
    /// The solid's coordinates to clip space: projection × view, columns.
    pub clip: [[f32; 4]; 4],
    /// The inverse of `clip`.
    pub unclip: [[f32; 4]; 4],
    /// xy: the viewport's top-left corner; zw: its size; in pixels.
    pub viewport: [f32; 4],
    /// The solid's coordinates to the world's: the identity, but for a
    /// shape placed in a scene.
    pub placement: [[f32; 4]; 4],
    /// The inverse transpose of `placement`'s linear part, for normals
    /// (columns, each padded to four as std140 lays out a mat3x3).
    pub normals: [[f32; 4]; 3],
}

impl EmbeddingUniform {
    /// Each field's offset in bytes, in the order of
    /// [`crate::look::EMBEDDING_FIELDS`].
    pub const FIELD_OFFSETS: [usize; 5] = {
        use std::mem::offset_of;
        [
            offset_of!(EmbeddingUniform, clip),
            offset_of!(EmbeddingUniform, unclip),
            offset_of!(EmbeddingUniform, viewport),
            offset_of!(EmbeddingUniform, placement),
            offset_of!(EmbeddingUniform, normals),
        ]
    };
}

/// The caller's camera: where the eye is and what it sees, as the
/// caller's own geometry is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmbeddedView {
    /// World to eye (right-handed, the eye looking down −z).
    pub view: DMat4,
    /// Eye to clip space, wgpu's depth range (glam's
    /// `dcamera::rh::proj::directx::perspective`).
    pub projection: DMat4,
    /// The part of the target drawn into: x, y of its top-left corner,
    /// width, height, in pixels.
    pub viewport: [f32; 4],
}

impl EmbeddedView {
    /// The view and projection of a tpps camera (its eye, target, up and
    /// focal length, the whole image its viewport) with depth from `near`
    /// to `far`: the rays of `fs_embed` are then the renderers' rays.
    pub fn of(camera: &Camera, near: f64, far: f64) -> EmbeddedView {
        let (w, h) = (camera.width as f64, camera.height as f64);
        let fov = 2.0 * (0.5 / camera.focal).atan();
        // From the camera's own frame, which stays defined where the eye
        // looks along the vertical.
        let frame = camera.frame();
        let to_world = DMat4::from_cols(
            frame.right.extend(0.0),
            frame.up.extend(0.0),
            (-frame.forward).extend(0.0),
            camera.eye.extend(1.0),
        );
        EmbeddedView {
            view: to_world.inverse(),
            // wgpu's clip space is Direct3D's: depth in [0, 1], y up.
            projection: glam::dcamera::rh::proj::directx::perspective(fov, w / h, near, far),
            viewport: [0.0, 0.0, w as f32, h as f32],
        }
    }

    /// The uniforms of this view with the look of `options` (colours,
    /// shading, section; the lights in the eye's frame as
    /// [`super::Style::lights`] places them).
    pub fn uniforms(&self, options: &RenderOptions) -> (CameraUniform, EmbeddingUniform) {
        self.placed_uniforms(options, &DAffine3::IDENTITY)
    }

    /// [`EmbeddedView::uniforms`] for a shape placed in the world by
    /// `placement` (its coordinates to the world's): the rays are traced in
    /// the shape's coordinates, and the section plane with them.
    pub fn placed_uniforms(
        &self,
        options: &RenderOptions,
        placement: &DAffine3,
    ) -> (CameraUniform, EmbeddingUniform) {
        let to_world = self.view.inverse();
        let eye = to_world.transform_point3(DVec3::ZERO);
        let frame = Frame {
            right: to_world.transform_vector3(DVec3::X).normalize(),
            up: to_world.transform_vector3(DVec3::Y).normalize(),
            forward: to_world.transform_vector3(DVec3::NEG_Z).normalize(),
        };
        // The focal length in image heights (the projection's y scale is
        // 1 / tan(fov / 2) = 2 f), for the uniform's completeness: fs_embed
        // takes its rays from the matrices.
        let focal = 0.5 * self.projection.y_axis.y;
        let [_, _, width, height] = self.viewport;
        let placed = RenderOptions {
            section: options.section.map(|plane| plane.pulled_back(placement)),
            ..*options
        };
        let camera =
            CameraUniform::with_frame(eye, &frame, focal, (width as f64, height as f64), &placed);
        let to_world = DMat4::from(*placement);
        let clip = self.projection * self.view * to_world;
        let normals = placement.matrix3.inverse().transpose().as_mat3();
        let embedding = EmbeddingUniform {
            clip: clip.as_mat4().to_cols_array_2d(),
            unclip: clip.inverse().as_mat4().to_cols_array_2d(),
            viewport: self.viewport,
            placement: to_world.as_mat4().to_cols_array_2d(),
            normals: [normals.x_axis, normals.y_axis, normals.z_axis].map(|c| c.extend(0.0).into()),
        };
        (camera, embedding)
    }
}

/// A compiled solid ready to draw into a caller's render pass.
pub struct EmbeddedSolid {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    trees: wgpu::Buffer,
    own: EmbeddedInstance,
}

/// The uniforms of one draw of an [`EmbeddedSolid`]: a shape drawn at
/// several places in one submission has one each.
pub struct EmbeddedInstance {
    camera: wgpu::Buffer,
    embedding: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl EmbeddedInstance {
    fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        trees: &wgpu::Buffer,
    ) -> EmbeddedInstance {
        let sizes = [
            std::mem::size_of::<CameraUniform>(),
            std::mem::size_of::<EmbeddingUniform>(),
        ];
        let (buffers, bind_group) =
            super::gpu::uniforms(device, layout, &sizes.map(|s| s as u64), Some(trees));
        let [camera, embedding]: [wgpu::Buffer; 2] =
            buffers.try_into().expect("a buffer each size");
        EmbeddedInstance {
            camera,
            embedding,
            bind_group,
        }
    }

    /// Writes the camera, the look and where the shape stands (its
    /// coordinates to the world's) for the next draws of this instance.
    pub fn set_view(
        &self,
        queue: &wgpu::Queue,
        view: &EmbeddedView,
        options: &RenderOptions,
        placement: &DAffine3,
    ) {
        let (camera, embedding) = view.placed_uniforms(options, placement);
        queue.write_buffer(&self.camera, 0, bytemuck::bytes_of(&camera));
        queue.write_buffer(&self.embedding, 0, bytemuck::bytes_of(&embedding));
    }
}

impl EmbeddedSolid {
    /// The layout of the solid's bind group (group 0): binding 0 the
    /// `Camera` uniform, binding 1 the `Embedding` uniform, binding 2 the
    /// enclosure trees' storage buffer (`Compiled::tree`), all for the
    /// fragment stage.
    pub fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
        let uniform = |binding: u32, size: usize| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(size as u64),
            },
            count: None,
        };
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tpps embedded solid"),
            entries: &[
                uniform(0, std::mem::size_of::<CameraUniform>()),
                uniform(1, std::mem::size_of::<EmbeddingUniform>()),
                super::gpu::tree_layout_entry(),
            ],
        })
    }

    /// Prepares `compiled` (its module's `vs_main` and `fs_embed`) for
    /// passes with a `color` attachment and a `depth` attachment of these
    /// formats.
    pub fn new(
        device: &wgpu::Device,
        compiled: &Compiled,
        color: wgpu::TextureFormat,
        depth: wgpu::TextureFormat,
    ) -> Result<EmbeddedSolid, GpuError> {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tpps embedded solid"),
            source: wgpu::ShaderSource::Naga(Cow::Owned(compiled.naga_module().clone())),
        });
        let trees = super::gpu::tree_buffer(device, compiled.tree());
        EmbeddedSolid::with_shader(device, (&module, &trees), "fs_embed", color, depth)
    }

    /// [`EmbeddedSolid::new`] from a shader module made already (a
    /// scene's, [`crate::CompiledScene`]) with its trees' buffer
    /// ([`super::gpu::tree_buffer`] of `CompiledScene::tree`, shared by
    /// the scene's shapes), and its entry point `entry`, an `fs_embed`.
    pub fn with_shader(
        device: &wgpu::Device,
        (module, trees): (&wgpu::ShaderModule, &wgpu::Buffer),
        entry: &str,
        color: wgpu::TextureFormat,
        depth: wgpu::TextureFormat,
    ) -> Result<EmbeddedSolid, GpuError> {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let layout = Self::bind_group_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tpps embedded solid"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("tpps embedded solid"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth_state(depth)),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &[Some(color.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let own = EmbeddedInstance::new(device, &layout, trees);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        Ok(EmbeddedSolid {
            pipeline,
            layout,
            trees: trees.clone(),
            own,
        })
    }

    /// Writes the camera and the look for the next draws.
    pub fn set_view(&self, queue: &wgpu::Queue, view: &EmbeddedView, options: &RenderOptions) {
        self.own.set_view(queue, view, options, &DAffine3::IDENTITY);
    }

    /// Records the solid's draw into the caller's pass (its pipeline and
    /// bind group at group 0, one full-screen triangle): pixels that see
    /// the solid nearer than what the depth attachment holds take its
    /// colour and depth.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw_instance(pass, &self.own);
    }

    /// Uniforms for one more draw of the solid in the same submission
    /// (another place in a scene, or another view).
    pub fn instance(&self, device: &wgpu::Device) -> EmbeddedInstance {
        EmbeddedInstance::new(device, &self.layout, &self.trees)
    }

    /// [`EmbeddedSolid::draw`] with the uniforms of `instance`.
    pub fn draw_instance(&self, pass: &mut wgpu::RenderPass<'_>, instance: &EmbeddedInstance) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &instance.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// A texture of `format` and this size to draw into: with
/// `RENDER_ATTACHMENT`, and `COPY_SRC` so that
/// [`super::gpu::GpuRenderer::read_image`] reads a colour target back.
pub fn target(
    device: &wgpu::Device,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    let usage = wgpu::TextureUsages::COPY_SRC;
    super::gpu::attachment(device, (width, height), format, usage)
}

/// A render pass into `color`, cleared to `clear`, and `depth`, cleared to
/// 1 (the far plane, as the solid's depth test wants): one frame of a
/// scene the caller's geometry and embedded solids draw into.
pub fn scene_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    color: &wgpu::TextureView,
    depth: &wgpu::TextureView,
    clear: wgpu::Color,
) -> wgpu::RenderPass<'e> {
    depth_pass(encoder, (color, wgpu::LoadOp::Clear(clear)), (depth, 1.0))
}

/// A render pass into `color`, loaded as `load` says, and `depth`, cleared
/// to `far` (the far plane: 1, or 0 for reversed depth).
pub(crate) fn depth_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    (color, load): (&wgpu::TextureView, wgpu::LoadOp<wgpu::Color>),
    (depth, far): (&wgpu::TextureView, f32),
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("tpps scene"),
        color_attachments: &[Some(super::gpu::stored(color, load))],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(far),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A pipeline for the caller's own geometry in a pass shared with
/// embedded solids: `module`'s entry points `vs` and `fs`, its layout
/// derived from them, vertices in `buffers`, the colour format `color`
/// (no blending) and the depth state of [`depth_state`] for `depth`.
pub fn scene_pipeline(
    device: &wgpu::Device,
    module: &naga::Module,
    buffers: &[Option<wgpu::VertexBufferLayout>],
    color: wgpu::TextureFormat,
    depth: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("scene geometry"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(module.clone())),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("scene geometry"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers,
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(depth_state(depth)),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(color.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The depth state of geometry that shares a pass with embedded solids:
/// `format`, written, test `Less`.
pub fn depth_state(format: wgpu::TextureFormat) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::EmbeddingUniform;
    use std::mem::size_of;

    /// The Rust struct and the skeleton's `Embedding`, laid out by naga as a
    /// uniform: the same size, each member at the same offset.
    #[test]
    fn embedding_uniform_matches_the_skeleton() {
        let offsets = EmbeddingUniform::FIELD_OFFSETS;
        let names = crate::look::EMBEDDING_FIELDS.map(|(name, _)| name);
        assert_eq!(
            crate::shader::skeleton_layout("Embedding"),
            (
                size_of::<EmbeddingUniform>(),
                names.map(String::from).into_iter().zip(offsets).collect()
            )
        );
    }
}
