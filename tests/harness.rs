//! The reproduction harness (issue: repro): `repro`, `sweep` and `scale` write every file,
//! the table shows the JSON's numbers, limits give `TO` / `OOM` cells while the rest goes
//! on, and the plots are real images.

mod common;

use std::path::Path;

fn out_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("probsynth-harness-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

fn assert_png(path: &Path) {
    let decoder = png::Decoder::new(
        std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    );
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(
        info.width >= 600 && info.height >= 400,
        "{}: {}x{}",
        path.display(),
        info.width,
        info.height
    );
    let px = &buf[..info.buffer_size()];
    let first = &px[..3];
    let differing = px.chunks(3).filter(|p| p != &first).count();
    assert!(
        differing > px.len() / 3 / 100,
        "{}: the image is blank",
        path.display()
    );
}

fn records(path: &Path) -> Vec<serde_json::Value> {
    serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(path).unwrap())
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

#[test]
fn repro_writes_table_json_csv_and_plots_with_the_same_numbers() {
    let dir = out_dir("repro");
    common::run_ok(&[
        "repro",
        "--scenarios",
        "arch3,blocks4",
        "--encodings",
        "object,occupancy",
        "--engines",
        "symbolic,explicit",
        "--timeout",
        "60",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    for f in [
        "table1.md",
        "results.json",
        "results.csv",
        "plot.svg",
        "plot.png",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    assert_png(&dir.join("plot.png"));
    let recs = records(&dir.join("results.json"));
    assert_eq!(recs.len(), 2 * 3);
    let table = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    // arch3 names red's own success probability: occupancy does not apply there.
    assert!(table.contains("n/a"), "{table}");
    for r in &recs {
        if r["status"] != "ok" {
            continue;
        }
        let time = probsynth::report::harness::fmt_secs(r["time_s"].as_f64().unwrap());
        let combo = if r["engine"] == "explicit" {
            "Explicit".to_string()
        } else {
            let e = r["encoding"].as_str().unwrap();
            e[..1].to_uppercase() + &e[1..]
        };
        let row = table
            .lines()
            .find(|l| l.starts_with(&format!("| Time {combo} |")))
            .unwrap();
        assert!(
            row.contains(&time),
            "table row {row} lacks {time} from the JSON"
        );
        let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
        assert!(csv.contains(&format!("{:.6}", r["time_s"].as_f64().unwrap())));
    }
    // Both engines agree on Pmax in the raw results.
    let p: Vec<f64> = recs
        .iter()
        .filter(|r| r["scenario"] == "blocks4")
        .filter_map(|r| r["pmax"].as_f64())
        .collect();
    assert!(
        p.len() == 3 && p.iter().all(|x| (x - p[0]).abs() < 1e-6),
        "{p:?}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn limits_give_to_and_oom_cells_and_the_run_goes_on() {
    let dir = out_dir("limits");
    // 1 MB of resident memory is passed at once by any process: OOM; the explicit engine
    // runs with the same limit and so does every other cell: the harness goes on.
    common::run_ok(&[
        "repro",
        "--scenarios",
        "blocks3",
        "--encodings",
        "object",
        "--timeout",
        "60",
        "--mem-limit",
        "1M",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    let recs = records(&dir.join("results.json"));
    assert_eq!(recs.len(), 2);
    assert!(recs.iter().all(|r| r["status"] == "OOM"), "{recs:?}");
    let table = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    assert!(table.contains("OOM"));
    // A time limit far below the run: TO, then the next combination still runs.
    common::run_ok(&[
        "repro",
        "--scenarios",
        "temporal3,arch3",
        "--encodings",
        "integer",
        "--engines",
        "symbolic",
        "--timeout",
        "0.3",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    let recs = records(&dir.join("results.json"));
    let status: Vec<&str> = recs.iter().map(|r| r["status"].as_str().unwrap()).collect();
    assert_eq!(status, ["TO", "ok"], "{recs:?}");
    assert!(std::fs::read_to_string(dir.join("table1.md"))
        .unwrap()
        .contains("TO"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn sweep_saves_the_best_ordering_and_plots_size_against_time() {
    let dir = out_dir("sweep");
    common::run_ok(&[
        "sweep",
        "specs/blocks4.toml",
        "--orderings",
        "4",
        "--strategy",
        "heuristic",
        "--encoding",
        "location",
        "--timeout",
        "60",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    for f in [
        "sweep.json",
        "sweep.csv",
        "sweep.svg",
        "sweep.png",
        "best-ordering.toml",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    assert_png(&dir.join("sweep.png"));
    let best = probsynth::encoding::Ordering::from_toml(
        &std::fs::read_to_string(dir.join("best-ordering.toml")).unwrap(),
        "best",
    )
    .unwrap();
    assert_eq!(best.encoding, probsynth::encoding::EncodingKind::Location);
    // The saved ordering runs.
    common::run_ok(&[
        "synth",
        "specs/blocks4.toml",
        "--ordering",
        dir.join("best-ordering.toml").to_str().unwrap(),
    ]);
    let recs = records(&dir.join("sweep.json"));
    assert_eq!(recs.len(), 4);
    assert!(recs.iter().all(|r| r["dd_transition"].as_u64().is_some()));
    std::fs::remove_dir_all(dir).ok();
}

/// `--strategy sift`: each preset sifted once, the smallest relation found saved as a
/// `levels` file, whose replay (no reordering) gives that relation's node count, no larger
/// than any preset's own (the sweep of the same presets without sifting).
#[test]
fn sweep_sift_saves_the_smallest_sifted_order_and_it_replays() {
    let dir = out_dir("sweep-sift");
    let plain = out_dir("sweep-sift-plain");
    for (strategy, d) in [("sift", &dir), ("heuristic", &plain)] {
        common::run_ok(&[
            "sweep",
            "specs/blocks4.toml",
            "--orderings",
            "3",
            "--strategy",
            strategy,
            "--encoding",
            "location",
            "--timeout",
            "60",
            "-o",
            d.to_str().unwrap(),
            "--quiet",
        ]);
    }
    let nodes = |d: &std::path::Path| -> Vec<u64> {
        records(&d.join("sweep.json"))
            .iter()
            .map(|r| r["dd_transition"].as_u64().unwrap())
            .collect()
    };
    let (sifted, presets) = (nodes(&dir), nodes(&plain));
    assert_eq!(sifted.len(), 3);
    assert!(dir.join("sifted/0.toml").exists());
    let best = std::fs::read_to_string(dir.join("best-ordering.toml")).unwrap();
    assert!(best.contains("levels = ["), "{best}");
    let replay = common::json(&[
        "synth",
        "specs/blocks4.toml",
        "--ordering",
        dir.join("best-ordering.toml").to_str().unwrap(),
        "--json",
    ]);
    let least = *sifted.iter().min().unwrap();
    assert_eq!(replay["dd"]["transition"].as_u64().unwrap(), least);
    assert!(replay["dd"]["reordering"].is_null());
    // Sifting keeps an order only when it saves nodes (the manager's, of which the
    // relation is most), so the best sifted relation is no larger than the best preset's
    // by more than what the other live diagrams account for.
    assert!(
        least as f64 <= 1.05 * *presets.iter().min().unwrap() as f64,
        "{sifted:?} {presets:?}"
    );
    std::fs::remove_dir_all(dir).ok();
    std::fs::remove_dir_all(plain).ok();
}

/// With a symbolic DFA of several parts, the heuristic sweep also places each part right
/// below the state variables it reads; those orderings give the same answer, and the best
/// one, saved with its parts in `state`, loads and runs again (issue 15).
#[test]
fn sweep_places_the_conjuncts_near_what_they_read() {
    let dir = out_dir("sweep-parts");
    let sc = dir.join("subgoals4.toml");
    std::fs::create_dir_all(&dir).unwrap();
    common::run_ok(&[
        "gen",
        "subgoals",
        "--blocks",
        "4",
        "-o",
        sc.to_str().unwrap(),
    ]);
    common::run_ok(&[
        "sweep",
        sc.to_str().unwrap(),
        "--orderings",
        "8",
        "--strategy",
        "heuristic",
        "--encoding",
        "location",
        "--dfa-form",
        "symbolic",
        "--timeout",
        "60",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    let recs = records(&dir.join("sweep.json"));
    assert_eq!(recs.len(), 8);
    let placed: Vec<&serde_json::Value> = recs
        .iter()
        .filter(|r| {
            r["ordering"]
                .as_str()
                .unwrap()
                .contains("+parts-near-reads")
        })
        .collect();
    assert_eq!(placed.len(), 4, "{recs:?}");
    // human-first, then each cell with its part below it (q4 is the safety clause, which
    // reads the gripper).
    assert!(
        placed.iter().any(|r| r["ordering"]
            .as_str()
            .unwrap()
            .contains("state human,gripper,q4,c1,q0,c2,q1,c3,q2,c4,q3;")),
        "{placed:?}"
    );
    let want = 0.375f64.powi(4);
    for r in &recs {
        assert!((r["pmax"].as_f64().unwrap() - want).abs() < 1e-6, "{r}");
    }
    common::run_ok(&[
        "synth",
        sc.to_str().unwrap(),
        "--dfa-form",
        "symbolic",
        "--ordering",
        dir.join("best-ordering.toml").to_str().unwrap(),
    ]);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn scale_tables_plots_and_the_largest_size() {
    let dir = out_dir("scale");
    common::run_ok(&[
        "scale",
        "tower",
        "--from",
        "2",
        "--to",
        "4",
        "--encodings",
        "occupancy",
        "--timeout",
        "60",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    for f in [
        "scale.md",
        "scale.json",
        "scale.csv",
        "scale.svg",
        "scale.png",
        "instances/tower4.toml",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    assert_png(&dir.join("scale.png"));
    let md = std::fs::read_to_string(dir.join("scale.md")).unwrap();
    assert!(
        md.contains("- occupancy: 4") && md.contains("- explicit: 4"),
        "{md}"
    );
    assert_eq!(records(&dir.join("scale.json")).len(), 6);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn scale_compares_the_two_relations_column_by_column() {
    let dir = out_dir("scale-relations");
    common::run_ok(&[
        "scale",
        "tower",
        "--from",
        "2",
        "--to",
        "3",
        "--encodings",
        "object",
        "--engines",
        "symbolic",
        "--solvers",
        "auto,sparse",
        "--relations",
        "partitioned,monolithic",
        "--timeout",
        "60",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    let md = std::fs::read_to_string(dir.join("scale.md")).unwrap();
    for col in [
        "- object: 3",
        "- object+monolithic: 3",
        "- object+sparse: 3",
        "- object+sparse+monolithic: 3",
    ] {
        assert!(md.contains(col), "{col} missing in {md}");
    }
    // The answers agree; each child ran with the form its column names (the partitioned
    // relation reports its BDD pieces, the monolithic one its transition ADD).
    let recs = records(&dir.join("scale.json"));
    assert_eq!(recs.len(), 8);
    for r in &recs {
        let col = r["encoding"].as_str().unwrap_or_default();
        if let Some(base) = col.strip_suffix("+monolithic") {
            let twin = recs
                .iter()
                .find(|x| x["encoding"] == base && x["blocks"] == r["blocks"])
                .unwrap_or_else(|| panic!("no partitioned twin of {r}"));
            assert_eq!(twin["pmax"], r["pmax"], "{r}");
            assert_eq!(twin["mdp_states"], r["mdp_states"], "{r}");
            assert_ne!(twin["dd_transition"], r["dd_transition"], "{r}");
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

/// A table cell with the run's measurements (`0.072s`, `54MB`) replaced by `#`: what two
/// runs of the same combination share.
fn without_measurements(table: &str) -> String {
    table
        .lines()
        .map(|l| {
            l.split(" | ")
                .map(|c| {
                    let num = c.trim_end_matches(['s', 'B', 'M', 'G', ' ', '|']);
                    if !num.is_empty() && num != c && num.parse::<f64>().is_ok() {
                        "#".to_string()
                    } else {
                        c.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join(" | ")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The records without what differs between two runs of the same combination.
fn without_run_measurements(mut v: Vec<serde_json::Value>) -> Vec<serde_json::Value> {
    for r in &mut v {
        let o = r.as_object_mut().unwrap();
        o.remove("time_s");
        o.remove("peak_rss_bytes");
    }
    v
}

#[test]
fn a_job_list_run_collects_to_the_local_table() {
    let local = out_dir("jobs-local");
    let jobs = out_dir("jobs-list");
    let common = [
        "repro",
        "--scenarios",
        "arch3,blocks3,guarded-tower6",
        "--encodings",
        "object,location",
        "--engines",
        "symbolic,explicit",
        "--timeout",
        "60",
        "--quiet",
    ];
    let mut a = common.to_vec();
    a.extend(["-o", local.to_str().unwrap()]);
    common::run_ok(&a);
    let list = jobs.with_extension("txt");
    let mut b = common.to_vec();
    b.extend([
        "-o",
        jobs.to_str().unwrap(),
        "--emit-jobs",
        list.to_str().unwrap(),
    ]);
    let out = common::run_ok(&b);
    assert!(String::from_utf8_lossy(&out.stdout).contains("wrote 9 jobs"));
    assert!(!jobs.join("table1.md").exists(), "--emit-jobs runs nothing");
    let lines = std::fs::read_to_string(&list).unwrap();
    assert_eq!(lines.lines().count(), 9, "{lines}");
    // GNU parallel, as a user would run the list (CI installs it; without it the lines run
    // one by one in bash, which checks the same files).
    let have_parallel = std::process::Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let st = if have_parallel {
        std::process::Command::new("parallel")
            .args(["-j", "2"])
            .stdin(std::fs::File::open(&list).unwrap())
            .status()
            .unwrap()
    } else {
        eprintln!("note: GNU parallel not installed; running the job lines with bash");
        std::process::Command::new("bash")
            .arg(&list)
            .status()
            .unwrap()
    };
    assert!(st.success());
    common::run_ok(&["collect", jobs.to_str().unwrap()]);
    let table = |d: &Path| std::fs::read_to_string(d.join("table1.md")).unwrap();
    assert_eq!(
        without_measurements(&table(&jobs)),
        without_measurements(&table(&local)),
        "collected:\n{}\nlocal:\n{}",
        table(&jobs),
        table(&local)
    );
    assert_eq!(
        without_run_measurements(records(&jobs.join("results.json"))),
        without_run_measurements(records(&local.join("results.json")))
    );
    for f in ["results.csv", "plot.svg", "plot.png"] {
        assert!(jobs.join(f).exists(), "{f}");
    }

    // A job that left no result is `missing`; running its line again through the Slurm
    // array script (task 5, as `sbatch` would) brings it back.
    let status = jobs.join("results").join("00005.status");
    std::fs::remove_file(&status).unwrap();
    common::run_ok(&["collect", jobs.to_str().unwrap()]);
    let t = table(&jobs);
    assert_eq!(t.matches("missing").count(), 2, "time and size cells:\n{t}");
    let sbatch = list.with_extension("txt.sbatch");
    let script = std::fs::read_to_string(&sbatch).unwrap();
    assert!(script.contains("#SBATCH --array=1-9"), "{script}");
    let st = std::process::Command::new("bash")
        .arg(&sbatch)
        .env("SLURM_ARRAY_TASK_ID", "5")
        .status()
        .unwrap();
    assert!(st.success());
    assert!(status.exists());
    common::run_ok(&["collect", jobs.to_str().unwrap()]);
    assert_eq!(
        without_measurements(&table(&jobs)),
        without_measurements(&table(&local))
    );
}

#[test]
fn collect_names_a_folder_without_a_job_list() {
    let dir = out_dir("collect-nothing");
    std::fs::create_dir_all(&dir).unwrap();
    let out = common::run(&["collect", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("jobs.json") && err.contains("--emit-jobs"),
        "{err}"
    );
}
