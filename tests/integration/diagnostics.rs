//! One bad file per diagnostic class in `tests/diagnostics/`, named after the
//! code it must produce. Each produces exactly that code, and its rendered
//! text is snapshot-tested.

use crate::common;

use std::collections::BTreeSet;

/// Each bad file's name and text (shown as `String::from_utf8_lossy` shows
/// it: one is not UTF-8, and its diagnostic says so).
fn bad_files() -> Vec<(String, String)> {
    let mut files: Vec<(String, Vec<u8>)> =
        std::fs::read_dir(common::root().join("tests/diagnostics"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "tpps"))
            .map(|p| {
                let name = p.file_stem().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read(&p).unwrap())
            })
            .collect();
    files.sort();
    files
        .into_iter()
        .map(|(name, bytes)| (name, String::from_utf8_lossy(&bytes).into_owned()))
        .collect()
}

/// The diagnostics of a bad file's bytes.
fn diagnostics_of(name: &str) -> tpps::diagnostic::Diagnostics {
    let path = common::root().join(format!("tests/diagnostics/{name}.tpps"));
    let bytes = std::fs::read(&path).unwrap();
    let source = match tpps::syntax::decode(&bytes) {
        Ok(source) => source,
        Err(d) => return tpps::diagnostic::Diagnostics(vec![d]),
    };
    // By its path, as `tpps check` reads it (imports are relative to it),
    // one solid asked for (E0037 for a scene).
    match tpps::check_scene_at(source, &path)
        .0
        .and_then(|s| s.into_only())
    {
        Ok(checked) => checked.warnings,
        Err(diagnostics) => diagnostics,
    }
}

#[test]
fn each_bad_file_produces_exactly_its_code() {
    for (name, _) in bad_files() {
        let expected = &name[..5];
        let codes: BTreeSet<&str> = diagnostics_of(&name)
            .iter()
            .map(|d| d.code.as_str())
            .collect();
        assert_eq!(codes, BTreeSet::from([expected]), "{name}");
    }
}

#[test]
fn rendered_diagnostics() {
    for (name, source) in bad_files() {
        let text = diagnostics_of(&name).render(&format!("{name}.tpps"), &source, false);
        insta::assert_snapshot!(name, text);
    }
}

#[test]
fn every_error_code_has_a_bad_file() {
    use tpps::diagnostic::Code;
    let covered: BTreeSet<String> = bad_files()
        .into_iter()
        .map(|(n, _)| n[..5].to_string())
        .collect();
    // Internal errors are compiler bugs: no source should produce them.
    let untestable = [Code::InternalError];
    for code in tpps::diagnostic::Code::ALL {
        if !untestable.contains(&code) {
            assert!(
                covered.contains(code.as_str()),
                "no bad file for {}",
                code.as_str()
            );
        }
    }
}

#[test]
fn errors_exit_non_zero_and_warnings_only_with_deny() {
    let run = |file: &str, deny: bool| {
        let mut cmd = common::tpps_command();
        cmd.arg("check").arg(file);
        if deny {
            cmd.arg("--deny-warnings");
        }
        cmd.output().unwrap()
    };
    let bad = run("tests/diagnostics/E0002-unknown-name.tpps", false);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("did you mean `B`?"));
    assert_eq!(
        run("tests/diagnostics/W0001-not-affine.tpps", false)
            .status
            .code(),
        Some(0)
    );
    assert_eq!(
        run("tests/diagnostics/W0001-not-affine.tpps", true)
            .status
            .code(),
        Some(1)
    );
    assert_eq!(
        run("examples/tetrahedron.tpps", true).status.code(),
        Some(0)
    );
    let missing = run("tests/diagnostics/no-such-file.tpps", false);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("cannot read"));
}

/// A byte order mark (which some editors write) is not a mistake.
#[test]
fn a_byte_order_mark_is_skipped() {
    let checked = tpps::check_source("\u{FEFF}M = (u, v, w)\n");
    assert!(checked.is_ok(), "{:?}", checked.err());
}

/// A lower-case `m` is the likeliest reason a file has no `M`: E0011 points
/// at it and says that names are case-sensitive; without one it does not.
#[test]
fn a_lower_case_m_is_pointed_at() {
    let source = "A = (0, 0, 0)\nB = (1, 0, 0)\nm = A*u + B*~u\n";
    let diagnostics = tpps::check_source(source).unwrap_err();
    let text = diagnostics.render("m.tpps", source, false);
    assert!(text.contains("E0011"), "{text}");
    assert!(
        text.contains("`m` is defined here") && text.contains("case-sensitive"),
        "{text}"
    );
    let without = "A = (0, 0, 0)\nN = A*u\n";
    let text = tpps::check_source(without)
        .unwrap_err()
        .render("n.tpps", without, false);
    assert!(!text.contains("case-sensitive"), "{text}");
}
