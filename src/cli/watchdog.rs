//! The resident-memory watchdog of a command-line run. A thread reads the process's
//! resident set (`VmRSS`, Linux) every [`PERIOD`] and, once it passes the limit
//! (`--max-memory`; by default 90 % of the physical memory), raises the run's cancel flag:
//! every engine stops at its next limit check, and the command ends with exit status 2
//! naming the memory limit and the phase, where the kernel would otherwise kill it. A
//! single operation that allocates past the rest of the memory between two checks can
//! still be killed.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use crate::limits::Cancel;
use crate::report;

/// How often the resident set is read.
const PERIOD: Duration = Duration::from_millis(50);

struct Watch {
    flag: Cancel,
    limit: AtomicU64,
    /// The resident set that passed the limit (0: none yet).
    seen: AtomicU64,
}

static WATCH: OnceLock<Watch> = OnceLock::new();

/// Set by [`super::run`], the command line's entry: library callers (the Python package,
/// which runs many calls in one long-lived process with its own cancel flag) get no
/// watchdog.
static ENABLED: AtomicBool = AtomicBool::new(false);

/// Lets [`flag`] start the watchdog, and re-arms it for a new command (`python -m
/// probsynth` may run several in one process).
pub fn enable() {
    ENABLED.store(true, Ordering::Relaxed);
    if let Some(w) = WATCH.get() {
        w.seen.store(0, Ordering::Relaxed);
        w.flag.store(false, Ordering::Relaxed);
    }
}

/// The cancel flag the watchdog raises past `max_memory` bytes (or 90 % of the physical
/// memory), its thread started on the first call; `None` where the memory cannot be read
/// or the watchdog is not enabled.
pub fn flag(max_memory: Option<u64>) -> Option<Cancel> {
    if !ENABLED.load(Ordering::Relaxed) {
        return None;
    }
    let limit = report::resident_limit(max_memory)?;
    let mut fresh = false;
    let w = WATCH.get_or_init(|| {
        fresh = true;
        Watch {
            flag: Arc::new(AtomicBool::new(false)),
            limit: AtomicU64::new(limit),
            seen: AtomicU64::new(0),
        }
    });
    w.limit.store(limit, Ordering::Relaxed);
    if fresh {
        std::thread::spawn(move || loop {
            std::thread::sleep(PERIOD);
            let rss = report::rss_bytes();
            if rss > w.limit.load(Ordering::Relaxed) && w.seen.load(Ordering::Relaxed) == 0 {
                w.seen.store(rss, Ordering::Relaxed);
                w.flag.store(true, Ordering::Relaxed);
            }
        });
    }
    Some(w.flag.clone())
}

/// `(resident set, limit)` when the watchdog ended the run.
pub fn tripped() -> Option<(u64, u64)> {
    let w = WATCH.get()?;
    match w.seen.load(Ordering::Relaxed) {
        0 => None,
        rss => Some((rss, w.limit.load(Ordering::Relaxed))),
    }
}
