//! Arbitrary bytes through parse → check → codegen → validate: either
//! diagnostics, or a module that naga validates; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let source = String::from_utf8_lossy(data);
    match tpps::compile(&source) {
        Ok(compiled) => {
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
                .validate(compiled.naga_module())
                .expect("tpps::compile returns validated modules");
        }
        Err(diagnostics) => {
            assert!(diagnostics.has_errors());
            let _ = diagnostics.render("fuzz.tpps", &source, false);
        }
    }
});
