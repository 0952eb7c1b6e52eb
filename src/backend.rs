//! naga IR → shader text and binaries, one function per target. Every
//! target is written from the same validated, constant-baked module.

use crate::look::{ShadeMode, CAMERA_FIELDS, EMBEDDING_FIELDS};
use crate::shader::ShaderModule;
use naga::back;

/// Shader languages tpps writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// WGSL, for WebGPU.
    Wgsl,
    /// SPIR-V 1.0 words, for Vulkan.
    Spirv,
    /// Desktop GLSL 4.50.
    Glsl,
    /// GLSL ES 3.00 (WebGL 2); 3.10 where the shader reads the trees'
    /// storage buffer (any curved or flat face).
    GlslEs,
    /// One GLSL ES 3.00 fragment file with ShaderToy's `mainImage`.
    ShaderToy,
    /// Metal Shading Language 2.0.
    Msl,
    /// HLSL for shader model 5.1.
    Hlsl,
    /// One self-contained HTML page that draws the solid with WebGPU
    /// (`render::page`), around the module's WGSL.
    Html,
}

impl Target {
    /// The targets whose files end in `path`'s extension, the one such a
    /// file gets first; None for another extension.
    pub fn from_path(path: &std::path::Path) -> Option<&'static [Target]> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match extension.as_str() {
            "wgsl" => &[Target::Wgsl],
            "spv" => &[Target::Spirv],
            "glsl" | "frag" | "vert" => &[Target::Glsl, Target::GlslEs, Target::ShaderToy],
            "metal" | "msl" => &[Target::Msl],
            "hlsl" => &[Target::Hlsl],
            "html" | "htm" => &[Target::Html],
            _ => return None,
        })
    }

    /// What a file of the target holds, in words.
    pub fn words(self) -> &'static str {
        match self {
            Target::Wgsl => "WGSL",
            Target::Spirv => "SPIR-V",
            Target::Glsl | Target::GlslEs | Target::ShaderToy => "GLSL",
            Target::Html => "HTML",
            Target::Msl => "MSL",
            Target::Hlsl => "HLSL",
        }
    }

    /// Whether the target's file holds binary words, not text.
    pub fn is_binary(self) -> bool {
        self == Target::Spirv
    }
}

/// The pipeline stage, for targets that write one stage per file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stage {
    /// The vertex stage, `vs_main`.
    Vertex,
    /// The fragment stage, `fs_main` (the default).
    #[default]
    Fragment,
    /// The fragment stage that writes depth and discards misses, for
    /// drawing into a scene, `fs_embed`.
    Embedded,
}

impl Stage {
    /// The stage a GLSL file's extension names: `.vert` the vertex stage,
    /// `.frag` the fragment stage; None for any other.
    pub fn from_path(path: &std::path::Path) -> Option<Stage> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "vert" => Some(Stage::Vertex),
            "frag" => Some(Stage::Fragment),
            _ => None,
        }
    }

    fn entry_point(self) -> (naga::ShaderStage, &'static str) {
        match self {
            Stage::Vertex => (naga::ShaderStage::Vertex, "vs_main"),
            Stage::Fragment => (naga::ShaderStage::Fragment, "fs_main"),
            Stage::Embedded => (naga::ShaderStage::Fragment, "fs_embed"),
        }
    }
}

/// A naga back end refused the validated module, or what tpps writes
/// around its output did not find what it expects: a compiler bug.
#[derive(Debug, thiserror::Error)]
#[error("internal compiler error: the {target:?} back end failed: {failure}")]
pub struct BackendError {
    /// The target whose back end failed.
    pub target: Target,
    /// What failed.
    #[source]
    pub failure: BackendFailure,
}

/// What a [`BackendError`] failed on.
#[derive(Debug, thiserror::Error)]
pub enum BackendFailure {
    /// naga's WGSL writer.
    #[error(transparent)]
    Wgsl(#[from] back::wgsl::Error),
    /// naga's SPIR-V writer.
    #[error(transparent)]
    Spirv(#[from] back::spv::Error),
    /// naga's GLSL writer.
    #[error(transparent)]
    Glsl(#[from] back::glsl::Error),
    /// naga's Metal writer.
    #[error(transparent)]
    Msl(#[from] back::msl::Error),
    /// naga's HLSL writer.
    #[error(transparent)]
    Hlsl(#[from] back::hlsl::Error),
    /// tpps's own part of the file (ShaderToy's wrapping of naga's GLSL,
    /// Metal's buffer slots).
    #[error("{0}")]
    Assembly(String),
}

/// The error of `target`'s back end failing on `e`.
fn failed<E: Into<BackendFailure>>(target: Target) -> impl Fn(E) -> BackendError {
    move |e| BackendError {
        target,
        failure: e.into(),
    }
}

/// The error of tpps's own writing for `target` failing: `what`.
fn assembly(target: Target, what: String) -> BackendError {
    BackendError {
        target,
        failure: BackendFailure::Assembly(what),
    }
}

/// The comment a generated file of `m` starts with: how to bind and draw
/// it; the `Embedding` uniform where the file holds `fs_embed`
/// (`embedding`); a scene's shapes and solids where `m` is a scene's.
fn interface(target: Target, embedding: bool, m: &ShaderModule) -> String {
    let (binding, embedding_binding, tree_binding) = match target {
        Target::Wgsl | Target::Spirv | Target::Html => (
            "@group(0) @binding(0)",
            "@group(0) @binding(1)",
            "@group(0) @binding(2)",
        ),
        Target::Glsl | Target::GlslEs => (
            "the uniform block Camera_block_0Fragment (no binding qualifier: bind it by name)",
            "the uniform block Embedding_block_1Fragment",
            "the buffer block tree_block_2Fragment",
        ),
        Target::Msl => (
            "[[buffer(0)]]",
            "[[buffer(1)]]",
            "[[buffer(2)]], its byte length (one uint) in [[buffer(3)]]",
        ),
        Target::Hlsl => (
            "cbuffer view : register(b0)",
            "cbuffer embedding : register(b1)",
            "tree : register(t2)",
        ),
        Target::ShaderToy => ("none (ShaderToy's iResolution and iMouse)", "", ""),
    };
    let what = match m.scene {
        Some(_) => "the shapes of a scene",
        None => "one solid",
    };
    let mut out = format!(
        "// Generated by tpps: a ray caster of {what}.\n\
         //\n\
         // Uniform `view` (struct Camera), {binding}: {n} vec4s, std140, {bytes} bytes:\n",
        n = CAMERA_FIELDS.len(),
        bytes = 16 * CAMERA_FIELDS.len()
    );
    for (name, meaning) in CAMERA_FIELDS {
        out += &format!("//   {name:<10} {meaning}\n");
    }
    if embedding {
        out += &format!(
            "// Uniform `embedding` (struct Embedding), {embedding_binding}, read by fs_embed only:\n"
        );
        for (name, meaning) in EMBEDDING_FIELDS {
            out += &format!("//   {name:<10} {meaning}\n");
        }
    }
    if !m.tree.is_empty() {
        out += &format!(
            "// Storage buffer `tree` (struct TreeNode array, read only), {tree_binding}: {n} nodes of\n\
             // {size} bytes, the enclosure trees the search walks (`tpps compile --trees FILE` writes them).\n",
            n = m.tree.len(),
            size = std::mem::size_of::<crate::shader::tree::TreeNode>()
        );
    }
    let modes: Vec<String> = ShadeMode::ALL
        .iter()
        .map(|(mode, name)| {
            format!(
                "{} {}",
                *mode as u32,
                name.trim_start_matches("SHADE_").to_lowercase()
            )
        })
        .collect();
    if let Some(scene) = &m.scene {
        return out + &format!("// Shading modes: {}.\n", modes.join(", ")) + scene + "\n";
    }
    out += &format!(
        "// Shading modes: {}.\n\
         // Entry points: vs_main (vertex: draw 3 vertices, no buffers, the full-screen\n\
         // triangle), fs_main (fragment: the colour at location 0, RGBA, gamma\n\
         // applied: draw into a non-sRGB target) and fs_embed (fragment: the same colour\n\
         // and the hit's depth by `embedding.clip`, misses discarded: draw it with a depth\n\
         // attachment, depth test less, into a pass with other geometry).\n\n",
        modes.join(", ")
    );
    out
}

/// WGSL, for WebGPU.
pub fn wgsl(m: &ShaderModule) -> Result<String, BackendError> {
    back::wgsl::write_string(&m.module, &m.info, back::wgsl::WriterFlags::empty())
        .map(|text| interface(Target::Wgsl, true, m) + &text)
        .map_err(failed(Target::Wgsl))
}

/// SPIR-V 1.0 for Vulkan. The writer flags are set explicitly (no debug
/// info), so the words do not depend on how tpps itself was built.
pub fn spirv(m: &ShaderModule) -> Result<Vec<u32>, BackendError> {
    let options = back::spv::Options {
        lang_version: (1, 0),
        flags: back::spv::WriterFlags::ADJUST_COORDINATE_SPACE
            | back::spv::WriterFlags::LABEL_VARYINGS,
        ..Default::default()
    };
    back::spv::write_vec(&m.module, &m.info, &options, None).map_err(failed(Target::Spirv))
}

/// One stage as GLSL 4.50 core, or when `es` GLSL ES 3.00 (3.10 where the
/// shader reads the trees' storage buffer, which 3.00 has not).
pub fn glsl(m: &ShaderModule, stage: Stage, es: bool) -> Result<String, BackendError> {
    let target = if es { Target::GlslEs } else { Target::Glsl };
    let version = if es {
        back::glsl::Version::new_gles(if m.tree.is_empty() { 300 } else { 310 })
    } else {
        back::glsl::Version::Desktop(450)
    };
    let (shader_stage, entry_point) = stage.entry_point();
    let text = write_glsl(m, target, version, shader_stage, entry_point)?;
    // GLSL ES wants `#version` before anything, comments too.
    let (version_line, rest) = text.split_once('\n').unwrap_or((&text, ""));
    let embedding = stage == Stage::Embedded;
    Ok(format!(
        "{version_line}\n{}{rest}",
        interface(target, embedding, m)
    ))
}

fn write_glsl(
    m: &ShaderModule,
    target: Target,
    version: back::glsl::Version,
    shader_stage: naga::ShaderStage,
    entry_point: &str,
) -> Result<String, BackendError> {
    let options = back::glsl::Options {
        version,
        ..Default::default()
    };
    let pipeline = back::glsl::PipelineOptions {
        shader_stage,
        entry_point: entry_point.to_string(),
        multiview: None,
    };
    let mut out = String::new();
    let mut writer = back::glsl::Writer::new(
        &mut out,
        &m.module,
        &m.info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .map_err(failed(target))?;
    writer.write().map_err(failed(target))?;
    Ok(out)
}

/// ShaderToy's dialect: naga's GLSL ES 3.00 of a standalone module's one
/// entry point (`fs_shadertoy` of a solid, `fs_shadertoy_scene` of a
/// scene), with what ShaderToy provides itself taken out (the version line,
/// the entry point's uniform block, output and `main`) and a `mainImage`
/// calling the function the entry point calls (`shadertoy_image`,
/// `scene_image`) put in their place.
pub fn shadertoy(m: &ShaderModule) -> Result<String, BackendError> {
    let broken = |what: &str| {
        assembly(
            Target::ShaderToy,
            format!("naga's GLSL has no {what} to replace"),
        )
    };
    let [entry] = &m.module.entry_points[..] else {
        return Err(assembly(
            Target::ShaderToy,
            format!(
                "a standalone module has one entry point, not {}",
                m.module.entry_points.len()
            ),
        ));
    };
    let image = entry
        .function
        .body
        .iter()
        .find_map(|s| match s {
            naga::Statement::Call { function, .. } => m.module.functions[*function].name.clone(),
            _ => None,
        })
        .ok_or_else(|| broken("call of the picture's function"))?;
    let glsl = write_glsl(
        m,
        Target::ShaderToy,
        back::glsl::Version::new_gles(300),
        naga::ShaderStage::Fragment,
        &entry.name,
    )?;
    let mut lines: Vec<&str> = glsl.lines().collect();
    let main = lines
        .iter()
        .rposition(|l| *l == "void main() {")
        .ok_or_else(|| broken("`main`"))?;
    lines.truncate(main);
    let interface = |l: &&str| {
        l.starts_with("#version ")
            || (l.starts_with("layout(std140) uniform ShaderToyInputs_block"))
            || l.starts_with("layout(location = 0) out ")
    };
    let removed = lines.iter().filter(|l| interface(l)).count();
    if removed != 3 {
        return Err(broken("version line, input block and output"));
    }
    lines.retain(|l| !interface(l));
    // The input struct, unused once its block is gone.
    if let Some(start) = lines.iter().position(|l| *l == "struct ShaderToyInputs {") {
        let end = start
            + lines[start..]
                .iter()
                .position(|l| *l == "};")
                .ok_or_else(|| broken("end of `ShaderToyInputs`"))?;
        lines.drain(start..=end);
    }
    if !lines
        .iter()
        .any(|l| l.starts_with(&format!("vec4 {image}(")))
    {
        return Err(broken(&format!("`{image}`")));
    }
    let what = if m.scene.is_some() { "scene" } else { "solid" };
    let mut out = format!(
        "// Generated by tpps (naga GLSL ES 3.00). Paste into ShaderToy's Image tab;\n\
         // drag with the mouse to orbit the {what}.\n",
    );
    if let Some(scene) = &m.scene {
        out += scene;
    }
    for line in lines {
        out.push_str(line);
        out.push('\n');
    }
    out.push_str(&format!(
        "// ShaderToy counts fragCoord rows from the bottom, tpps from the top.\n\
         void mainImage(out vec4 fragColor, in vec2 fragCoord) {{\n    \
         fragColor = {image}(vec2(fragCoord.x, iResolution.y - fragCoord.y), iResolution.xy, iMouse);\n\
         }}\n",
    ));
    Ok(out)
}

/// Metal Shading Language 2.0. Each uniform takes a Metal buffer slot in
/// the order of its (group, binding), from 0: `view` is `[[buffer(0)]]`,
/// as SPIRV-Cross assigns them from the SPIR-V.
pub fn msl(m: &ShaderModule) -> Result<String, BackendError> {
    let mut bindings: Vec<naga::ResourceBinding> = m
        .module
        .global_variables
        .iter()
        .filter_map(|(_, var)| var.binding)
        .collect();
    bindings.sort();
    let mut resources = back::msl::BindingMap::new();
    for (slot, binding) in bindings.into_iter().enumerate() {
        let buffer = u8::try_from(slot).map_err(|_| {
            assembly(
                Target::Msl,
                "more uniforms than Metal has buffer slots".to_string(),
            )
        })?;
        let target = back::msl::BindTarget {
            buffer: Some(buffer),
            ..Default::default()
        };
        resources.insert(binding, target);
    }
    // The slot after them holds the byte lengths of the runtime-sized
    // buffers (the trees'), which naga's MSL checks its indices against.
    let sizes_buffer = u8::try_from(resources.len()).ok();
    let per_entry_point_map = m
        .module
        .entry_points
        .iter()
        .map(|e| {
            let resources = back::msl::EntryPointResources {
                resources: resources.clone(),
                sizes_buffer,
                ..Default::default()
            };
            (e.name.clone(), resources)
        })
        .collect();
    let options = back::msl::Options {
        lang_version: (2, 0),
        per_entry_point_map,
        // A binding without a slot is an error here, not `[[user(fake0)]]`.
        fake_missing_bindings: false,
        ..Default::default()
    };
    back::msl::write_string(
        &m.module,
        &m.info,
        &options,
        &back::msl::PipelineOptions::default(),
    )
    .map(|(text, _)| interface(Target::Msl, true, m) + &text)
    .map_err(failed(Target::Msl))
}

/// HLSL for shader model 5.1.
pub fn hlsl(m: &ShaderModule) -> Result<String, BackendError> {
    let options = back::hlsl::Options::default();
    let pipeline = back::hlsl::PipelineOptions::default();
    let mut out = String::new();
    back::hlsl::Writer::new(&mut out, &options, &pipeline)
        .write(&m.module, &m.info, None)
        .map_err(failed(Target::Hlsl))?;
    Ok(interface(Target::Hlsl, true, m) + &out)
}
