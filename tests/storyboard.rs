//! Storyboards (`simulate --svg`, `policy --trace --svg`): the SVG renders (resvg, into
//! pixels that are not blank), it has a panel per step, and each panel names the action the
//! policy file gives in that panel's state and DFA state.

mod common;

use std::path::Path;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "probsynth-storyboard-{}-{name}",
        std::process::id()
    ));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Renders the SVG and returns (width, height, share of pixels that are not white).
fn render(svg: &Path, png: &Path) -> (u32, u32, f64) {
    let text = std::fs::read_to_string(svg).unwrap();
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(&text, &opt).expect("the storyboard is valid SVG");
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap.save_png(png).unwrap();
    let px = pixmap.data();
    let inked = px
        .chunks(4)
        .filter(|p| p[0] < 250 || p[1] < 250 || p[2] < 250)
        .count();
    (
        size.width(),
        size.height(),
        inked as f64 / (px.len() / 4) as f64,
    )
}

/// The panels' (state, DFA state, action) attributes.
fn panels(svg: &str) -> Vec<(String, String, String)> {
    let attr = |g: &str, k: &str| -> String {
        let key = format!("{k}=\"");
        let i = g.find(&key).unwrap_or_else(|| panic!("{k} missing in {g}")) + key.len();
        g[i..i + g[i..].find('"').unwrap()].to_string()
    };
    svg.split("<g class=\"panel\"")
        .skip(1)
        .map(|g| {
            let head = &g[..g.find('>').unwrap()];
            (
                attr(head, "data-state"),
                attr(head, "data-dfa"),
                attr(head, "data-action"),
            )
        })
        .collect()
}

#[test]
fn a_simulated_run_draws_a_panel_per_step_with_the_policys_actions() {
    let dir = tmp("simulate");
    let policy = dir.join("policy.json");
    let svg = dir.join("run.svg");
    common::run_ok(&[
        "synth",
        "specs/temporal3.toml",
        // A concrete table, whose entries name the panels' states as they are.
        "--encoding",
        "location",
        "--policy",
        policy.to_str().unwrap(),
        "--quiet",
    ]);
    let out = common::run_ok(&[
        "simulate",
        "specs/temporal3.toml",
        "--policy",
        policy.to_str().unwrap(),
        "--runs",
        "5",
        "--seed",
        "3",
        "--svg",
        svg.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&svg).unwrap();
    let ps = panels(&text);
    assert!(ps.len() >= 4, "{} panels", ps.len());
    // The first panel is the initial state; the last has no action (the run ended).
    assert_eq!(ps[0].0, "b1=r2c0,b2=r2c1,b3=else,human=near");
    assert_eq!(ps.last().unwrap().2, "");
    // Every panel's action is the policy file's in that product state.
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&policy).unwrap()).unwrap();
    let mut checked = 0;
    for (state, dfa, action) in &ps[..ps.len() - 1] {
        let e = table["entries"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["state"] == state.as_str() && e["dfa"].as_u64() == dfa.parse::<u64>().ok())
            .unwrap_or_else(|| panic!("{state} / {dfa} not in the policy file"));
        assert_eq!(e["action"].as_str().unwrap(), action, "{state} / {dfa}");
        // The panel's text says it too.
        assert!(text.contains(&format!(">action: {action}<")));
        checked += 1;
    }
    assert!(checked >= 3);
    // Every block of the scenario is drawn in every panel.
    assert_eq!(text.matches("data-object=\"b1\"").count(), ps.len());
    let (w, h, inked) = render(&svg, &dir.join("run.png"));
    assert!(w >= 1000 && h >= 300, "{w}x{h}");
    assert!(
        inked > 0.05,
        "the storyboard renders almost blank ({inked:.3} inked)"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_trace_storyboard_steps_the_dfa_like_policy_trace() {
    let dir = tmp("trace");
    let trace = dir.join("trace.txt");
    let svg = dir.join("trace.svg");
    let states = [
        "b1=r2c0,b2=r2c1,b3=else,human=near",
        "b1=r2c0,b2=r2c1,b3=else,human=away",
        "b1=r2c0,b2=r2c1,b3=gripper,human=away",
        "b1=r2c0,b2=r2c1,b3=r0c0,human=away",
    ];
    std::fs::write(&trace, states.join("\n") + "\n").unwrap();
    let out = common::run_ok(&[
        "policy",
        "specs/temporal3.toml",
        "--state",
        states[3],
        "--trace",
        trace.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    let last: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    let ps = panels(&text);
    assert_eq!(ps.len(), 4);
    for (k, (state, dfa, action)) in ps.iter().enumerate() {
        assert_eq!(state, states[k]);
        // Each prefix of the trace, asked of `policy --trace`, gives this panel's answer.
        std::fs::write(&trace, states[..=k].join("\n") + "\n").unwrap();
        let o = common::run_ok(&[
            "policy",
            "specs/temporal3.toml",
            "--state",
            states[k],
            "--trace",
            trace.to_str().unwrap(),
            "--json",
            "--quiet",
        ]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["dfa"].to_string(), *dfa, "panel {k}");
        assert_eq!(v["action"].as_str().unwrap(), action, "panel {k}");
    }
    // The last panel is the last answer; the DFA moved on when r0c0 was filled.
    assert_eq!(ps[3].2, last["action"].as_str().unwrap());
    assert_ne!(ps[2].1, ps[3].1);
    assert!(text.contains("human: away") && text.contains("human: near"));
    let (_, _, inked) = render(&svg, &dir.join("trace.png"));
    assert!(inked > 0.05, "{inked}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn svg_needs_a_trace() {
    let out = common::run(&[
        "policy",
        "specs/temporal3.toml",
        "--state",
        "b1=r2c0,b2=r2c1,b3=else,human=near",
        "--svg",
        "/tmp/x.svg",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--trace"));
}
