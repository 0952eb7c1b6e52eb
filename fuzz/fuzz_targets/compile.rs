//! Arbitrary bytes through the whole of tpps: either diagnostics, or shaders
//! that every consumer reads back and pictures the GPU and the CPU agree on
//! (the invariant of `tests/integration/common/end_to_end.rs`, shared with the
//! proptests); never a panic, an abort or a blow-up.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;
use tpps::render::gpu::GpuRenderer;

#[path = "../../tests/integration/common/end_to_end.rs"]
mod end_to_end;

fuzz_target!(|data: &[u8]| {
    static GPU: OnceLock<GpuRenderer> = OnceLock::new();
    let gpu = GPU.get_or_init(|| GpuRenderer::new().expect("a GPU adapter (lavapipe)"));
    // Text that is not UTF-8 gets its diagnostic before anything else.
    let Ok(source) = tpps::syntax::decode(data) else {
        return;
    };
    if let Err(broken) = end_to_end::check(source, Some(gpu)) {
        panic!("{broken}: {source:?}");
    }
});
