//! The reproduction harness: `repro`, `sweep` and `scale`. Each command makes a plan (one
//! job per combination: the child command line `synth --json ...`), runs it and turns the
//! records into tables, CSV, JSON and plots.
//!
//! Locally each job runs in a child process (this same binary, or the Python package's
//! `python -m probsynth`), so a blow-up cannot take the harness down; the parent enforces
//! the time limit and the memory limit (resident memory read from the OS while the child
//! runs, and the child's own peak count when it ends) and reports the peak.
//!
//! With `--emit-jobs FILE` the plan is written instead: one shell line per job (the same
//! child command, its report, messages and exit status going to `OUTPUT/results/`), a Slurm
//! array script beside it, and `OUTPUT/jobs.json` (the command and the working folder).
//! `probsynth collect OUTPUT` makes the plan again from `jobs.json`, reads the results and
//! writes the same files as a local run, with `missing` where a job left no result.

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::{Rng, SeedableRng};

use crate::encoding::{EncodingKind, Group, Ordering};
use crate::gen::{Family, GenParams};
use crate::report::harness::{self as hr, RunRecord, Series};
use crate::report::{self};
use crate::Error;

/// Limits of a harness run.
#[derive(Args, Debug, Clone)]
pub struct HarnessLimits {
    /// Seconds each combination may take (its cell shows `TO` beyond).
    #[arg(long, default_value_t = 60.0)]
    pub timeout: f64,
    /// Resident memory each combination may use, such as `4G` or `500M` (its cell shows
    /// `OOM` beyond).
    #[arg(long, value_name = "M")]
    pub mem_limit: Option<String>,
    /// The folder for the tables, raw results and plots.
    #[arg(long, short, default_value = "probsynth-out")]
    pub output: PathBuf,
    /// Write the combinations as a job list instead of running them: one shell line each
    /// (for `parallel < FILE` or the Slurm array script `FILE.sbatch` written beside it),
    /// results into `OUTPUT/results/`; `probsynth collect OUTPUT` makes the tables.
    #[arg(long, value_name = "FILE")]
    pub emit_jobs: Option<PathBuf>,
    /// Worker threads of each child's BDD operations (`--threads` of `synth`; default:
    /// the machine's cores, at most 8). `1` for single-threaded timings.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
}

fn parse_bytes(s: &str) -> Result<u64, Error> {
    let t = s.trim();
    let (num, mult) = match t.chars().last() {
        Some('G' | 'g') => (&t[..t.len() - 1], 1e9),
        Some('M' | 'm') => (&t[..t.len() - 1], 1e6),
        Some('K' | 'k') => (&t[..t.len() - 1], 1e3),
        _ => (t, 1.0),
    };
    num.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| *v > 0.0)
        .map(|v| (v * mult) as u64)
        .ok_or_else(|| {
            Error::Usage(format!(
                "--mem-limit {s}: expected a size such as 500M or 4G"
            ))
        })
}

impl HarnessLimits {
    fn mem(&self) -> Result<Option<u64>, Error> {
        self.mem_limit.as_deref().map(parse_bytes).transpose()
    }
    fn check(&self) -> Result<(), Error> {
        if !(self.timeout.is_finite() && self.timeout > 0.0) {
            return Err(Error::Usage(format!(
                "--timeout {}: expected a positive number of seconds",
                self.timeout
            )));
        }
        self.mem().map(|_| ())
    }
}

fn proc_status_kb(pid: u32, key: &str) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    s.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
}

/// How the harness starts its children, and whether it may draw progress.
pub struct Runner {
    /// The program and its leading arguments: this binary, or `python -m probsynth`.
    pub program: Vec<OsString>,
    /// No progress bar.
    pub quiet: bool,
    /// Raised from outside (the Python package's Ctrl-C): the running child is killed and
    /// the command ends with [`Error::Interrupted`].
    pub cancel: Option<crate::limits::Cancel>,
    /// The command line after the program name (`sweep x.toml --orderings 5`), kept in
    /// `jobs.json` by `--emit-jobs` so that `collect` can make the same plan again.
    pub command: Vec<String>,
}

impl Runner {
    /// Children are this same binary.
    pub fn this_binary(quiet: bool, command: Vec<String>) -> Self {
        let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("probsynth"));
        Runner {
            program: vec![exe.into_os_string()],
            quiet,
            cancel: None,
            command,
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// What a harness command did: the records of the runs (none when it wrote a job list) and
/// the text it prints.
pub struct Outcome {
    /// One record per combination run (or collected).
    pub records: Vec<RunRecord>,
    /// The table and the files written, as printed.
    pub text: String,
}

/// How a child ended: status, report, message, seconds, peak bytes.
type Ended = (String, Option<serde_json::Value>, Option<String>, f64, u64);

/// The arguments every child gets after its own.
fn child_tail(lim: &HarnessLimits) -> Vec<String> {
    let mut v = vec![
        "--timeout".to_string(),
        format!("{}", lim.timeout),
        "--quiet".to_string(),
        "--json".to_string(),
    ];
    if let Some(t) = lim.threads {
        v.extend(["--threads".to_string(), t.to_string()]);
    }
    v
}

/// Runs a child with the limits; classifies the end.
fn run_child(runner: &Runner, args: &[String], lim: &HarnessLimits, mem: Option<u64>) -> Ended {
    let timeout = lim.timeout;
    let mut full: Vec<OsString> = runner.program[1..].to_vec();
    full.extend(args.iter().chain(&child_tail(lim)).map(OsString::from));
    let t0 = Instant::now();
    let mut child = match Command::new(&runner.program[0])
        .args(&full)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => {
            return (
                "error".into(),
                None,
                Some(format!("cannot start the child: {e}")),
                0.0,
                0,
            )
        }
    };
    let pid = child.id();
    let mut out = child.stdout.take().expect("piped");
    let mut err = child.stderr.take().expect("piped");
    let out_t = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let err_t = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let mut peak_kb = 0u64;
    let mut killed: Option<&str> = None;
    let status = loop {
        if let Some(kb) = proc_status_kb(pid, "VmHWM:") {
            peak_kb = peak_kb.max(kb);
        }
        if let Ok(Some(st)) = child.try_wait() {
            break Some(st);
        }
        if let (Some(limit), Some(rss)) = (mem, proc_status_kb(pid, "VmRSS:")) {
            if rss * 1024 > limit {
                killed = Some("OOM");
                let _ = child.kill();
                break child.wait().ok();
            }
        }
        if t0.elapsed() > Duration::from_secs_f64(timeout + 5.0) {
            killed = Some("TO");
            let _ = child.kill();
            break child.wait().ok();
        }
        if runner.cancelled() {
            killed = Some("interrupted");
            let _ = child.kill();
            break child.wait().ok();
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let secs = t0.elapsed().as_secs_f64();
    let stdout = out_t.join().unwrap_or_default();
    let stderr = err_t.join().unwrap_or_default();
    let peak = peak_kb * 1024;
    if let Some(k) = killed {
        return (
            k.into(),
            None,
            Some(format!("stopped by the harness ({k})")),
            secs,
            peak,
        );
    }
    classify(
        status.and_then(|s| s.code()),
        &stdout,
        &stderr,
        secs,
        peak,
        mem,
    )
}

/// Classifies a child's end from its exit status, its output and its messages (for a run
/// here and for a job's files alike).
fn classify(
    code: Option<i32>,
    stdout: &str,
    stderr: &str,
    secs: f64,
    peak: u64,
    mem: Option<u64>,
) -> Ended {
    let msg = stderr.trim().trim_start_matches("error: ").to_string();
    match code {
        Some(0) => match serde_json::from_str::<serde_json::Value>(stdout) {
            Ok(v) => {
                // A child faster than the polling interval still counts its own peak (`VmHWM`
                // just before it ends, in its report): above the limit it is `OOM` whether or
                // not the poll saw it in time.
                let peak = peak.max(
                    v.get("peak_rss_bytes")
                        .and_then(|b| b.as_u64())
                        .unwrap_or(0),
                );
                match mem {
                    Some(limit) if peak > limit => (
                        "OOM".into(),
                        None,
                        Some(format!(
                            "peak resident memory {peak} B above the limit {limit} B"
                        )),
                        secs,
                        peak,
                    ),
                    _ => ("ok".into(), Some(v), None, secs, peak),
                }
            }
            Err(e) => (
                "error".into(),
                None,
                Some(format!("unreadable report: {e}")),
                secs,
                peak,
            ),
        },
        Some(2) if msg.contains("--timeout") => ("TO".into(), None, Some(msg), secs, peak),
        Some(2) if msg.contains("--max-iterations") => ("IT".into(), None, Some(msg), secs, peak),
        Some(2) => ("OOM".into(), None, Some(msg), secs, peak),
        _ if msg.contains("interchangeable") => ("n/a".into(), None, Some(msg), secs, peak),
        _ => ("error".into(), None, Some(msg), secs, peak),
    }
}

fn record(
    scenario: &str,
    engine: &str,
    encoding: &str,
    blocks: Option<usize>,
    r: Ended,
) -> RunRecord {
    let (status, v, message, secs, peak) = r;
    let g = |k: &str| v.as_ref().and_then(|v| v.get(k)).cloned();
    let u = |k: &str| g(k).and_then(|x| x.as_u64());
    let dd = |k: &str| {
        v.as_ref()
            .and_then(|v| v.get("dd"))
            .and_then(|d| d.get(k))
            .and_then(|x| x.as_u64())
    };
    RunRecord {
        scenario: scenario.into(),
        engine: engine.into(),
        encoding: encoding.into(),
        ordering: g("ordering").and_then(|o| o.as_str().map(String::from)),
        blocks,
        status,
        message,
        time_s: Some(secs),
        peak_rss_bytes: v
            .as_ref()
            .and_then(|v| v.get("peak_rss_bytes"))
            .and_then(|x| x.as_u64())
            .filter(|&b| b > 0)
            .or(Some(peak)),
        pmax: g("pmax").and_then(|x| x.as_f64()),
        mdp_states: u("mdp_states").map(u128::from),
        product_states: u("product_states").map(u128::from),
        iterations: u("iterations"),
        dd_transition: dd("transition"),
        dd_reachable: dd("reachable"),
        dd_peak: dd("peak_live"),
    }
}

fn bar(n: u64, quiet: bool) -> ProgressBar {
    let b = ProgressBar::with_draw_target(
        Some(n),
        if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        },
    );
    b.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Error::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    report::write_file(path, &(text + "\n"))
}

/// One combination: where its record goes and the child's arguments.
struct Job {
    scenario: String,
    engine: String,
    column: String,
    blocks: Option<usize>,
    args: Vec<String>,
}

/// `OUTPUT/jobs.json`: what `collect` needs to make the plan again and read the results.
#[derive(Serialize, Deserialize)]
struct JobsFile {
    /// The harness command after the program name, without `--emit-jobs`.
    command: Vec<String>,
    /// The folder the job lines run in (relative paths of the command are from here).
    cwd: PathBuf,
    /// The number of jobs (lines).
    jobs: usize,
}

/// Where the records come from: children run here, or a job list's results folder.
#[derive(Clone, Copy)]
enum From<'a> {
    Run,
    Collect(&'a Path),
}

impl From<'_> {
    /// The folder relative paths of the command are read from.
    fn base(&self) -> Result<PathBuf, Error> {
        match self {
            From::Run => Ok(PathBuf::new()),
            From::Collect(dir) => Ok(read_jobs_file(dir)?.cwd),
        }
    }
}

fn read_jobs_file(dir: &Path) -> Result<JobsFile, Error> {
    let path = dir.join("jobs.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::Usage(format!(
            "cannot read {}: {e} (collect reads the folder a run with --emit-jobs wrote)",
            path.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Usage(format!("{}: {e}", path.display())))
}

/// A result file of job `i` (1-based, as `$SLURM_ARRAY_TASK_ID`).
fn result_path(dir: &Path, i: usize, ext: &str) -> PathBuf {
    dir.join("results").join(format!("{i:05}.{ext}"))
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The job's end as its files tell it; `missing` when it left no exit status.
fn collect_job(dir: &Path, i: usize, mem: Option<u64>) -> Ended {
    let read = |ext| std::fs::read_to_string(result_path(dir, i, ext)).ok();
    let Some(status) = read("status") else {
        return (
            "missing".into(),
            None,
            Some(format!(
                "no {} (the job did not run or did not finish)",
                result_path(dir, i, "status").display()
            )),
            0.0,
            0,
        );
    };
    let mut f = status.split_whitespace();
    let code = f.next().and_then(|c| c.parse::<i32>().ok());
    let t: Vec<f64> = f.filter_map(|x| x.parse().ok()).collect();
    let secs = match t[..] {
        [a, b] => (b - a).max(0.0),
        _ => 0.0,
    };
    classify(
        code,
        &read("json").unwrap_or_default(),
        &read("err").unwrap_or_default(),
        secs,
        0,
        mem,
    )
}

/// Runs (or collects) the jobs in order, a record each; with `skip_after_failure` a column
/// that did not finish at one size is not run at the larger ones (its later jobs get
/// `None`), as `scale` does.
fn execute(
    jobs: &[Job],
    runner: &Runner,
    lim: &HarnessLimits,
    from: From<'_>,
    skip_after_failure: bool,
) -> Result<Vec<Option<RunRecord>>, Error> {
    let mem = lim.mem()?;
    let quiet = runner.quiet || matches!(from, From::Collect(_));
    let pb = bar(jobs.len() as u64, quiet);
    let mut failed: Vec<String> = Vec::new();
    let mut out = Vec::new();
    for (i, j) in jobs.iter().enumerate() {
        pb.set_message(format!("{} {}", j.scenario, j.column));
        if skip_after_failure && failed.contains(&j.column) {
            out.push(None);
            pb.inc(1);
            continue;
        }
        let ended = match from {
            From::Run => run_child(runner, &j.args, lim, mem),
            From::Collect(dir) => collect_job(dir, i + 1, mem),
        };
        if runner.cancelled() {
            pb.finish_and_clear();
            return Err(Error::Interrupted);
        }
        let r = record(&j.scenario, &j.engine, &j.column, j.blocks, ended);
        if r.status != "ok" {
            failed.push(j.column.clone());
        }
        out.push(Some(r));
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(out)
}

/// `--emit-jobs FILE`: the job lines, the Slurm array script `FILE.sbatch` and
/// `OUTPUT/jobs.json`.
fn emit(jobs: &[Job], runner: &Runner, lim: &HarnessLimits, file: &Path) -> Result<Outcome, Error> {
    let cwd = std::env::current_dir()
        .map_err(|e| Error::Usage(format!("cannot read the working folder: {e}")))?;
    let abs = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        }
    };
    let dir = abs(&lim.output);
    let results = dir.join("results");
    std::fs::create_dir_all(&results).map_err(|e| Error::Output {
        path: results.display().to_string(),
        message: e.to_string(),
    })?;
    let program: Vec<String> = runner
        .program
        .iter()
        .map(|p| quote(&p.to_string_lossy()))
        .collect();
    let mut lines = String::new();
    for (i, j) in jobs.iter().enumerate() {
        let n = i + 1;
        let args: Vec<String> = j
            .args
            .iter()
            .chain(&child_tail(lim))
            .map(|a| quote(a))
            .collect();
        let q = |ext| quote(&result_path(&dir, n, ext).display().to_string());
        lines.push_str(&format!(
            "cd {} && {{ t0=$(date +%s.%N); {} {} > {} 2> {}; echo \"$? $t0 $(date +%s.%N)\" > {}; }}\n",
            quote(&cwd.display().to_string()),
            program.join(" "),
            args.join(" "),
            q("json"),
            q("err"),
            q("status"),
        ));
    }
    report::write_file(file, &lines)?;
    let file_abs = abs(file);
    // Slurm's time limit: the child's own limit plus a minute for start and report.
    let secs = lim.timeout.ceil() as u64 + 60;
    let mem = lim
        .mem()?
        .map(|b| format!("#SBATCH --mem={}M\n", b.div_ceil(1_000_000)))
        .unwrap_or_default();
    let sbatch = format!(
        "#!/bin/bash\n# The job list {list} as a Slurm array: task N runs line N.\n#SBATCH --job-name=probsynth\n#SBATCH --array=1-{n}\n#SBATCH --cpus-per-task=1\n#SBATCH --time={h:02}:{m:02}:{s:02}\n{mem}#SBATCH --output={dir}/results/slurm-%a.out\nset -euo pipefail\nline=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {qlist})\nbash -c \"$line\"\n",
        list = file_abs.display(),
        n = jobs.len(),
        h = secs / 3600,
        m = secs / 60 % 60,
        s = secs % 60,
        dir = dir.display(),
        qlist = quote(&file_abs.display().to_string()),
    );
    let mut sb = file.as_os_str().to_os_string();
    sb.push(".sbatch");
    let sb = PathBuf::from(sb);
    report::write_file(&sb, &sbatch)?;
    write_json(
        &dir.join("jobs.json"),
        &JobsFile {
            command: runner.command.clone(),
            cwd: cwd.clone(),
            jobs: jobs.len(),
        },
    )?;
    Ok(Outcome {
        records: Vec::new(),
        text: format!(
            "wrote {} jobs to {} and the Slurm array script {}\nrun them with `parallel < {}` or `sbatch {}`, then `probsynth collect {}`\n",
            jobs.len(),
            file.display(),
            sb.display(),
            file.display(),
            sb.display(),
            lim.output.display()
        ),
    })
}

/// The command line without `--emit-jobs FILE` (what `collect` makes the plan from).
fn without_emit(command: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut skip = false;
    for a in command {
        if skip {
            skip = false;
        } else if a == "--emit-jobs" {
            skip = true;
        } else if !a.starts_with("--emit-jobs=") {
            out.push(a.clone());
        }
    }
    out
}

/// Arguments of `collect`.
#[derive(Args, Debug)]
pub struct CollectArgs {
    /// The output folder of a run with `--emit-jobs` (it holds `jobs.json` and `results/`).
    pub dir: PathBuf,
}

/// `probsynth collect DIR`: the tables, CSV, JSON and plots of a job list's results, as a
/// local run writes them; combinations without a result are `missing`.
pub fn collect(a: CollectArgs, runner: &Runner) -> Result<Outcome, Error> {
    let jf = read_jobs_file(&a.dir)?;
    let mut argv = vec!["probsynth".to_string()];
    argv.extend(without_emit(&jf.command));
    let cli = <super::Cli as clap::Parser>::try_parse_from(&argv).map_err(|e| {
        Error::Usage(format!(
            "{}: the saved command `{}` no longer parses: {}",
            a.dir.join("jobs.json").display(),
            jf.command.join(" "),
            e.render().to_string().trim()
        ))
    })?;
    let from = From::Collect(&a.dir);
    let out = match cli.command {
        super::Command::Repro(mut r) => {
            r.limits.output = a.dir.clone();
            r.limits.emit_jobs = None;
            repro_from(r, runner, from)?
        }
        super::Command::Sweep(mut r) => {
            r.limits.output = a.dir.clone();
            r.limits.emit_jobs = None;
            sweep_from(r, runner, from)?
        }
        super::Command::Scale(mut r) => {
            r.limits.output = a.dir.clone();
            r.limits.emit_jobs = None;
            scale_from(r, runner, from)?
        }
        _ => {
            return Err(Error::Usage(format!(
                "{}: not a harness command (repro, sweep, scale)",
                a.dir.join("jobs.json").display()
            )))
        }
    };
    let n = out.records.len();
    if n != jf.jobs {
        // Scale leaves out a column's sizes after its first failure; say so.
        return Ok(Outcome {
            text: format!(
                "{}\n({} of {} jobs counted: scale leaves out a column's sizes after its first failure)\n",
                out.text, n, jf.jobs
            ),
            ..out
        });
    }
    Ok(out)
}

/// Makes the plan, then runs it here, writes it as a job list, or collects its results.
fn plan_run(
    jobs: &[Job],
    runner: &Runner,
    lim: &HarnessLimits,
    from: From<'_>,
    skip_after_failure: bool,
) -> Result<Result<Vec<Option<RunRecord>>, Outcome>, Error> {
    if let (From::Run, Some(file)) = (from, &lim.emit_jobs) {
        return Ok(Err(emit(jobs, runner, lim, file)?));
    }
    Ok(Ok(execute(jobs, runner, lim, from, skip_after_failure)?))
}

/// Arguments of `repro`.
#[derive(Args, Debug)]
pub struct ReproArgs {
    /// Scenario names (in `specs/`) or files; default: every bundled scenario.
    #[arg(long, value_delimiter = ',')]
    pub scenarios: Option<Vec<String>>,
    /// Encodings of the symbolic engine.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "integer,object,location,occupancy,class"
    )]
    pub encodings: Vec<EncodingKind>,
    /// Engines.
    #[arg(long, value_delimiter = ',', default_value = "symbolic,explicit")]
    pub engines: Vec<super::Engine>,
    /// Solvers of the symbolic engine, a column per encoding and solver (`auto` keeps the
    /// encoding's name as the column).
    #[arg(long, value_delimiter = ',', default_value = "auto")]
    pub solvers: Vec<crate::symbolic::Solver>,
    /// Transition relations of the symbolic engine, a column per form (`monolithic` and
    /// `split` add `+monolithic` and `+split` to the column's name).
    #[arg(long, value_delimiter = ',', default_value = "partitioned")]
    pub relations: Vec<crate::symbolic::Relation>,
    /// How the symbolic engine's product holds the DFA, a column per form (`enumerated`
    /// and `symbolic` add `+dfa-enumerated` and `+dfa-symbolic` to the column's name).
    #[arg(long, value_delimiter = ',', default_value = "auto")]
    pub dfa_forms: Vec<crate::symbolic::DfaForm>,
    /// Also run reactive synthesis (symbolic, object encoding) with at most these numbers of
    /// interventions, one column per number.
    #[arg(long, value_delimiter = ',')]
    pub reactive: Vec<u32>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub limits: HarnessLimits,
}

fn scenario_paths(
    names: &Option<Vec<String>>,
    base: &Path,
) -> Result<Vec<(String, PathBuf)>, Error> {
    match names {
        Some(list) => list
            .iter()
            .map(|n| {
                let p = PathBuf::from(n);
                let p = if base.join(&p).exists() {
                    p
                } else {
                    PathBuf::from("specs").join(format!("{n}.toml"))
                };
                if !base.join(&p).exists() {
                    return Err(Error::Usage(format!(
                        "--scenarios: no scenario `{n}` (neither a file nor specs/{n}.toml)"
                    )));
                }
                let stem = p
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                Ok((stem, p))
            })
            .collect(),
        None => {
            let order = [
                "arch3",
                "blocks3",
                "blocks4",
                "blocks5",
                "blocks6",
                "temporal3",
                "diagonal3",
                "compound5",
                "guarded-tower6",
            ];
            let v: Vec<(String, PathBuf)> = order
                .iter()
                .map(|n| {
                    (
                        n.to_string(),
                        PathBuf::from("specs").join(format!("{n}.toml")),
                    )
                })
                .filter(|(_, p)| base.join(p).exists())
                .collect();
            if v.is_empty() {
                return Err(Error::Usage("no bundled scenarios in ./specs: run from the repository root or give --scenarios".into()));
            }
            Ok(v)
        }
    }
}

/// The (engine, column) pairs: a symbolic column is an encoding, then `+solver` when a
/// solver other than `auto` is asked for and `+monolithic` for the monolithic relation.
fn combos(
    engines: &[super::Engine],
    encodings: &[EncodingKind],
    solvers: &[crate::symbolic::Solver],
    relations: &[crate::symbolic::Relation],
    forms: &[crate::symbolic::DfaForm],
) -> Vec<(String, String)> {
    let mut v = Vec::new();
    for e in engines {
        match e {
            super::Engine::Symbolic => {
                for k in encodings {
                    for s in solvers {
                        for r in relations {
                            for f in forms {
                                let mut col = k.name().to_string();
                                if *s != crate::symbolic::Solver::Auto {
                                    col = format!("{col}+{}", s.name());
                                }
                                if *r != crate::symbolic::Relation::Partitioned {
                                    col = format!("{col}+{}", r.name());
                                }
                                if *f != crate::symbolic::DfaForm::Auto {
                                    col = format!("{col}+dfa-{}", f.name());
                                }
                                v.push(("symbolic".to_string(), col));
                            }
                        }
                    }
                }
            }
            super::Engine::Explicit => v.push(("explicit".to_string(), "explicit".to_string())),
        }
    }
    v
}

fn synth_args(path: &Path, engine: &str, encoding: &str) -> Vec<String> {
    if let Some(k) = encoding.strip_prefix("reactive-k") {
        return vec![
            "synth".into(),
            path.display().to_string(),
            "--human".into(),
            "adversarial".into(),
            "--max-interventions".into(),
            k.into(),
            "--encoding".into(),
            "object".into(),
        ];
    }
    let mut a = vec![
        "synth".to_string(),
        path.display().to_string(),
        "--engine".into(),
        engine.into(),
    ];
    if engine == "symbolic" {
        let mut parts = encoding.split('+');
        a.extend([
            "--encoding".to_string(),
            parts.next().unwrap_or("").to_string(),
        ]);
        for p in parts {
            if let Some(form) = p.strip_prefix("dfa-") {
                a.extend(["--dfa-form".to_string(), form.to_string()]);
                continue;
            }
            let relation = [
                crate::symbolic::Relation::Monolithic,
                crate::symbolic::Relation::Split,
            ]
            .iter()
            .any(|r| r.name() == p);
            let flag = if relation { "--relation" } else { "--solver" };
            a.extend([flag.to_string(), p.to_string()]);
        }
    }
    a
}

/// `probsynth repro`.
pub fn repro(a: ReproArgs, runner: &Runner) -> Result<Outcome, Error> {
    repro_from(a, runner, From::Run)
}

fn repro_from(a: ReproArgs, runner: &Runner, from: From<'_>) -> Result<Outcome, Error> {
    a.limits.check()?;
    let scen = scenario_paths(&a.scenarios, &from.base()?)?;
    let mut cs = combos(
        &a.engines,
        &a.encodings,
        &a.solvers,
        &a.relations,
        &a.dfa_forms,
    );
    cs.extend(
        a.reactive
            .iter()
            .map(|k| ("symbolic".to_string(), format!("reactive-k{k}"))),
    );
    let mut jobs = Vec::new();
    for (name, path) in &scen {
        for (engine, enc) in &cs {
            jobs.push(Job {
                scenario: name.clone(),
                engine: engine.clone(),
                column: enc.clone(),
                blocks: None,
                args: synth_args(path, engine, enc),
            });
        }
    }
    let records: Vec<RunRecord> = match plan_run(&jobs, runner, &a.limits, from, false)? {
        Ok(r) => r.into_iter().flatten().collect(),
        Err(emitted) => return Ok(emitted),
    };
    let dir = &a.limits.output;
    let table = hr::table1(&records);
    report::write_file(&dir.join("table1.md"), &table)?;
    write_json(&dir.join("results.json"), &records)?;
    report::write_file(&dir.join("results.csv"), &hr::csv(&records))?;
    let names: Vec<String> = scen.iter().map(|s| s.0.clone()).collect();
    let series = |f: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<Series> {
        cs.iter()
            .map(|(_, enc)| {
                let v = names
                    .iter()
                    .map(|n| {
                        records
                            .iter()
                            .find(|r| &r.scenario == n && &r.combo() == enc && r.status == "ok")
                            .and_then(f)
                    })
                    .collect();
                (enc.clone(), v)
            })
            .collect()
    };
    hr::plot_panels(
        &dir.join("plot"),
        &names,
        "scenario",
        &[
            (
                "Time per scenario and encoding",
                "seconds (log)",
                series(&|r| r.time_s),
            ),
            (
                "Peak memory per scenario and encoding",
                "MB (log)",
                series(&|r| r.peak_rss_bytes.map(|b| b as f64 / 1e6)),
            ),
        ],
    )?;
    Ok(Outcome {
        text: format!(
            "{table}\nwrote {}/table1.md, results.json, results.csv, plot.svg, plot.png\n",
            dir.display()
        ),
        records,
    })
}

/// How `sweep` chooses orderings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Strategy {
    /// Random group orders, interleaving, bit orders and state permutations.
    Random,
    /// A fixed list built from the domain: every group order, with the state group in file
    /// order, reversed, and (for locations) supports before what rests on them.
    Heuristic,
    /// The heuristic list, each preset sifted once after the build (`--reorder once
    /// --reorder-method sift`) and its order saved (`sifted/N.toml`, `levels` files); the
    /// best is the one with the smallest transition relation, written as
    /// `best-ordering.toml` that replays its order exactly.
    Sift,
}

/// Arguments of `sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// How many orderings to evaluate.
    #[arg(long, default_value_t = 20)]
    pub orderings: usize,
    /// Seed of the random strategy.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How orderings are chosen.
    #[arg(long, value_enum, default_value = "random")]
    pub strategy: Strategy,
    /// The encoding to sweep.
    #[arg(long, value_enum, default_value = "object")]
    pub encoding: EncodingKind,
    /// The transition relation's form every ordering is run with (node counts are of the
    /// transition ADD under `monolithic`, of the relation's BDD pieces under
    /// `partitioned`).
    #[arg(long, value_enum, default_value = "partitioned")]
    pub relation: crate::symbolic::Relation,
    /// How the product holds the DFA in every run (`symbolic`: the conjuncts' DFAs in
    /// their own bits, placed together where the ordering puts the `dfa` group).
    #[arg(long, value_enum, default_value = "auto")]
    pub dfa_form: crate::symbolic::DfaForm,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub limits: HarnessLimits,
}

const GROUP_ORDERS: [[Group; 3]; 6] = [
    [Group::Action, Group::Dfa, Group::State],
    [Group::Action, Group::State, Group::Dfa],
    [Group::Dfa, Group::Action, Group::State],
    [Group::Dfa, Group::State, Group::Action],
    [Group::State, Group::Action, Group::Dfa],
    [Group::State, Group::Dfa, Group::Action],
];

fn candidates(
    sc: &crate::scenario::Scenario,
    enc: EncodingKind,
    n: usize,
    seed: u64,
    strategy: Strategy,
    reads: &[Vec<String>],
) -> Vec<Ordering> {
    let names = crate::encoding::state_names(&sc.domain, enc);
    let mut out = Vec::new();
    match strategy {
        Strategy::Random => {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for i in 0..n {
                let mut o = Ordering::default_for(enc);
                o.groups = GROUP_ORDERS[rng.gen_range(0..6)];
                o.interleave = rng.gen_bool(0.75);
                o.msb_first = rng.gen_bool(0.5);
                let mut st = names.clone();
                for k in (1..st.len()).rev() {
                    st.swap(k, rng.gen_range(0..=k));
                }
                o.state = st;
                o.source = format!("random#{i}");
                out.push(o);
            }
        }
        Strategy::Heuristic | Strategy::Sift => {
            let d = &sc.domain;
            let mut states: Vec<(String, Vec<String>)> = vec![
                ("file".into(), names.clone()),
                ("reversed".into(), names.iter().rev().cloned().collect()),
            ];
            if matches!(
                enc,
                EncodingKind::Location | EncodingKind::Occupancy | EncodingKind::Class
            ) {
                // Each location just before the locations resting on it.
                let mut order: Vec<String> = Vec::new();
                fn visit(d: &crate::domain::Domain, l: usize, order: &mut Vec<String>) {
                    if l == crate::domain::ELSE as usize || order.contains(&d.locations[l].name) {
                        return;
                    }
                    for &r in &d.locations[l].rests_on {
                        visit(d, r as usize, order);
                    }
                    order.push(d.locations[l].name.clone());
                }
                for l in 0..d.num_locations() {
                    visit(d, l, &mut order);
                }
                if !d.human.positions.is_empty() {
                    order.push("human".into());
                }
                states.push(("supports-first".into(), order));
            }
            if !d.human.positions.is_empty() {
                let mut h = vec!["human".to_string()];
                h.extend(names.iter().filter(|n| *n != "human").cloned());
                states.push(("human-first".into(), h));
            }
            if reads.len() > 1 {
                // A symbolic DFA's parts: each also right below what it reads.
                let placed: Vec<(String, Vec<String>)> = states
                    .iter()
                    .map(|(l, st)| {
                        (
                            format!("{l}+parts-near-reads"),
                            crate::encoding::with_parts(st, reads),
                        )
                    })
                    .collect();
                states.extend(placed);
            }
            'outer: for interleave in [true, false] {
                for g in GROUP_ORDERS {
                    for (label, st) in &states {
                        if out.len() >= n {
                            break 'outer;
                        }
                        let mut o = Ordering::default_for(enc);
                        o.groups = g;
                        o.interleave = interleave;
                        o.state = st.clone();
                        o.source = format!(
                            "heuristic:{}:{label}:{}",
                            group_names(&g),
                            if interleave { "interleaved" } else { "blocked" }
                        );
                        out.push(o);
                    }
                }
            }
        }
    }
    out
}

fn group_names(g: &[Group; 3]) -> String {
    g.iter()
        .map(|g| match g {
            Group::Action => "action",
            Group::Dfa => "dfa",
            Group::State => "state",
        })
        .collect::<Vec<_>>()
        .join(",")
}

fn ordering_toml(o: &Ordering, note: &str) -> String {
    let list = |v: &[String]| {
        v.iter()
            .map(|s| format!("\"{s}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "# {note}\nencoding = \"{}\"\ngroups = [{}]\nstate = [{}]\n{}interleave = {}\nbits = \"{}\"\n",
        o.encoding.name(),
        group_names(&o.groups).split(',').map(|g| format!("\"{g}\"")).collect::<Vec<_>>().join(", "),
        list(&o.state),
        if o.dfa.is_empty() { String::new() } else { format!("dfa = [{}]\n", list(&o.dfa)) },
        o.interleave,
        if o.msb_first { "msb" } else { "lsb" }
    )
}

/// `probsynth sweep`.
pub fn sweep(a: SweepArgs, runner: &Runner) -> Result<Outcome, Error> {
    sweep_from(a, runner, From::Run)
}

fn sweep_from(a: SweepArgs, runner: &Runner, from: From<'_>) -> Result<Outcome, Error> {
    a.limits.check()?;
    if a.orderings == 0 {
        return Err(Error::Usage("--orderings 0: give at least one".into()));
    }
    let sc = crate::scenario::load(&from.base()?.join(&a.scenario))?;
    if a.encoding == EncodingKind::Occupancy {
        sc.occupancy_allowed()
            .map_err(|w| Error::Usage(format!("the occupancy encoding does not apply: {w}")))?;
    }
    let reads =
        match crate::synth::symbolic_parts(&sc, a.dfa_form, &crate::dfa::DfaLimits::default())? {
            Some(parts) if parts.len() > 1 => {
                crate::encoding::part_reads(&sc.domain, a.encoding, &parts)
            }
            _ => Vec::new(),
        };
    let cands = candidates(&sc, a.encoding, a.orderings, a.seed, a.strategy, &reads);
    let sift = a.strategy == Strategy::Sift;
    let sifted_dir = a.limits.output.join("sifted");
    let sifted = |i: usize| sifted_dir.join(format!("{i}.toml"));
    if sift {
        std::fs::create_dir_all(&sifted_dir).map_err(|e| Error::Output {
            path: sifted_dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let mut jobs = Vec::new();
    for (i, o) in cands.iter().enumerate() {
        let mut args = synth_args(&a.scenario, "symbolic", a.encoding.name());
        args.extend([
            "--groups".to_string(),
            group_names(&o.groups),
            "--interleave".into(),
            o.interleave.to_string(),
            "--bits".into(),
            if o.msb_first { "msb" } else { "lsb" }.into(),
        ]);
        if !o.state.is_empty() {
            args.extend(["--state-order".to_string(), o.state.join(",")]);
        }
        if !o.dfa.is_empty() {
            args.extend(["--dfa-order".to_string(), o.dfa.join(",")]);
        }
        args.extend(["--relation".to_string(), a.relation.name().to_string()]);
        args.extend(["--dfa-form".to_string(), a.dfa_form.name().to_string()]);
        if sift {
            args.extend(
                [
                    "--reorder",
                    "once",
                    "--reorder-method",
                    "sift",
                    "--save-ordering",
                ]
                .map(String::from),
            );
            args.push(sifted(i).display().to_string());
        }
        jobs.push(Job {
            scenario: sc.name.clone(),
            engine: "symbolic".into(),
            column: a.encoding.name().into(),
            blocks: None,
            args,
        });
    }
    let done = match plan_run(&jobs, runner, &a.limits, from, false)? {
        Ok(r) => r,
        Err(emitted) => return Ok(emitted),
    };
    let mut rows: Vec<(Ordering, RunRecord, usize)> = Vec::new();
    for (i, (o, r)) in cands.iter().zip(done).enumerate() {
        let Some(mut r) = r else { continue };
        // The candidate's name, then the layout as the child read it.
        r.ordering = Some(match &r.ordering {
            Some(d) => format!(
                "{} [{}",
                o.source,
                d.split_once('[').map_or(d.as_str(), |x| x.1)
            ),
            None => o.source.clone(),
        });
        if sift {
            r.ordering = r.ordering.map(|d| format!("sifted from {d}"));
        }
        rows.push((o.clone(), r, i));
    }
    let dir = &a.limits.output;
    let records: Vec<RunRecord> = rows.iter().map(|r| r.1.clone()).collect();
    write_json(&dir.join("sweep.json"), &records)?;
    report::write_file(&dir.join("sweep.csv"), &hr::csv(&records))?;
    let ok: Vec<&(Ordering, RunRecord, usize)> =
        rows.iter().filter(|r| r.1.status == "ok").collect();
    // Sifted: the smallest relation (a run's time includes its sift, which a replay of
    // the saved order does not pay); else the fastest.
    let best = if sift {
        ok.iter()
            .filter(|r| r.1.dd_transition.is_some())
            .min_by_key(|r| r.1.dd_transition)
    } else {
        ok.iter().min_by(|x, y| {
            x.1.time_s
                .partial_cmp(&y.1.time_s)
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    };
    let mut text = format!("| ordering | status | time | transition ({}) | reachable BDD | peak live |\n|---|---|---|---|---|---|\n", a.relation.name());
    for (o, r, _) in &rows {
        let n = |x: Option<u64>| x.map(|v| v.to_string()).unwrap_or_else(|| "-".into());
        text.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.ordering.as_deref().unwrap_or(&o.source),
            r.status,
            r.time_cell(),
            n(r.dd_transition),
            n(r.dd_reachable),
            n(r.dd_peak)
        ));
    }
    if let Some((o, r, i)) = best {
        let by = if sift {
            "the smallest transition relation after sifting each of"
        } else {
            "the fastest of"
        };
        let note = format!("{by} {} orderings swept for {} ({:?} strategy, seed {}): {:.3} s, {} transition nodes ({} relation)", rows.len(), sc.name, a.strategy, a.seed, r.time_s.unwrap_or(0.0), r.dd_transition.unwrap_or(0), a.relation.name());
        let body = if sift {
            let path = sifted(*i);
            let saved = std::fs::read_to_string(&path).map_err(|e| Error::Output {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
            format!("# {note}\n{saved}")
        } else {
            ordering_toml(o, &note)
        };
        report::write_file(&dir.join("best-ordering.toml"), &body)?;
        text.push_str(&format!(
            "\nbest: {}{} ({}, {} transition nodes), written to {}/best-ordering.toml\n",
            if sift { "sifted from " } else { "" },
            o.source,
            r.time_cell(),
            r.dd_transition.unwrap_or(0),
            dir.display()
        ));
    } else {
        text.push_str("\nno ordering finished within the limits\n");
    }
    let pts: Vec<(f64, f64)> = ok
        .iter()
        .filter_map(|(_, r, _)| Some((r.dd_transition? as f64, r.time_s?)))
        .collect();
    let best_pt = best.and_then(|(_, r, _)| Some((r.dd_transition? as f64, r.time_s?)));
    hr::plot_scatter(
        &dir.join("sweep"),
        &format!(
            "{}: transition size ({} relation) against time",
            sc.name,
            a.relation.name()
        ),
        "transition nodes (log)",
        "seconds (log)",
        &pts,
        best_pt,
    )?;
    Ok(Outcome { records, text })
}

/// Arguments of `scale`.
#[derive(Args, Debug)]
pub struct ScaleArgs {
    /// The family.
    #[arg(value_enum)]
    pub family: Family,
    /// Smallest number of blocks.
    #[arg(long)]
    pub from: usize,
    /// Largest number of blocks.
    #[arg(long)]
    pub to: usize,
    /// Encodings of the symbolic engine.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "object,location,occupancy,class"
    )]
    pub encodings: Vec<EncodingKind>,
    /// Engines.
    #[arg(long, value_delimiter = ',', default_value = "symbolic,explicit")]
    pub engines: Vec<super::Engine>,
    /// Solvers of the symbolic engine (as for `repro`).
    #[arg(long, value_delimiter = ',', default_value = "auto")]
    pub solvers: Vec<crate::symbolic::Solver>,
    /// Transition relations of the symbolic engine (as for `repro`).
    #[arg(long, value_delimiter = ',', default_value = "partitioned")]
    pub relations: Vec<crate::symbolic::Relation>,
    /// How the symbolic engine's product holds the DFA, a column per form (`enumerated`
    /// and `symbolic` add `+dfa-enumerated` and `+dfa-symbolic` to the column's name).
    #[arg(long, value_delimiter = ',', default_value = "auto")]
    pub dfa_forms: Vec<crate::symbolic::DfaForm>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub limits: HarnessLimits,
}

/// `probsynth scale`.
pub fn scale(a: ScaleArgs, runner: &Runner) -> Result<Outcome, Error> {
    scale_from(a, runner, From::Run)
}

fn scale_from(a: ScaleArgs, runner: &Runner, from: From<'_>) -> Result<Outcome, Error> {
    a.limits.check()?;
    if a.from == 0 || a.to < a.from {
        return Err(Error::Usage(format!(
            "--from {} --to {}: give 1 <= from <= to",
            a.from, a.to
        )));
    }
    let dir = &a.limits.output;
    let cs = combos(
        &a.engines,
        &a.encodings,
        &a.solvers,
        &a.relations,
        &a.dfa_forms,
    );
    let ns: Vec<usize> = (a.from..=a.to).collect();
    let mut records: Vec<RunRecord> = Vec::new();
    let mut jobs = Vec::new();
    for &n in &ns {
        let text = match crate::gen::generate(&GenParams {
            family: a.family,
            blocks: n,
            ..GenParams::default()
        }) {
            Ok(t) => t,
            Err(e) => {
                records.push(RunRecord {
                    scenario: format!("{}{n}", a.family.name()),
                    engine: "-".into(),
                    encoding: "-".into(),
                    ordering: None,
                    blocks: Some(n),
                    status: "error".into(),
                    message: Some(e),
                    time_s: None,
                    peak_rss_bytes: None,
                    pmax: None,
                    mdp_states: None,
                    product_states: None,
                    iterations: None,
                    dd_transition: None,
                    dd_reachable: None,
                    dd_peak: None,
                });
                continue;
            }
        };
        let name = format!("{}{n}", a.family.name());
        let path = dir.join("instances").join(format!("{name}.toml"));
        if let From::Run = from {
            report::write_file(&path, &text)?;
        }
        for (engine, enc) in &cs {
            jobs.push(Job {
                scenario: name.clone(),
                engine: engine.clone(),
                column: enc.clone(),
                blocks: Some(n),
                args: synth_args(&path, engine, enc),
            });
        }
    }
    match plan_run(&jobs, runner, &a.limits, from, true)? {
        Ok(r) => records.extend(r.into_iter().flatten()),
        Err(emitted) => return Ok(emitted),
    }
    write_json(&dir.join("scale.json"), &records)?;
    report::write_file(&dir.join("scale.csv"), &hr::csv(&records))?;
    // Sizes beyond the point where every combination stopped have no row and no x position.
    let ns: Vec<usize> = ns
        .into_iter()
        .filter(|&n| records.iter().any(|r| r.blocks == Some(n)))
        .collect();
    let labels: Vec<String> = ns.iter().map(|n| n.to_string()).collect();
    let mut md = format!(
        "| blocks | {} |\n|---|{}\n",
        cs.iter()
            .map(|c| c.1.clone())
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(cs.len())
    );
    for &n in &ns {
        let cells: Vec<String> = cs
            .iter()
            .map(|(_, enc)| {
                records
                    .iter()
                    .find(|r| r.blocks == Some(n) && &r.combo() == enc)
                    .map(|r| r.time_mem_cell())
                    .unwrap_or_else(|| "-".into())
            })
            .collect();
        md.push_str(&format!("| {n} | {} |\n", cells.join(" | ")));
    }
    md.push_str("\nLargest number of blocks solved within the limits:\n");
    for (_, enc) in &cs {
        let best = records
            .iter()
            .filter(|r| &r.combo() == enc && r.status == "ok")
            .filter_map(|r| r.blocks)
            .max();
        md.push_str(&format!(
            "- {enc}: {}\n",
            best.map(|b| b.to_string()).unwrap_or_else(|| "none".into())
        ));
    }
    report::write_file(&dir.join("scale.md"), &md)?;
    let series = |f: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<Series> {
        cs.iter()
            .map(|(_, enc)| {
                (
                    enc.clone(),
                    ns.iter()
                        .map(|&n| {
                            records
                                .iter()
                                .find(|r| {
                                    r.blocks == Some(n) && &r.combo() == enc && r.status == "ok"
                                })
                                .and_then(f)
                        })
                        .collect(),
                )
            })
            .collect()
    };
    hr::plot_panels(
        &dir.join("scale"),
        &labels,
        "blocks",
        &[
            (
                "Time against blocks",
                "seconds (log)",
                series(&|r| r.time_s),
            ),
            (
                "Peak memory against blocks",
                "MB (log)",
                series(&|r| r.peak_rss_bytes.map(|b| b as f64 / 1e6)),
            ),
        ],
    )?;
    Ok(Outcome {
        text: format!(
            "{md}\nwrote {}/scale.md, scale.json, scale.csv, scale.svg, scale.png\n",
            dir.display()
        ),
        records,
    })
}
