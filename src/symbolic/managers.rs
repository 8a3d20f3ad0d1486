//! The decision-diagram managers of one symbolic run.

use std::sync::{Arc, Mutex};

use crate::dd::{AddManager, BddManager, DdError, ReorderMethod, ReorderStats};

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
    /// Between steps of a long build: collects garbage when a manager is half full, and
    /// stops at the deadline.
    ///
    /// # Errors
    /// [`DdError::Interrupted`] once the deadline has passed.
    pub fn step(&self) -> Result<(), crate::dd::DdError> {
        self.bm.maybe_gc();
        self.am.maybe_gc();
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
pub struct AutoReorder {
    blocks: Vec<Vec<u32>>,
    method: ReorderMethod,
    max_growth: f64,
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
}

impl AutoReorder {
    /// The rule over `blocks` by `method`.
    pub fn new(blocks: Vec<Vec<u32>>, method: ReorderMethod, max_growth: f64) -> Self {
        AutoReorder {
            blocks,
            method,
            max_growth,
            state: Mutex::new(AutoState {
                threshold: FIRST_REORDER,
                ..AutoState::default()
            }),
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
        if st.off || bm.num_nodes() <= st.threshold {
            return Ok(());
        }
        bm.gc();
        if bm.num_nodes() <= st.threshold {
            return Ok(());
        }
        let s = crate::dd::reorder(bm, am, &self.blocks, self.method, self.max_growth, &|| {
            stop.passed()
        })?;
        let note = format!(
            "reordered ({}, {} nodes passed {}): {} -> {} BDD nodes in {:.2} s",
            self.method.name(),
            s.nodes_before,
            st.threshold,
            s.nodes_before,
            s.nodes_after,
            s.time_s
        );
        st.notes.push(note);
        st.threshold = (2 * s.nodes_after).max(FIRST_REORDER);
        st.runs += 1;
        st.total = Some(match st.total.take() {
            None => s,
            Some(t) => ReorderStats {
                nodes_before: t.nodes_before,
                nodes_after: s.nodes_after,
                moves: t.moves + s.moves,
                time_s: t.time_s + s.time_s,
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
        st.total.clone().map(|t| (self.method, st.runs, t))
    }
}
