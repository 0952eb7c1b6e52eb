//! The solids in `examples/`, for the benchmarks, sorted by name.

pub fn paths() -> Vec<std::path::PathBuf> {
    let mut entries: Vec<_> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "tpps"))
        .collect();
    entries.sort();
    entries
}
