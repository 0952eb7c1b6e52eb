//! naga IR → shader text and binaries, one function per target. Every
//! target is written from the same validated, constant-baked module.

use crate::shader::ShaderModule;
use naga::back;
use std::fmt;

/// Shader languages tpps writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// WGSL, for WebGPU.
    Wgsl,
    /// SPIR-V 1.0 words, for Vulkan.
    Spirv,
    /// Desktop GLSL 4.50.
    Glsl,
    /// GLSL ES 3.00 (WebGL 2).
    GlslEs,
    /// One GLSL ES 3.00 fragment file with ShaderToy's `mainImage`.
    ShaderToy,
    /// Metal Shading Language 2.0.
    Msl,
    /// HLSL for shader model 5.1.
    Hlsl,
}

/// The pipeline stage, for targets that write one stage per file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stage {
    /// The vertex stage, `vs_main`.
    Vertex,
    /// The fragment stage, `fs_main` (the default).
    #[default]
    Fragment,
}

impl Stage {
    fn entry_point(self) -> (naga::ShaderStage, &'static str) {
        match self {
            Stage::Vertex => (naga::ShaderStage::Vertex, "vs_main"),
            Stage::Fragment => (naga::ShaderStage::Fragment, "fs_main"),
        }
    }
}

/// A naga back end refused the module: a compiler bug.
#[derive(Clone, Debug, PartialEq)]
pub struct BackendError {
    /// The target whose back end failed.
    pub target: Target,
    /// The back end's error message.
    pub message: String,
}

impl fmt::Display for BackendError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "internal compiler error: the {:?} back end failed: {}",
            self.target, self.message
        )
    }
}

impl std::error::Error for BackendError {}

fn failed(target: Target) -> impl Fn(&dyn fmt::Display) -> BackendError {
    move |e| BackendError {
        target,
        message: e.to_string(),
    }
}

/// WGSL, for WebGPU.
pub fn wgsl(m: &ShaderModule) -> Result<String, BackendError> {
    back::wgsl::write_string(&m.module, &m.info, back::wgsl::WriterFlags::empty())
        .map_err(|e| failed(Target::Wgsl)(&e))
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
    back::spv::write_vec(&m.module, &m.info, &options, None).map_err(|e| failed(Target::Spirv)(&e))
}

/// One stage as GLSL 4.50 core, or GLSL ES 3.00 when `es`.
pub fn glsl(m: &ShaderModule, stage: Stage, es: bool) -> Result<String, BackendError> {
    let target = if es { Target::GlslEs } else { Target::Glsl };
    let version = if es {
        back::glsl::Version::new_gles(300)
    } else {
        back::glsl::Version::Desktop(450)
    };
    let (shader_stage, entry_point) = stage.entry_point();
    write_glsl(m, target, version, shader_stage, entry_point)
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
    .map_err(|e| failed(target)(&e))?;
    writer.write().map_err(|e| failed(target)(&e))?;
    Ok(out)
}

/// ShaderToy's dialect: naga's GLSL ES 3.00 of a standalone module's
/// `fs_shadertoy`, with what ShaderToy provides itself taken out (the
/// version line, the entry point's uniform block, output and `main`) and a
/// `mainImage` calling the module's `shadertoy_image` put in their place.
pub fn shadertoy(m: &ShaderModule) -> Result<String, BackendError> {
    let glsl = write_glsl(
        m,
        Target::ShaderToy,
        back::glsl::Version::new_gles(300),
        naga::ShaderStage::Fragment,
        "fs_shadertoy",
    )?;
    let broken = |what: &str| BackendError {
        target: Target::ShaderToy,
        message: format!("naga's GLSL has no {what} to replace"),
    };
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
    if !lines.iter().any(|l| l.starts_with("vec4 shadertoy_image(")) {
        return Err(broken("`shadertoy_image`"));
    }
    let mut out = String::from(
        "// Generated by tpps (naga GLSL ES 3.00). Paste into ShaderToy's Image tab;\n\
         // drag with the mouse to orbit the solid.\n",
    );
    for line in lines {
        out.push_str(line);
        out.push('\n');
    }
    out.push_str(
        "// ShaderToy counts fragCoord rows from the bottom, tpps from the top.\n\
         void mainImage(out vec4 fragColor, in vec2 fragCoord) {\n    \
         fragColor = shadertoy_image(vec2(fragCoord.x, iResolution.y - fragCoord.y), iResolution.xy, iMouse);\n\
         }\n",
    );
    Ok(out)
}

/// Metal Shading Language 2.0.
pub fn msl(m: &ShaderModule) -> Result<String, BackendError> {
    let options = back::msl::Options {
        lang_version: (2, 0),
        ..Default::default()
    };
    back::msl::write_string(
        &m.module,
        &m.info,
        &options,
        &back::msl::PipelineOptions::default(),
    )
    .map(|(text, _)| text)
    .map_err(|e| failed(Target::Msl)(&e))
}

/// HLSL for shader model 5.1.
pub fn hlsl(m: &ShaderModule) -> Result<String, BackendError> {
    let options = back::hlsl::Options::default();
    let pipeline = back::hlsl::PipelineOptions::default();
    let mut out = String::new();
    back::hlsl::Writer::new(&mut out, &options, &pipeline)
        .write(&m.module, &m.info, None)
        .map_err(|e| failed(Target::Hlsl)(&e))?;
    Ok(out)
}
