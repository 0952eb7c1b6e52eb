//! The accuracy table: for every example, wrong pixels (hit mask, and face
//! where both hit, against the dense f64 reference, eight viewpoints) and
//! the largest normal error on interior pixels, for
//! the exact method on the GPU and the CPU and for the paper's method on the
//! GPU.
//! `cargo bench --bench accuracy [-- WIDTH HEIGHT]` (default 96×72).

mod examples;

use tpps::render::accuracy::measure;
use tpps::render::gpu::GpuRenderer;
use tpps::Method;

fn main() {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (width, height) = match args.as_slice() {
        [w, h, ..] => (*w, *h),
        _ => (96, 72),
    };
    let gpu = GpuRenderer::new().expect("a GPU adapter");
    println!(
        "adapter: {}; {width}×{height}, 8 views each",
        gpu.adapter_name()
    );
    println!("| solid | pixels | exact, GPU proxies | exact, GPU full-screen | exact, CPU | paper, GPU | proxies, face | full-screen, face | exact, CPU, face | paper, GPU, face | proxies, normal | full-screen, normal | exact, CPU, normal | paper, GPU, normal |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for path in examples::paths() {
        let source = std::fs::read_to_string(&path).unwrap();
        let exact = tpps::compile_with(&source, Method::Exact).unwrap();
        let paper = tpps::compile_with(&source, Method::Paper).unwrap();
        let a = measure(&gpu, &exact, &paper, width, height).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy();
        println!(
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1}° | {:.1}° | {:.1}° | {:.1}° |",
            a.pixels,
            a.exact_gpu.mask,
            a.fullscreen_gpu.mask,
            a.exact_cpu.mask,
            a.paper_gpu.mask,
            a.exact_gpu.face,
            a.fullscreen_gpu.face,
            a.exact_cpu.face,
            a.paper_gpu.face,
            a.exact_gpu.normal_deg,
            a.fullscreen_gpu.normal_deg,
            a.exact_cpu.normal_deg,
            a.paper_gpu.normal_deg
        );
    }
}
