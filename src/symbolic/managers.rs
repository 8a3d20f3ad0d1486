//! The decision-diagram managers of one symbolic run.

use std::sync::{Arc, Mutex};

use std::time::Instant;

use crate::dd::{AddManager, BddManager, DdError, ReorderJob, ReorderMethod, ReorderStats};

use super::Reorder;

/// A BDD manager and an ADD manager created with the same variable order, and the run's
/// deadline, which long loops over the domain's rules check.
#[derive(Clone)]
pub struct Dd {
    /// Qualitative sets and relations.
    pub bm: BddManager,
    /// Probabilities and values.
    pub am: AddManager,
    /// When the run must stop (its deadline or cancel flag).
    pub stop: crate::limits::Stop,
    /// `--reorder auto`: the threshold rule, asked at every step.
    pub auto: Option<Arc<AutoReorder>>,
}

impl Dd {
    /// Between steps of a long build: collects garbage when a manager is half full, lets
    /// large operations use the worker threads, and stops at the deadline.
    ///
    /// # Errors
    /// [`DdError::Interrupted`] once the deadline has passed.
    pub fn step(&self) -> Result<(), crate::dd::DdError> {
        self.bm.maybe_gc();
        self.am.maybe_gc();
        self.bm.parallel_if_large();
        if self.stop.passed() {
            return Err(crate::dd::DdError::Interrupted);
        }
        if let Some(a) = &self.auto {
            a.maybe(&self.bm, &self.am, &self.stop)?;
        }
        Ok(())
    }
}

/// CUDD's first reordering threshold (`DD_FIRST_REORDER`): live BDD nodes.
pub const FIRST_REORDER: usize = 4004;

/// `--reorder auto`, CUDD's rule: reorder whenever the live BDD nodes pass a threshold,
/// which is then set to twice the nodes the reordering left (at least
/// [`FIRST_REORDER`]). Asked between the build's steps and the product's and the
/// precomputation's fixpoint steps; off from the solve on, where the states are numbered
/// by the order.
///
/// With a budget `b` (`--reorder-budget`, Sylvan's reordering time limit made relative),
/// the reorderings together take at most `b` times the time the run spent outside them:
/// a reordering starts only while some of that share is left and ends, keeping the best
/// order found, when it is used up. A good order builds fast and so leaves little to
/// reorder with; a poor one builds slowly and earns the time to mend it.
pub struct AutoReorder {
    blocks: Vec<Vec<u32>>,
    reorder: Reorder,
    start: Instant,
    state: Mutex<AutoState>,
}

#[derive(Default)]
struct AutoState {
    threshold: usize,
    off: bool,
    runs: u32,
    /// The first reordering's `before`, and the sums and the last `after`.
    total: Option<ReorderStats>,
    /// Lines for the progress display, taken at the next phase.
    notes: Vec<String>,
    /// No collection before the nodes (live and dead) pass this.
    next_check: usize,
}

/// Under a budget, the first reordering sifts one block in this many (the largest) ...
pub const FIRST_SHARE: usize = 8;

/// ... and at least this many.
pub const FIRST_MIN_BLOCKS: usize = 4;

/// ... and ends a sift's direction once the nodes pass this factor of the best count
/// (CUDD's `maxGrowth` is 1.2): at the first threshold a good order's sifts grow the
/// diagram from the first moves away, and a poor order's shrink it, so a tight bound
/// keeps the mending and drops most of the moves (blocks4 `location`: 24 moves and 12 ms
/// instead of 80 and 25 ms, to the same relation; every row of the study the same).
pub const FIRST_MAX_GROWTH: f64 = 1.05;

/// A reordering saving less than this share of the live nodes is unproductive ...
pub const LITTLE_SAVED: f64 = 0.05;

/// ... and the next threshold is this many times the nodes it left (twice otherwise).
pub const UNPRODUCTIVE_FACTOR: usize = 8;

impl AutoReorder {
    /// The rule over `blocks` by `method`.
    pub fn new(blocks: Vec<Vec<u32>>, r: &Reorder) -> Self {
        AutoReorder {
            reorder: *r,
            start: Instant::now(),
            state: Mutex::new(AutoState {
                threshold: FIRST_REORDER,
                ..AutoState::default()
            }),
            blocks,
        }
    }

    /// Reorders when the live nodes have passed the threshold.
    ///
    /// # Errors
    /// [`DdError::Interrupted`] when `stop` passes during the search.
    pub fn maybe(
        &self,
        bm: &BddManager,
        am: &AddManager,
        stop: &crate::limits::Stop,
    ) -> Result<(), DdError> {
        let mut st = self.state.lock().unwrap_or_else(|p| p.into_inner());
        if st.off || bm.num_nodes() <= st.threshold.max(st.next_check) {
            return Ok(());
        }
        let spent = st.total.as_ref().map_or(0.0, |t| t.time_s);
        let worked = self.start.elapsed().as_secs_f64() - spent;
        let budget = self.reorder.budget;
        let time_limit = match budget {
            // The first reordering runs whole: at the first threshold it is cheap, and it
            // is the one that mends a poor order before the build explodes.
            Some(b) if st.runs > 0 => {
                let left = b * worked - spent;
                if left <= 0.0 {
                    // Deferred until the run has earned more reordering time.
                    return Ok(());
                }
                Some(left)
            }
            _ => None,
        };
        bm.gc();
        if bm.num_nodes() <= st.threshold {
            // Mostly garbage: collected, and asked again once as many nodes as the
            // threshold have been made (each collection clears OxiDD's apply cache, so
            // collecting at every step took 27 % of temporal3's run under `location`).
            st.next_check = bm.num_nodes() + st.threshold;
            return Ok(());
        }
        let first = budget.is_some() && st.runs == 0;
        let job = self.reorder.job(&self.blocks);
        let job = ReorderJob {
            time_limit,
            // Collected just above.
            collected: true,
            // The first reordering under a budget sifts the largest blocks only, and ends
            // a direction sooner.
            max_blocks: first.then(|| (self.blocks.len() / FIRST_SHARE).max(FIRST_MIN_BLOCKS)),
            max_growth: if first {
                job.max_growth.min(FIRST_MAX_GROWTH)
            } else {
                job.max_growth
            },
            ..job
        };
        let s = crate::dd::reorder(bm, am, &job, &|| stop.passed())?;
        let note = format!(
            "reordered ({}, {} nodes passed {}): {} -> {} BDD nodes in {:.2} s{}",
            self.reorder.method.name(),
            s.nodes_before,
            st.threshold,
            s.nodes_before,
            s.nodes_after,
            s.time_s,
            if s.cut { " (budget used up)" } else { "" }
        );
        st.notes.push(note);

        // A reordering that saved little says the order is good where the run is now:
        // the next waits for more growth.
        let factor = if (s.nodes_after as f64) < (1.0 - LITTLE_SAVED) * s.nodes_before as f64 {
            2
        } else {
            UNPRODUCTIVE_FACTOR
        };
        st.threshold = (factor * s.nodes_after).max(FIRST_REORDER);
        st.runs += 1;
        st.total = Some(match st.total.take() {
            None => s,
            Some(t) => ReorderStats {
                nodes_before: t.nodes_before,
                nodes_after: s.nodes_after,
                moves: t.moves + s.moves,
                time_s: t.time_s + s.time_s,
                cut: t.cut || s.cut,
            },
        });
        Ok(())
    }

    /// No more reorderings (the solve numbers states by the order).
    pub fn turn_off(&self) {
        self.state.lock().unwrap_or_else(|p| p.into_inner()).off = true;
    }

    /// The progress lines since the last call.
    pub fn take_notes(&self) -> Vec<String> {
        std::mem::take(&mut self.state.lock().unwrap_or_else(|p| p.into_inner()).notes)
    }

    /// The method, how many reorderings ran and their totals (`None`: none ran).
    pub fn summary(&self) -> Option<(ReorderMethod, u32, ReorderStats)> {
        let st = self.state.lock().unwrap_or_else(|p| p.into_inner());
        st.total.clone().map(|t| (self.reorder.method, st.runs, t))
    }
}
