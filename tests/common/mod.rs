//! Helpers shared by the integration tests: loading bundled scenarios and running the
//! binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use probsynth::scenario::{self, Scenario};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every bundled scenario file, sorted by name.
pub fn bundled() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

/// Loads a bundled scenario by stem.
pub fn load(name: &str) -> Scenario {
    scenario::load(&root().join("specs").join(format!("{name}.toml"))).unwrap()
}

/// Loads scenario text given inline.
pub fn parse(text: &str) -> Scenario {
    scenario::parse_str(text, "inline", "inline").unwrap_or_else(|e| panic!("{e}"))
}

/// Runs the probsynth binary.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_probsynth"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

/// Runs the binary with `input` on its standard input.
pub fn run_stdin(args: &[&str], input: &[u8]) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_probsynth"))
        .args(args)
        .current_dir(root())
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

/// Runs the binary with a path argument.
pub fn run_path(args: &[&str], path: &Path) -> Output {
    let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    a.push(path.display().to_string());
    Command::new(env!("CARGO_BIN_EXE_probsynth"))
        .args(&a)
        .current_dir(root())
        .output()
        .unwrap()
}

/// Checks that a run failed as a user error: exit status 1, no panic, and every expected
/// phrase in its message.
pub fn assert_user_error(out: &Output, expect: &[&str], what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{what}: panic\n{stderr}");
    assert_eq!(
        out.status.code(),
        Some(1),
        "{what}: exit status {:?}\n{stderr}",
        out.status.code()
    );
    for e in expect {
        assert!(stderr.contains(e), "{what}: message lacks `{e}`:\n{stderr}");
    }
}

/// The `# expect: a | b` header of a corpus file.
pub fn expectations(text: &str) -> Vec<String> {
    let first = text.lines().next().unwrap_or("");
    first
        .strip_prefix("# expect:")
        .unwrap_or_else(|| panic!("corpus file without `# expect:` header: {first}"))
        .split('|')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// Runs the binary and fails the test, with its stderr, unless it succeeds.
pub fn run_ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs the binary, fails the test unless it succeeds, and parses its stdout as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = run_ok(args);
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: {e}\n{}", String::from_utf8_lossy(&out.stdout)))
}
