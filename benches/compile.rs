//! How long `tpps compile` takes on a 50-line solid (benches/fifty-lines.tpps):
//! parse, check, build and validate the naga module, write WGSL and SPIR-V.
//! `cargo bench --bench compile` prints the median and spread of the runs.

use std::time::{Duration, Instant};

const RUNS: usize = 40;

fn time(f: impl Fn()) -> Vec<Duration> {
    f(); // warm-up
    let mut times: Vec<Duration> = (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .collect();
    times.sort();
    times
}

fn report(what: &str, times: &[Duration]) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "{what:<34} median {:>8.3} ms   min {:>8.3} ms   max {:>8.3} ms   ({RUNS} runs)",
        ms(times[times.len() / 2]),
        ms(times[0]),
        ms(times[times.len() - 1])
    );
}

fn main() {
    let source = include_str!("fifty-lines.tpps");
    report(
        "check (parse, names, types, graph)",
        &time(|| {
            tpps::check_source(source).unwrap();
        }),
    );
    report(
        "compile to validated naga IR",
        &time(|| {
            tpps::compile(source).unwrap();
        }),
    );
    report(
        "compile and write WGSL",
        &time(|| {
            tpps::compile(source).unwrap().wgsl().unwrap();
        }),
    );
    report(
        "compile and write SPIR-V",
        &time(|| {
            tpps::compile(source).unwrap().spirv().unwrap();
        }),
    );
}
