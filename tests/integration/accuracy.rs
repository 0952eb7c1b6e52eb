//! The accuracy harness over every example: the exact method, on the GPU
//! (through the proxies and full-screen) and the CPU, draws the reference's hit mask and faces from eight viewpoints
//! (no hole, no speck, no face behind another on a silhouette) and its
//! normals within 1.5° on the interior pixels; the paper
//! method's count is printed, not hidden (`cargo bench --bench accuracy`
//! prints the table at a larger size).

use crate::common;

use tpps::render::accuracy::measure;
use tpps::Method;

#[test]
fn exact_method_matches_the_reference_everywhere() {
    let gpu = common::gpu();
    let mut report = String::new();
    let mut failures = Vec::new();
    for (name, source) in common::examples() {
        let exact = tpps::compile_with(&source, Method::Exact).unwrap();
        let paper = tpps::compile_with(&source, Method::Paper).unwrap();
        let a = measure(gpu, &exact, &paper, 48, 36).unwrap();
        report.push_str(&format!(
            "{name:<16} exact gpu {:>4} / {:>4} / {:>4.1}°  full-screen gpu {:>4} / {:>4} / {:>4.1}°  exact cpu {:>4} / {:>4} / {:>4.1}°  paper gpu {:>5} / {:>5} / {:>5.1}°  of {} (mask / face / normal)\n",
            a.exact_gpu.mask,
            a.exact_gpu.face,
            a.exact_gpu.normal_deg,
            a.fullscreen_gpu.mask,
            a.fullscreen_gpu.face,
            a.fullscreen_gpu.normal_deg,
            a.exact_cpu.mask,
            a.exact_cpu.face,
            a.exact_cpu.normal_deg,
            a.paper_gpu.mask,
            a.paper_gpu.face,
            a.paper_gpu.normal_deg,
            a.pixels
        ));
        // Normals from bytes resolve about half a degree.
        let right =
            |w: &tpps::render::accuracy::Wrong| w.mask == 0 && w.face == 0 && w.normal_deg < 1.5;
        if !right(&a.exact_cpu) || !right(&a.exact_gpu) || !right(&a.fullscreen_gpu) {
            failures.push(name);
        }
    }
    println!("{report}");
    assert!(
        failures.is_empty(),
        "wrong pixels for the exact method:\n{report}"
    );
}
