//! `probsynth._native`: the Rust library seen from Python. This file only converts: Python
//! keyword arguments become the command line's flags (parsed by the same `clap` definitions,
//! so every option, default and error message is the CLI's), results come back as JSON text
//! that the typed wrappers in `probsynth/__init__.py` read, and errors become the package's
//! exceptions. No algorithm lives here.
//!
//! Long calls run on a worker thread while this one waits without the GIL, waking every
//! 50 ms to let Python handle signals: Ctrl-C raises the run's cancel flag (checked where the
//! engines check their time limit), the worker ends at its next check and the call raises
//! `KeyboardInterrupt`. The same wake-up reads the process's resident memory: past the
//! call's `max_memory` (default 90 % of the physical memory, the command line's rule) it
//! raises the flag too, and the call raises `LimitError` naming the memory limit and the
//! phase, where the kernel would otherwise kill the interpreter.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use clap::{CommandFactory, Parser};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyTuple};

use probsynth::cli::{harness, GameArgs, Human, LimitArgs, SolveArgs};
use probsynth::config::Cancel;
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::report::{self, ExploreReport, StderrProgress};
use probsynth::scenario::{self, Scenario};
use probsynth::synth::{self as pipeline, PolicySource};
use probsynth::Error;

create_exception!(
    _native,
    ProbsynthError,
    PyException,
    "Anything that ends a probsynth call early; `kind` is `user` or `limit`, `exit_code` the CLI's exit status."
);
create_exception!(
    _native,
    UserError,
    ProbsynthError,
    "A malformed scenario, formula, option or file (the CLI's exit status 1)."
);
create_exception!(
    _native,
    LimitError,
    ProbsynthError,
    "A limit ended the run (the CLI's exit status 2); `limit` and `phase` name it."
);

/// The package's exception for a library error; `KeyboardInterrupt` when the run was
/// cancelled by Ctrl-C.
fn to_py(py: Python<'_>, e: Error, cancel: Option<&Cancel>) -> PyErr {
    if matches!(e, Error::Interrupted) {
        return PyKeyboardInterrupt::new_err("interrupted: the harness stopped its running child");
    }
    if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
        let phase = e.limit().map_or("the run", |(_, p)| p);
        return PyKeyboardInterrupt::new_err(format!("interrupted during {phase}"));
    }
    let msg = e.to_string();
    let (err, kind) = match e.limit() {
        Some(_) => (LimitError::new_err(msg), "limit"),
        None => (UserError::new_err(msg), "user"),
    };
    let v = err.value(py);
    let _ = v.setattr("kind", kind);
    let _ = v.setattr("exit_code", e.exit_code());
    let (limit, phase) = e.limit().map_or((None, None), |(l, p)| (Some(l), Some(p)));
    let _ = v.setattr("limit", limit);
    let _ = v.setattr("phase", phase);
    err
}

/// The error of a worker thread that ended without a result (a panic).
fn unexpected(why: String) -> PyErr {
    PyRuntimeError::new_err(format!(
        "probsynth stopped unexpectedly (a bug; please report it): {why}"
    ))
}

/// Runs `f` on a worker thread, waiting without the GIL; Ctrl-C raises `cancel` and the call
/// raises `KeyboardInterrupt` once the worker has stopped. Past `max_memory` bytes of
/// resident memory (`None`: 90 % of the physical memory) it raises `cancel` as well, and
/// the call raises `LimitError` for the memory limit (a run that finished first keeps its
/// answer).
fn interruptible<T: Send>(
    py: Python<'_>,
    cancel: &Cancel,
    max_memory: Option<u64>,
    f: impl FnOnce() -> Result<T, Error> + Send,
) -> PyResult<T> {
    let memory = report::resident_limit(max_memory);
    std::thread::scope(|s| {
        let (tx, mut rx) = mpsc::channel();
        let worker = s.spawn(move || {
            let _ = tx.send(f());
        });
        loop {
            let (back, got) = py.allow_threads(move || {
                let r = rx.recv_timeout(Duration::from_millis(50));
                (rx, r)
            });
            rx = back;
            match got {
                Ok(r) => {
                    let _ = worker.join();
                    return r.map_err(|e| to_py(py, e, Some(cancel)));
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    let why = match worker.join() {
                        Err(p) => p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_default(),
                        Ok(()) => String::new(),
                    };
                    return Err(unexpected(why));
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Some(limit) = memory {
                        let rss = report::rss_bytes();
                        if rss > limit {
                            cancel.store(true, Ordering::Relaxed);
                            return match py.allow_threads(move || rx.recv()) {
                                Ok(Ok(v)) => Ok(v),
                                Ok(Err(stopped)) => {
                                    Err(to_py(py, stopped.past_memory(rss, limit), None))
                                }
                                Err(_) => Err(unexpected(String::new())),
                            };
                        }
                    }
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::Relaxed);
                        // The engines check the flag where they check their time limit; a
                        // run that ended on it says where, one that finished first is
                        // dropped.
                        return match py.allow_threads(move || rx.recv()) {
                            Ok(Err(stopped)) => Err(to_py(py, stopped, Some(cancel))),
                            _ => Err(e),
                        };
                    }
                }
            }
        }
    })
}

/// Keyword arguments as command-line flags of `cmd`: `max_nodes=5` is `--max-nodes 5`,
/// `plain=True` is `--plain`, a list is comma-separated, `None` leaves the default.
fn flags(cmd: &clap::Command, what: &str, kw: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    let Some(kw) = kw else { return Ok(out) };
    for (k, v) in kw.iter() {
        let key: String = k.extract()?;
        let long = key.replace('_', "-");
        let Some(arg) = cmd
            .get_arguments()
            .find(|a| a.get_long() == Some(long.as_str()))
        else {
            let known: Vec<String> = cmd
                .get_arguments()
                .filter_map(|a| a.get_long())
                .filter(|l| *l != "help" && *l != "json" && *l != "quiet" && *l != "version")
                .map(|l| l.replace('-', "_"))
                .collect();
            return Err(PyTypeError::new_err(format!(
                "{what}() got an unexpected keyword argument '{key}' (options: {})",
                known.join(", ")
            )));
        };
        if v.is_none() {
            continue;
        }
        if !arg.get_action().takes_values() {
            let on: bool = v.extract().map_err(|_| {
                PyTypeError::new_err(format!("{what}(): {key} takes True or False"))
            })?;
            if on {
                out.push(format!("--{long}"));
            }
            continue;
        }
        let value = if v.is_instance_of::<PyBool>() {
            v.extract::<bool>()?.to_string()
        } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
            let items: Vec<String> = v
                .try_iter()?
                .map(|x| x.and_then(|x| Ok(x.str()?.to_string())))
                .collect::<PyResult<_>>()?;
            items.join(",")
        } else {
            v.str()?.to_string()
        };
        out.push(format!("--{long}"));
        out.push(value);
    }
    Ok(out)
}

/// Parses `argv` with the clap definition `P`; a bad value is a `UserError` with clap's
/// message.
fn parse<P: Parser>(py: Python<'_>, argv: Vec<String>) -> PyResult<P> {
    let m = P::command()
        .try_get_matches_from(argv)
        .and_then(|m| P::from_arg_matches(&m));
    m.map_err(|e| {
        let text = e.render().to_string();
        // The CLI's message, without its pointer to `--help`.
        let text = text
            .trim_end()
            .trim_end_matches("For more information, try '--help'.")
            .trim_start_matches("error: ")
            .trim_end();
        to_py(py, Error::Usage(text.to_string()), None)
    })
}

/// The clap definition `P` filled from positional arguments and keyword options.
fn options<P: Parser>(
    py: Python<'_>,
    what: &str,
    positional: &[String],
    kw: Option<&Bound<'_, PyDict>>,
) -> PyResult<P> {
    let mut argv = vec![what.to_string()];
    argv.extend(positional.iter().cloned());
    argv.extend(flags(&P::command(), what, kw)?);
    parse(py, argv)
}

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A validated scenario (domain and task).
#[pyclass(name = "Scenario", module = "probsynth._native", frozen)]
struct PyScenario {
    inner: Arc<Scenario>,
    /// The file it was read from, if any (the harness's children read files).
    path: Option<String>,
}

#[pymethods]
impl PyScenario {
    /// Reads and validates a scenario file.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let sc = scenario::load(&path).map_err(|e| to_py(py, e.into(), None))?;
        Ok(PyScenario {
            inner: Arc::new(sc),
            path: Some(path.display().to_string()),
        })
    }

    /// Validates scenario text (TOML); `name` is used where the text has none.
    #[staticmethod]
    #[pyo3(signature = (text, name = "inline"))]
    fn from_toml(py: Python<'_>, text: &str, name: &str) -> PyResult<Self> {
        let sc = scenario::parse_str(text, name, name).map_err(|e| to_py(py, e.into(), None))?;
        Ok(PyScenario {
            inner: Arc::new(sc),
            path: None,
        })
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    #[getter]
    fn path(&self) -> Option<String> {
        self.path.clone()
    }

    #[getter]
    fn task(&self) -> String {
        self.inner.task.formula.to_string()
    }

    #[getter]
    fn objects(&self) -> Vec<String> {
        self.inner
            .domain
            .objects
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    #[getter]
    fn locations(&self) -> Vec<String> {
        self.inner
            .domain
            .locations
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }

    #[getter]
    fn initial_state(&self) -> String {
        let d = &self.inner.domain;
        d.state_assignment(&d.initial)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} objects, {} locations, task {:?})",
            self.inner.name,
            self.inner.domain.objects.len(),
            self.inner.domain.locations.len(),
            self.task()
        )
    }
}

/// The minimal DFA of a formula, as the CLI's `dfa --json` writes it.
#[pyfunction]
fn dfa(py: Python<'_>, formula: &str) -> PyResult<String> {
    let f = probsynth::ltlf::parse_formula(formula).map_err(|e| to_py(py, e.into(), None))?;
    let cancel: Cancel = Arc::new(AtomicBool::new(false));
    let limits = DfaLimits {
        cancel: Some(cancel.clone()),
        ..DfaLimits::default()
    };
    let t0 = Instant::now();
    let t = interruptible(py, &cancel, None, || {
        Ok(probsynth::dfa::Translated::new(&f, &limits)?)
    })?;
    let secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let d = interruptible(py, &cancel, None, || Ok(t.clone().into_dfa(&limits)?))?;
    json(&report::dfa_json(
        &d,
        &f.to_string(),
        secs,
        t1.elapsed().as_secs_f64(),
    ))
}

#[derive(Parser)]
#[command(name = "explore")]
struct ExploreOpts {
    #[command(flatten)]
    limits: LimitArgs,
}

/// The explicit engine's reachable MDP: its size (`explore --json`).
#[pyfunction]
#[pyo3(signature = (scenario, progress = false, **options))]
fn explore(
    py: Python<'_>,
    scenario: &PyScenario,
    progress: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let o: ExploreOpts = self::options(py, "explore", &[], options)?;
    let cancel: Cancel = Arc::new(AtomicBool::new(false));
    let mut limits = o.limits.limits().map_err(|e| to_py(py, e, None))?;
    limits.cancel = Some(cancel.clone());
    let sc = scenario.inner.clone();
    let r = interruptible(py, &cancel, limits.max_memory, move || {
        let t0 = Instant::now();
        let mdp =
            probsynth::explicit::explore(&sc.domain, &limits, &StderrProgress::new(progress))?;
        Ok(ExploreReport {
            scenario: sc.name.clone(),
            mdp_states: mdp.num_states() as u64,
            state_action_pairs: mdp.num_choices() as u64,
            transitions: mdp.num_transitions() as u64,
            time_s: t0.elapsed().as_secs_f64(),
        })
    })?;
    json(&r)
}

#[derive(Parser)]
#[command(name = "synth")]
struct SynthOpts {
    /// How the human is modelled.
    #[arg(long, value_enum, default_value = "probabilistic")]
    human: Human,
    #[command(flatten)]
    game: GameArgs,
    /// The bounded objective.
    #[arg(long)]
    horizon: Option<u64>,
    #[command(flatten)]
    solve: SolveArgs,
}

/// A policy: the robot's action in any reachable product state, the DFA stepped along.
#[pyclass(name = "Policy", module = "probsynth._native", frozen)]
struct PyPolicy {
    scenario: Arc<Scenario>,
    dfa: Dfa,
    source: PolicySource,
    pmax: f64,
}

#[pymethods]
impl PyPolicy {
    /// Pmax from the initial state.
    #[getter]
    fn pmax(&self) -> f64 {
        self.pmax
    }

    /// The DFA state before anything is observed.
    #[getter]
    fn initial_dfa_state(&self) -> usize {
        self.dfa.initial
    }

    /// The number of DFA states.
    #[getter]
    fn dfa_states(&self) -> usize {
        self.dfa.num_states()
    }

    /// The DFA state after observing `state` in DFA state `q` (as `serve` steps it).
    fn step(&self, py: Python<'_>, q: usize, state: &str) -> PyResult<usize> {
        let d = &self.scenario.domain;
        if q >= self.dfa.num_states() {
            return Err(to_py(
                py,
                Error::Usage(format!(
                    "DFA state {q}: the task's DFA has states 0..{}",
                    self.dfa.num_states() - 1
                )),
                None,
            ));
        }
        let s = d
            .parse_state(state)
            .map_err(|e| to_py(py, Error::Usage(format!("state {state:?}: {e}")), None))?;
        Ok(self
            .dfa
            .step(q, d.label_bits(&s, &self.scenario.task.resolved)))
    }

    /// The entry of (`state`, `q`) as JSON (`action` concrete, `policy_action` when the
    /// policy holds a quotient action), or `None` when the pair is not reachable.
    fn lookup(&self, py: Python<'_>, state: &str, q: usize) -> PyResult<Option<String>> {
        let d = &self.scenario.domain;
        let s = d
            .parse_state(state)
            .map_err(|e| to_py(py, Error::Usage(format!("state {state:?}: {e}")), None))?;
        let Some(e) = self.source.lookup(d, &s, q, None) else {
            return Ok(None);
        };
        let concrete = self.source.action(d, &e, &s);
        let mut v = serde_json::to_value(&e).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        if concrete != e.action {
            v["policy_action"] = serde_json::json!(e.action);
            v["action"] = serde_json::json!(concrete);
        }
        Ok(Some(v.to_string()))
    }

    /// Why (`state`, `q`) has no entry.
    fn unreachable_message(&self, py: Python<'_>, state: &str, q: usize) -> PyResult<String> {
        let d = &self.scenario.domain;
        let s = d
            .parse_state(state)
            .map_err(|e| to_py(py, Error::Usage(format!("state {state:?}: {e}")), None))?;
        Ok(pipeline::unreachable_message(d, &s, q, false))
    }
}

/// `synth`: the report as JSON and, for the unbounded objective, the policy.
#[pyfunction]
#[pyo3(signature = (scenario, progress = false, **options))]
fn synth(
    py: Python<'_>,
    scenario: &PyScenario,
    progress: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<(String, Option<PyPolicy>)> {
    let o: SynthOpts = self::options(py, "synth", &[], options)?;
    let mut opts = o.solve.options(o.horizon).map_err(|e| to_py(py, e, None))?;
    let cancel: Cancel = Arc::new(AtomicBool::new(false));
    opts.limits.cancel = Some(cancel.clone());
    let sc = scenario.inner.clone();
    if o.human != Human::Probabilistic {
        let game = o.game.config();
        let run = if o.human == Human::Adversarial {
            pipeline::reactive
        } else {
            pipeline::stochastic
        };
        let r = interruptible(py, &cancel, opts.limits.max_memory, move || {
            let (r, _) = run(&sc, &opts, game, false, 0.0, &StderrProgress::new(progress))?;
            Ok(r)
        })?;
        return Ok((json(&r)?, None));
    }
    let explicit = opts.engine == probsynth::config::Engine::Explicit;
    let horizon = opts.solve.horizon.is_some();
    let solved = interruptible(py, &cancel, opts.limits.max_memory, move || {
        pipeline::synthesize(
            (*sc).clone(),
            &opts,
            explicit && !horizon,
            0.0,
            &StderrProgress::new(progress),
        )
    })?;
    let text = json(&solved.report)?;
    if horizon {
        return Ok((text, None));
    }
    let (sc, dfa, source, pmax) = PolicySource::of(solved).map_err(|e| to_py(py, e, None))?;
    Ok((
        text,
        Some(PyPolicy {
            scenario: Arc::new(sc),
            dfa,
            source,
            pmax,
        }),
    ))
}

/// Runs a harness command (`repro`, `sweep`, `scale`, `collect`) with children started as
/// `program` (the Python package's `python -m probsynth`); the records as JSON and the text.
#[pyfunction]
#[pyo3(signature = (command, positional, program, progress = false, **options))]
fn harness_run(
    py: Python<'_>,
    command: &str,
    positional: Vec<String>,
    program: Vec<String>,
    progress: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<(String, String)> {
    let root = probsynth::cli::Cli::command();
    let Some(sub) = root.find_subcommand(command) else {
        return Err(PyTypeError::new_err(format!(
            "no harness command {command}"
        )));
    };
    let mut argv = vec![command.to_string()];
    argv.extend(positional);
    argv.extend(flags(sub, command, options)?);
    let mut full = vec!["probsynth".to_string()];
    full.extend(argv.iter().cloned());
    let cli: probsynth::cli::Cli = parse(py, full)?;
    let cancel: Cancel = Arc::new(AtomicBool::new(false));
    let runner = harness::Runner {
        program: program.into_iter().map(Into::into).collect(),
        quiet: !progress,
        cancel: Some(cancel.clone()),
        command: argv,
    };
    let out = interruptible(py, &cancel, None, move || match cli.command {
        probsynth::cli::Command::Repro(a) => harness::repro(a, &runner),
        probsynth::cli::Command::Sweep(a) => harness::sweep(a, &runner),
        probsynth::cli::Command::Scale(a) => harness::scale(a, &runner),
        probsynth::cli::Command::Collect(a) => harness::collect(a, &runner),
        _ => Err(Error::Usage(format!("{command} is not a harness command"))),
    })?;
    Ok((json(&out.records)?, out.text))
}

#[derive(Parser)]
#[command(name = "gen")]
struct GenOpts {
    #[command(flatten)]
    gen: probsynth::cli::GenArgs,
}

/// A scenario of a scalable family as TOML text (`probsynth gen`).
#[pyfunction]
#[pyo3(signature = (family, blocks, **options))]
fn generate(
    py: Python<'_>,
    family: &str,
    blocks: usize,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let head = [family.to_string(), "--blocks".into(), blocks.to_string()];
    let g: GenOpts = self::options(py, "generate", &head, options)?;
    let a = g.gen;
    if a.output.is_some() {
        return Err(PyTypeError::new_err(
            "generate() returns the text; write it where you like",
        ));
    }
    probsynth::gen::generate(&a.params()).map_err(|e| to_py(py, Error::Usage(e), None))
}

/// The command line (`python -m probsynth ARGS`): the exit status, 0 on success.
#[pyfunction]
fn main(py: Python<'_>, args: Vec<String>) -> i32 {
    let mut argv = vec!["probsynth".to_string()];
    argv.extend(args);
    py.allow_threads(move || match probsynth::cli::run(argv) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    })
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ProbsynthError", m.py().get_type::<ProbsynthError>())?;
    m.add("UserError", m.py().get_type::<UserError>())?;
    m.add("LimitError", m.py().get_type::<LimitError>())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyPolicy>()?;
    m.add_function(wrap_pyfunction!(dfa, m)?)?;
    m.add_function(wrap_pyfunction!(explore, m)?)?;
    m.add_function(wrap_pyfunction!(synth, m)?)?;
    m.add_function(wrap_pyfunction!(harness_run, m)?)?;
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    m.add_function(wrap_pyfunction!(main, m)?)?;
    Ok(())
}
