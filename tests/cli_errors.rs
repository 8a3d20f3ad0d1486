//! Malformed inputs given to the binary: each ends with exit status 1, no panic, and a
//! message containing the words its corpus file lists.

mod common;

#[test]
fn malformed_scenarios_are_clear_user_errors() {
    let dir = common::root().join("tests/malformed/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 15, "corpus too small: {}", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = common::expectations(&text);
        let out = common::run_path(&["explore"], &f);
        let e: Vec<&str> = expect.iter().map(String::as_str).collect();
        common::assert_user_error(&out, &e, &f.display().to_string());
    }
}

#[test]
fn a_missing_file_is_a_user_error() {
    let out = common::run(&["explore", "specs/does-not-exist.toml"]);
    common::assert_user_error(
        &out,
        &["does-not-exist.toml", "cannot read"],
        "missing file",
    );
}
