//! The user guide (`docs/guide`, an mdBook) cannot rot: every command of its `console`
//! blocks runs from the repository root and must end with the exit status it shows (0,
//! or the `exit status N` line under it); its table of contents names every chapter and
//! only chapters that exist; the worked example's TOML is the example file; and the
//! command reference is what the command line's own help prints (regenerate it with
//! `PROBSYNTH_BLESS=1 cargo test --release --test guide`).
//!
//! Commands run are those starting with `probsynth`, `mkdir` or `bash`, through `bash -c`
//! with the built binary first on `PATH`; `cargo` and `pip` lines (building, installing)
//! are shown for the reader and not run here.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn guide() -> PathBuf {
    common::root().join("docs/guide/src")
}

fn chapters() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(guide())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .filter(|p| p.file_name().is_some_and(|n| n != "SUMMARY.md"))
        .collect();
    v.sort();
    v
}

/// The lines of every fenced block of `lang` in `text`.
fn blocks(text: &str, lang: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut cur: Option<Vec<String>> = None;
    for line in text.lines() {
        match &mut cur {
            None if line.trim_start() == format!("```{lang}") => cur = Some(Vec::new()),
            Some(b) if line.trim_start() == "```" => {
                out.push(std::mem::take(b));
                cur = None;
            }
            Some(b) => b.push(line.to_string()),
            None => {}
        }
    }
    out
}

#[test]
fn every_command_in_the_guide_runs_as_shown() {
    let bin = Path::new(env!("CARGO_BIN_EXE_probsynth")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    for ch in chapters() {
        let text = std::fs::read_to_string(&ch).unwrap();
        for block in blocks(&text, "console") {
            for (i, line) in block.iter().enumerate() {
                let Some(cmd) = line.strip_prefix("$ ") else {
                    continue;
                };
                let first = cmd.split_whitespace().next().unwrap_or("");
                if !matches!(first, "probsynth" | "mkdir" | "bash") {
                    continue;
                }
                let want: i32 = block
                    .get(i + 1)
                    .and_then(|l| l.strip_prefix("exit status "))
                    .map_or(0, |n| n.trim().parse().unwrap());
                let out = Command::new("bash")
                    .args(["-c", cmd])
                    .env("PATH", &path)
                    .current_dir(common::root())
                    .output()
                    .unwrap();
                let stderr = String::from_utf8_lossy(&out.stderr);
                assert!(
                    !stderr.contains("panicked"),
                    "{}: `{cmd}` panicked",
                    ch.display()
                );
                assert_eq!(
                    out.status.code(),
                    Some(want),
                    "{}: `{cmd}` ended with {:?}, the guide shows {want}\n{stderr}",
                    ch.display(),
                    out.status.code()
                );
                ran += 1;
            }
        }
    }
    assert!(ran >= 30, "only {ran} commands found in the guide");
}

#[test]
fn the_table_of_contents_names_every_chapter_and_no_other() {
    let summary = std::fs::read_to_string(guide().join("SUMMARY.md")).unwrap();
    let linked: Vec<String> = summary
        .split("](")
        .skip(1)
        .map(|s| s.split(')').next().unwrap().to_string())
        .collect();
    for l in &linked {
        assert!(
            guide().join(l).is_file(),
            "SUMMARY.md links {l}, which is missing"
        );
    }
    for ch in chapters() {
        let name = ch.file_name().unwrap().to_string_lossy().to_string();
        assert!(linked.contains(&name), "{name} is not in SUMMARY.md");
    }
    assert!(linked.len() >= 7, "at least six chapters and the reference");
}

#[test]
fn the_guides_links_lead_somewhere() {
    for ch in chapters().into_iter().chain([guide().join("SUMMARY.md")]) {
        let text = std::fs::read_to_string(&ch).unwrap();
        for target in text
            .split("](")
            .skip(1)
            .map(|s| s.split(')').next().unwrap())
        {
            if target.starts_with("http") || target.starts_with('#') {
                continue;
            }
            let path = target.split('#').next().unwrap();
            assert!(
                ch.parent().unwrap().join(path).exists(),
                "{}: the link `{target}` leads nowhere",
                ch.display()
            );
        }
    }
}

#[test]
fn the_worked_example_is_the_example_file() {
    let text = std::fs::read_to_string(guide().join("scenarios.md")).unwrap();
    let mut found = 0;
    for block in blocks(&text, "toml") {
        let Some(path) = block.first().and_then(|l| l.strip_prefix("# ")) else {
            continue;
        };
        if !path.starts_with("docs/guide/examples/") {
            continue;
        }
        let file = std::fs::read_to_string(common::root().join(path)).unwrap();
        // The file's own header comment is not shown in the guide.
        let body: Vec<&str> = file.lines().skip_while(|l| l.starts_with('#')).collect();
        let shown: Vec<&str> = block[1..].iter().map(String::as_str).collect();
        assert_eq!(shown, body, "scenarios.md's copy of {path}");
        found += 1;
    }
    assert_eq!(found, 1, "the worked example's whole file");
}

/// The reference chapter: the help of `probsynth` and of each command, as printed.
fn reference() -> String {
    let help = |args: &[&str]| -> String {
        let out = common::run_ok(args);
        String::from_utf8(out.stdout).unwrap()
    };
    fn commands(help: &str) -> Vec<String> {
        help.lines()
            .skip_while(|l| !l.starts_with("Commands:"))
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .filter_map(|l| l.split_whitespace().next().map(str::to_string))
            .filter(|c| c != "help")
            .collect()
    }
    let mut s = String::from(
        "# Command reference\n\nGenerated from the command line's own help (`probsynth <command> --help`); \
         `tests/guide.rs` checks that it matches, and `PROBSYNTH_BLESS=1 cargo test --release \
         --test guide` writes it again.\n",
    );
    let mut stack: Vec<Vec<String>> = vec![vec![]];
    while let Some(path) = stack.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let text = help(&args);
        s.push_str(&format!(
            "\n## `probsynth{}`\n\n```text\n{}```\n",
            path.iter().map(|p| format!(" {p}")).collect::<String>(),
            text
        ));
        for c in commands(&text).into_iter().rev() {
            let mut p = path.clone();
            p.push(c);
            stack.push(p);
        }
    }
    s
}

#[test]
fn the_command_reference_is_the_help_the_binary_prints() {
    let want = reference();
    let file = guide().join("reference.md");
    if std::env::var_os("PROBSYNTH_BLESS").is_some() {
        std::fs::write(&file, &want).unwrap();
    }
    let have = std::fs::read_to_string(&file).unwrap_or_default();
    assert!(
        have == want,
        "docs/guide/src/reference.md is not the binary's help: run \
         `PROBSYNTH_BLESS=1 cargo test --release --test guide` and commit it"
    );
}
