//! Sweeps over a matrix that is streamed, not stored: the numeric core of the symbolic
//! engine's hybrid solver, which walks the product's hybrid decision diagrams once per
//! sweep (PRISM's hybrid engine; Storm's "hybrid" numbers states the same way but
//! converts). The caller streams the entries of a part's rows ([`Stream`]); this module
//! keeps the vectors, the bounds, the stopping rules, the deflation of end components and
//! the order of parts and blocks.
//!
//! A streamed row is complete only when its part's walk is done (entries come in the
//! diagram's variable order, not row by row), so inside a part the sweep is Jacobi; the
//! parts of a block are streamed one after the other, each reading what the parts before
//! it just wrote (Gauss-Seidel between parts). Upper bounds do not converge inside end
//! components, and the matrix is not at hand to collapse them
//! ([`super::System::quotient`] needs rows), so each sweep moves both bounds of every
//! maximal end component to the best value of a choice leaving it (deflation, Haddad and
//! Monmege 2018; Kelmendi et al. 2018): the robot reaches any state of an end component
//! almost surely and staying forever never reaches a target, so every state of a
//! component is worth its best exit; the upper bound is capped by it, the lower lifted.
//!
//! Precision as in [`super::sound`]: block `b` stops once its gap is at most the largest
//! gap of the blocks before it plus `2 epsilon / B` (`B` blocks), so every gap ends at most
//! `2 epsilon`; a final check over all blocks enforces the configured rule.

use super::game::Caps;
use super::graph;
use super::sound::{gap, Budget};
use super::system::outward;
use super::{NumericError, Solution};
use crate::limits::Limits;
use crate::numeric::SolveConfig;
use crate::progress::Progress;

/// Parts with at least this many states stream their shared and own entries on two
/// threads.
const PARALLEL_STATES: usize = 16_384;

/// A matrix of the form of [`super::System`] (a shared part per state, an own part per
/// choice; entries to value-1 states are in [`Shape`]'s constants), streamed per block.
pub trait Stream: Sync {
    /// What a traversal can fail with.
    type Error: From<NumericError> + Send;
    /// Calls `f(state, successor, p)` for every shared entry of the rows of part `b`.
    ///
    /// # Errors
    /// The traversal's own failures.
    fn shared<F: FnMut(u32, u32, f64)>(&self, b: usize, f: F) -> Result<(), Self::Error>;
    /// Calls `f(choice, successor, p)` for every own entry of the choices of part `b`'s
    /// states.
    ///
    /// # Errors
    /// The traversal's own failures.
    fn own<F: FnMut(u32, u32, f64)>(&self, b: usize, f: F) -> Result<(), Self::Error>;
}

/// A maximal end component and the choices leaving it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Deflate {
    /// Its states.
    pub states: Vec<u32>,
    /// Choices of its states with a successor outside it.
    pub exits: Vec<u32>,
}

/// Everything of a streamed system except its entries.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Shape {
    /// The state of each choice.
    pub owner: Vec<u32>,
    /// Shared probability of moving to a value-1 state, per state.
    pub sh_const: Vec<f64>,
    /// Own probability of moving to a value-1 state, per choice.
    pub own_const: Vec<f64>,
    /// The states of each part, the unit of a traversal. A sweep streams the parts of a
    /// block in order, each part's updates written before the next part is streamed
    /// (Gauss-Seidel between parts, Jacobi inside one; the bounded horizon and the plain
    /// rule stay Jacobi throughout).
    pub parts: Vec<Vec<u32>>,
    /// The parts of each block (consecutive), in the order the blocks are solved: a
    /// block's successors lie in it or in blocks before it.
    pub blocks: Vec<std::ops::Range<usize>>,
    /// The maximal end components, each inside one block.
    pub end_components: Vec<Deflate>,
}

/// Accumulators of one sweep: `[lower, upper]` sums per state and per choice, the two
/// bounds side by side so that an entry touches one cache line per vector.
struct Work<'a, S: Stream> {
    m: &'a S,
    shape: &'a Shape,
    /// The adversary's caps on the choices (a layer of the stochastic game).
    caps: Option<&'a Caps>,
    choices: Vec<Vec<u32>>,
    ecs: Vec<Vec<usize>>,
    sh: Vec<[f64; 2]>,
    own: Vec<[f64; 2]>,
    best: Vec<[f64; 2]>,
    /// Per state, a bound on the terms of its Bellman update (for [`outward`]), counted on
    /// a part's first walk; whether each part's are counted.
    terms: Vec<u32>,
    counted: Vec<bool>,
    /// Each state's end component in the shape (`u32::MAX`: none), whether each choice
    /// leaves its end component (a bit set), and each component's best exit so far in
    /// this sweep as floating point summed it: collected as the choices are summed, so
    /// deflation reads no row twice. It is rounded outward once per component, by the
    /// most terms of any of its exits' states (`ec_terms`, 0 until known): outward
    /// rounding grows with the value and with the terms, so this bounds every exit's
    /// rounding at once (a few ulps looser than rounding each exit by its own state's).
    ec_of: Vec<u32>,
    exit: Vec<u64>,
    ec_best: Vec<[f64; 2]>,
    ec_terms: Vec<u32>,
    /// Whether the accumulators are reset as they are read ([`Work::improve`]), so that a
    /// part's next sweep need not write them first: one pass less over the choices per
    /// sweep. Off where the sums are read after the sweep (the game's adversary, the
    /// choices' values).
    recycle: bool,
    /// Per part, whether its accumulators hold their starting values (the constants, and
    /// no best yet).
    ready: Vec<bool>,
    /// The second half's bests per state and per end component, where a part is large
    /// enough to fold its choices on two threads (else empty).
    best2: Vec<[f64; 2]>,
    ec_best2: Vec<[f64; 2]>,
    /// Parts with at least this many states (choices) use two threads
    /// ([`PARALLEL_STATES`]; a test sets others).
    parallel: usize,
}

/// What folding choices into their states' bests reads, shared by the two halves.
struct Fold<'b> {
    owner: &'b [u32],
    sh: &'b [[f64; 2]],
    own_const: &'b [f64],
    caps: Option<&'b Caps>,
    exit: &'b [u64],
    ec_of: &'b [u32],
    deflating: bool,
    recycle: bool,
}

impl Fold<'_> {
    /// Folds the choices `cs` (each at least `base`; `own[i]` is choice `base + i`'s sums)
    /// into `best` and, for exits, `ec_best` (not rounded yet); with `recycle`, each
    /// choice's sums are reset to its constant once read.
    fn run(
        &self,
        cs: &[u32],
        base: usize,
        own: &mut [[f64; 2]],
        best: &mut [[f64; 2]],
        ec_best: &mut [[f64; 2]],
    ) {
        for &c in cs {
            let c = c as usize;
            let s = self.owner[c] as usize;
            let o = &mut own[c - base];
            let v = sum(self.sh[s], *o, self.caps, c);
            if self.recycle {
                *o = [self.own_const[c]; 2];
            }
            let m = &mut best[s];
            *m = [m[0].max(v[0]), m[1].max(v[1])];
            if self.deflating && self.exit[c / 64] & (1 << (c % 64)) != 0 {
                let e = &mut ec_best[self.ec_of[s] as usize];
                *e = [e[0].max(v[0]), e[1].max(v[1])];
            }
        }
    }
}

/// A choice's value in both lanes: its state's shared sums `h` plus its own `o`, cut at
/// the adversary's caps in a game layer.
fn sum(h: [f64; 2], o: [f64; 2], caps: Option<&Caps>, c: usize) -> [f64; 2] {
    let v = [h[0] + o[0], h[1] + o[1]];
    match caps {
        Some(k) => [v[0].min(k.lo[c]), v[1].min(k.hi[c])],
        None => v,
    }
}

/// Both lanes of an update of `k` terms rounded outward (see [`outward`]).
fn outward2(v: [f64; 2], k: u32) -> [f64; 2] {
    let k = k as usize;
    [outward(v[0], k).0, outward(v[1], k).1]
}

impl<'a, S: Stream> Work<'a, S> {
    fn new(m: &'a S, shape: &'a Shape, caps: Option<&'a Caps>) -> Self {
        let n = shape.sh_const.len();
        let k = shape.owner.len();
        // States outside every part keep their values; their choices are never summed.
        let mut part_of = vec![usize::MAX; n];
        for (b, states) in shape.parts.iter().enumerate() {
            for &s in states {
                part_of[s as usize] = b;
            }
        }
        let mut choices = vec![Vec::new(); shape.parts.len()];
        for (c, &s) in shape.owner.iter().enumerate() {
            if let Some(b) = choices.get_mut(part_of[s as usize]) {
                b.push(c as u32);
            }
        }
        let mut block_of_part = vec![0usize; shape.parts.len()];
        for (b, r) in shape.blocks.iter().enumerate() {
            for p in r.clone() {
                block_of_part[p] = b;
            }
        }
        let mut ecs = vec![Vec::new(); shape.blocks.len()];
        let (mut ec_of, mut exit) = (Vec::new(), Vec::new());
        if !shape.end_components.is_empty() {
            ec_of = vec![u32::MAX; n];
            exit = vec![0u64; k.div_ceil(64)];
        }
        for (i, ec) in shape.end_components.iter().enumerate() {
            if let Some(&s) = ec.states.first() {
                ecs[block_of_part[part_of[s as usize]]].push(i);
            }
            for &s in &ec.states {
                ec_of[s as usize] = i as u32;
            }
            for &c in &ec.exits {
                exit[c as usize / 64] |= 1 << (c % 64);
            }
        }
        Work {
            m,
            shape,
            caps,
            choices,
            ecs,
            sh: vec![[0.0; 2]; n],
            own: vec![[0.0; 2]; k],
            best: vec![[0.0; 2]; n],
            terms: vec![0; n],
            counted: vec![false; shape.parts.len()],
            ec_of,
            exit,
            ec_best: vec![[0.0; 2]; shape.end_components.len()],
            ec_terms: vec![0; shape.end_components.len()],
            recycle: false,
            ready: vec![false; shape.parts.len()],
            best2: Vec::new(),
            ec_best2: Vec::new(),
            parallel: usize::MAX,
        }
        .with_parallel(PARALLEL_STATES)
    }

    /// Two threads on the parts with at least `parallel` states, and on the choices of
    /// those with at least `parallel` choices (the second half's bests allocated if any).
    fn with_parallel(mut self, parallel: usize) -> Self {
        self.parallel = parallel.max(2);
        if self.choices.iter().any(|c| c.len() >= self.parallel) {
            self.best2 = vec![[0.0; 2]; self.best.len()];
            self.ec_best2 = vec![[0.0; 2]; self.ec_best.len()];
        }
        self
    }

    /// Counts the terms of the rows of part `b` (its shared entries, its longest
    /// choice's own entries and the two constants), once: one more walk of the part, with
    /// the accumulators as counters before `apply` resets them.
    fn count(&mut self, b: usize) -> Result<(), S::Error> {
        if self.counted[b] {
            return Ok(());
        }
        self.counted[b] = true;
        self.ready[b] = false;
        for &s in &self.shape.parts[b] {
            self.sh[s as usize][0] = 0.0;
        }
        for &c in &self.choices[b] {
            self.own[c as usize][0] = 0.0;
        }
        let (sh, own, m) = (&mut self.sh, &mut self.own, self.m);
        m.shared(b, |s, _, _| sh[s as usize][0] += 1.0)?;
        m.own(b, |c, _, _| own[c as usize][0] += 1.0)?;
        for &s in &self.shape.parts[b] {
            self.terms[s as usize] = self.sh[s as usize][0] as u32 + 2;
        }
        for &c in &self.choices[b] {
            let s = self.shape.owner[c as usize] as usize;
            let own = self.own[c as usize][0] as u32;
            let t = &mut self.terms[s];
            *t = (*t).max(own + self.sh[s][0] as u32 + 2);
        }
        Ok(())
    }

    /// `v`, state `s`'s two bounds as floating point summed them, rounded outward (see
    /// [`outward`]).
    fn outward(&self, s: usize, v: [f64; 2]) -> [f64; 2] {
        outward2(v, self.terms[s])
    }

    /// One streamed multiplication of the rows of part `b` by both lanes of `x`.
    fn apply(&mut self, b: usize, x: &[[f64; 2]]) -> Result<(), S::Error> {
        let own_const = &self.shape.own_const;
        if !std::mem::take(&mut self.ready[b]) {
            for &s in &self.shape.parts[b] {
                self.reset_state(s as usize);
            }
            for &c in &self.choices[b] {
                let k = own_const[c as usize];
                self.own[c as usize] = [k, k];
            }
        }
        let (sh, own, m) = (&mut self.sh, &mut self.own, self.m);
        let mut shared = || {
            m.shared(b, |s, t, p| {
                let (a, v) = (&mut sh[s as usize], x[t as usize]);
                a[0] += p * v[0];
                a[1] += p * v[1];
            })
        };
        let mut own = || {
            m.own(b, |c, t, p| {
                let (a, v) = (&mut own[c as usize], x[t as usize]);
                a[0] += p * v[0];
                a[1] += p * v[1];
            })
        };
        // The two parts of the rows write apart: on a large part they run on two threads.
        if self.shape.parts[b].len() >= self.parallel {
            let (a, o) = std::thread::scope(|sc| {
                let h = sc.spawn(shared);
                let o = own();
                (h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)), o)
            });
            a?;
            o?;
        } else {
            shared()?;
            own()?;
        }
        // Each choice's value goes to its state's best and, for a choice leaving an end
        // component (once the part's terms are counted), to the component's best exit. On
        // a large part the choices are folded in two halves on two threads, the second
        // into bests of its own (`best2`, `ec_best2`, merged where they are read): a
        // state's choices lie in both halves, as the choices are numbered action-major.
        let fold = Fold {
            owner: &self.shape.owner,
            sh: &self.sh,
            own_const,
            caps: self.caps,
            exit: &self.exit,
            ec_of: &self.ec_of,
            deflating: !self.ec_of.is_empty() && self.counted[b],
            recycle: self.recycle,
        };
        let cs = &self.choices[b];
        if cs.len() >= self.parallel && !self.best2.is_empty() {
            let (lo, hi) = cs.split_at(cs.len() / 2);
            let (own_lo, own_hi) = self.own.split_at_mut(hi[0] as usize);
            let (best2, ec_best2) = (&mut self.best2, &mut self.ec_best2);
            std::thread::scope(|sc| {
                let fold = &fold;
                let h = sc.spawn(move || fold.run(hi, hi[0] as usize, own_hi, best2, ec_best2));
                fold.run(lo, 0, own_lo, &mut self.best, &mut self.ec_best);
                h.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
            });
        } else {
            fold.run(cs, 0, &mut self.own, &mut self.best, &mut self.ec_best);
        }
        Ok(())
    }

    /// Choice `c`'s value in both lanes from the last `apply` of its part (cut at the
    /// adversary's caps in a game layer).
    fn choice(&self, c: usize) -> [f64; 2] {
        sum(
            self.sh[self.shape.owner[c] as usize],
            self.own[c],
            self.caps,
            c,
        )
    }

    /// The Bellman update of state `s` in both lanes from the last `apply` (0 without
    /// choices).
    fn value(&self, s: usize) -> [f64; 2] {
        let mut b = self.best[s];
        if let Some(b2) = self.best2.get(s) {
            b = [b[0].max(b2[0]), b[1].max(b2[1])];
        }
        if b[0] == f64::NEG_INFINITY {
            [0.0; 2]
        } else {
            b
        }
    }

    /// One sweep of part `b`: its rows applied to `x`, and each of its states' bounds
    /// tightened by its update, rounded outward. With `recycle`, each state's
    /// accumulators are reset once read, so the part is ready for its next sweep.
    fn improve(&mut self, b: usize, x: &mut [[f64; 2]]) -> Result<(), S::Error> {
        self.count(b)?;
        self.apply(b, x)?;
        for &s in &self.shape.parts[b] {
            let s = s as usize;
            let v = self.outward(s, self.value(s));
            x[s] = [x[s][0].max(v[0]), x[s][1].min(v[1])];
            if self.recycle {
                self.reset_state(s);
            }
        }
        self.ready[b] = self.recycle;
        Ok(())
    }

    /// State `s`'s accumulators at their start: its shared constant, no best yet.
    fn reset_state(&mut self, s: usize) {
        self.sh[s] = [self.shape.sh_const[s]; 2];
        self.best[s] = [f64::NEG_INFINITY; 2];
        if let Some(b2) = self.best2.get_mut(s) {
            *b2 = [f64::NEG_INFINITY; 2];
        }
    }

    fn states<'b>(&'b self, blocks: &'b [usize]) -> impl Iterator<Item = usize> + 'b {
        blocks.iter().flat_map(|&b| {
            self.shape.parts[self.shape.blocks[b].clone()]
                .iter()
                .flatten()
                .map(|&s| s as usize)
        })
    }

    /// Interval iteration on the rows of `blocks` until their gap is at most `target`
    /// (`x[s]` is `[lower, upper]`); returns the gap.
    fn interval(
        &mut self,
        blocks: &[usize],
        x: &mut [[f64; 2]],
        target: f64,
        budget: &mut Budget<'_>,
    ) -> Result<f64, S::Error> {
        let stopping = budget.cfg.stopping;
        loop {
            let g = self
                .states(blocks)
                .map(|s| gap(x[s][0], x[s][1], stopping))
                .fold(0.0, f64::max);
            if g <= target {
                return Ok(g);
            }
            budget.sweep(g)?;
            for &b in blocks {
                for part in self.shape.blocks[b].clone() {
                    self.improve(part, x)?;
                }
            }
            // Deflation: the best exit under the old upper bound caps the component, and
            // the best exit under the old lower bound lifts it (the robot reaches any
            // state of the component almost surely, so each state is worth its best exit).
            for &b in blocks {
                for &i in &self.ecs[b] {
                    let mut best = std::mem::replace(&mut self.ec_best[i], [0.0; 2]);
                    if let Some(b2) = self.ec_best2.get_mut(i) {
                        let b2 = std::mem::replace(b2, [0.0; 2]);
                        best = [best[0].max(b2[0]), best[1].max(b2[1])];
                    }
                    if self.ec_terms[i] == 0 {
                        // Every part of the block is counted by now.
                        let (owner, terms) = (&self.shape.owner, &self.terms);
                        self.ec_terms[i] = (self.shape.end_components[i].exits.iter())
                            .map(|&c| terms[owner[c as usize] as usize])
                            .fold(2, u32::max);
                    }
                    let best = outward2(best, self.ec_terms[i]);
                    for &s in &self.shape.end_components[i].states {
                        let v = &mut x[s as usize];
                        *v = [v[0].max(best[0]), v[1].min(best[1])];
                    }
                }
            }
        }
    }
}

/// Solves a streamed system as `cfg` says: the bounded horizon (`k` Jacobi steps), sound
/// bounds by interval iteration block by block, or the plain rule.
///
/// # Errors
/// The stream's failures; [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn solve<S: Stream>(
    m: &S,
    shape: &Shape,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, S::Error> {
    solve_on(Work::new(m, shape, None), cfg, limits, progress)
}

/// [`solve`] with the accumulators `w`.
fn solve_on<S: Stream>(
    mut w: Work<'_, S>,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, S::Error> {
    let shape = w.shape;
    let n = shape.sh_const.len();
    let all: Vec<usize> = (0..shape.blocks.len()).collect();
    let mut budget = Budget::new(cfg, limits, progress);
    if !cfg.sound || cfg.horizon.is_some() {
        // The plain rule or the horizon: one vector (in both lanes), over all blocks.
        let mut x = vec![[0.0; 2]; n];
        let mut old = x.clone();
        let mut residual = 0.0;
        let steps = cfg.horizon.unwrap_or(u64::MAX);
        let mut done = 0;
        while done < steps && n > 0 {
            if cfg.horizon.is_none() {
                budget.plain(residual)?;
            } else if done % 64 == 0 && limits.expired() {
                return Err(NumericError::Limit {
                    limit: "--timeout",
                    phase: "solve",
                    detail: format!("{done} of {steps} steps"),
                }
                .into());
            }
            old.copy_from_slice(&x);
            for part in 0..shape.parts.len() {
                w.apply(part, &old)?;
            }
            residual = 0.0;
            for (s, xs) in x.iter_mut().enumerate() {
                let v = w.value(s)[0];
                residual = f64::max(residual, super::plain::change(xs[0], v, cfg.stopping));
                *xs = [v, v];
            }
            done += 1;
            if cfg.horizon.is_some() {
                progress.tick(done, Some(residual));
                if residual == 0.0 {
                    // Saturated (see `plain::bounded`).
                    break;
                }
            }
            if cfg.horizon.is_none() && residual < cfg.epsilon {
                break;
            }
        }
        progress.finish();
        let x: Vec<f64> = x.iter().map(|v| v[0]).collect();
        let (upper, method) = match cfg.horizon {
            Some(k) => (
                Some(x.clone()),
                format!("bounded horizon ({k} steps, exact)"),
            ),
            None => (
                None,
                "value iteration (Jacobi, plain stopping rule: not a bound)".to_string(),
            ),
        };
        return Ok(Solution {
            choice: None,
            lower: x,
            upper,
            iterations: done,
            residual,
            blocks: 1,
            end_components: 0,
            method,
        });
    }
    let mut x = vec![[0.0, 1.0]; n];
    w.recycle = true;
    let tol = 2.0 * cfg.epsilon / shape.blocks.len().max(1) as f64;
    let mut inherited: f64 = 0.0;
    for b in 0..shape.blocks.len() {
        let g = w.interval(&[b], &mut x, inherited + tol, &mut budget)?;
        inherited = inherited.max(g);
    }
    let residual = w.interval(&all, &mut x, 2.0 * cfg.epsilon, &mut budget)?;
    progress.finish();
    Ok(Solution {
        choice: None,
        lower: x.iter().map(|v| v[0]).collect(),
        upper: Some(x.iter().map(|v| v[1]).collect()),
        iterations: budget.iterations,
        residual,
        blocks: shape.blocks.len(),
        end_components: shape.end_components.len(),
        method: format!(
            "interval iteration (Jacobi{}{}, end components deflated)",
            if shape.blocks.len() > 1 {
                ", topological order of the blocks"
            } else {
                ""
            },
            if shape.parts.len() > shape.blocks.len() {
                ", Gauss-Seidel between parts"
            } else {
                ""
            }
        ),
    })
}

/// A streamed layer of the stochastic game ([`super::game`]) also yields its end
/// components for the adversary's current answers.
pub trait GameStream: Stream {
    /// The maximal end components among the states of the parts that use only the choices
    /// `goes_on` admits (the others count as exits): where the adversary's answers that are
    /// optimal for the lower bounds let play go on.
    ///
    /// # Errors
    /// The traversal's own failures.
    fn end_components(&self, goes_on: &[bool]) -> Result<Vec<Deflate>, Self::Error>;
}

/// A streamed layer of the stochastic game and its solution: the states outside every
/// part keep their values from `start` (`[lower, upper]` per state: the layer's decided
/// nodes), the others start at `[0, 1]`. Bounded value iteration as [`super::game::solve`]
/// does on a stored system: both bounds swept with each choice cut at the adversary's
/// `caps` (Gauss-Seidel between parts, Jacobi inside one), the upper bounds of the end
/// components of the adversary's lower-bound-optimal answers deflated after sweeps 1, 2,
/// 4, 8, ... and every 32nd, until every gap is at most `inherited + 2 epsilon`. Returns
/// the solution over every state.
///
/// # Errors
/// The stream's failures; [`NumericError::Limit`] on the iteration bound or the deadline.
#[allow(clippy::too_many_arguments)]
pub fn solve_game<S: GameStream>(
    m: &S,
    shape: &Shape,
    caps: &Caps,
    start: &[[f64; 2]],
    inherited: f64,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, S::Error> {
    let mut w = Work::new(m, shape, Some(caps));
    let mut x = start.to_vec();
    for &s in shape.parts.iter().flatten() {
        x[s as usize] = [0.0, 1.0];
    }
    let mut budget = Budget::new(cfg, limits, progress);
    let tol = inherited + 2.0 * cfg.epsilon;
    let all: Vec<usize> = (0..shape.blocks.len()).collect();
    let width = |w: &Work<'_, S>, x: &[[f64; 2]]| {
        w.states(&all)
            .map(|s| gap(x[s][0], x[s][1], cfg.stopping))
            .fold(0.0, f64::max)
    };
    let (mut sweeps, mut end_components) = (0u64, 0usize);
    let mut goes_on = vec![false; shape.owner.len()];
    loop {
        let g = width(&w, &x);
        if g <= tol {
            break;
        }
        budget.sweep(g)?;
        for part in 0..shape.parts.len() {
            w.improve(part, &mut x)?;
        }
        sweeps += 1;
        if sweeps.is_power_of_two() || sweeps.is_multiple_of(32) {
            // From the sums of the last walk: the adversary lets a choice go on where that
            // is worth no more than its cap. Deflating any set is sound; these sets make
            // the upper bounds converge.
            for c in w.choices.iter().flatten() {
                let c = *c as usize;
                let h = w.sh[shape.owner[c] as usize][0];
                goes_on[c] = h + w.own[c][0] <= caps.lo[c];
            }
            let ecs = m.end_components(&goes_on)?;
            end_components = ecs.len();
            for ec in &ecs {
                let best = ec
                    .exits
                    .iter()
                    .map(|&c| {
                        let s = shape.owner[c as usize] as usize;
                        w.outward(s, w.choice(c as usize))[1]
                    })
                    .fold(0.0, f64::max);
                for &s in &ec.states {
                    let v = &mut x[s as usize][1];
                    *v = v.min(best);
                }
            }
        }
    }
    progress.finish();
    let residual = width(&w, &x);
    Ok(Solution {
        choice: None,
        lower: x.iter().map(|v| v[0]).collect(),
        upper: Some(x.iter().map(|v| v[1]).collect()),
        iterations: sweeps,
        residual,
        blocks: shape.blocks.len(),
        end_components,
        method: "bounded value iteration for stochastic games, streamed (Jacobi inside a part, Gauss-Seidel between parts, end components deflated)".into(),
    })
}

/// The maximal end components of each block of `shape` (whose own `end_components` are
/// not read), found by the numeric core's search ([`graph::maximal_end_components`]) on
/// the graph of the block's rows: read from the stream in two walks of each part, without
/// probabilities, numbered within the block, and dropped before the next block. The
/// stream carries only the entries between undecided states: `to_zero` are the runs of
/// choices that may also move to a value-0 state (a value-1 state is in the constants).
///
/// # Errors
/// The stream's failures.
pub fn end_components<S: Stream>(
    m: &S,
    shape: &Shape,
    to_zero: &[std::ops::Range<u32>],
) -> Result<Vec<Deflate>, S::Error> {
    let (n, k) = (shape.sh_const.len(), shape.owner.len());
    let mut leaves: Vec<bool> = shape.own_const.iter().map(|&p| p > 0.0).collect();
    for r in to_zero {
        leaves[r.start as usize..r.end as usize].fill(true);
    }
    // Each state's block, and each block's choices in one pass over them.
    let mut block_of = vec![u32::MAX; n];
    for (b, r) in shape.blocks.iter().enumerate() {
        for &s in shape.parts[r.clone()].iter().flatten() {
            block_of[s as usize] = b as u32;
        }
    }
    let by_block = graph::Rows::from_pairs(shape.blocks.len(), &|push| {
        for (c, &s) in shape.owner.iter().enumerate() {
            if block_of[s as usize] != u32::MAX {
                push(block_of[s as usize], c as u32);
            }
        }
    });
    drop(block_of);
    // Numbers within the current block (u32::MAX outside it).
    let (mut local, mut local_choice) = (vec![u32::MAX; n], vec![u32::MAX; k]);
    let failed = std::sync::Mutex::new(None);
    let fail = |r: Result<(), S::Error>| {
        if let Err(e) = r {
            let mut f = failed
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            f.get_or_insert(e);
        }
    };
    // Each block's search runs on a thread of its own while the next block's graph is
    // read (temporal5: 0.4 s of reading and 0.42 s of search per block; the phase took
    // 5.7 s one after the other, 4.2 s so); the components come out in the blocks'
    // order all the same.
    std::thread::scope(|sc| {
        let found = |h: std::thread::ScopedJoinHandle<'_, Vec<Deflate>>| {
            h.join().expect("the end-component search does not panic")
        };
        let (mut out, mut pending) = (Vec::new(), None);
        for (b, block) in shape.blocks.iter().enumerate() {
            let states: Vec<u32> = shape.parts[block.clone()].concat();
            for (i, &s) in states.iter().enumerate() {
                local[s as usize] = i as u32;
            }
            // The block's choices, state by state in the block's numbering; successors
            // outside the block are the one state outside the search's region.
            let choices = graph::Rows::from_pairs(states.len(), &|push| {
                for &c in by_block.of(b) {
                    push(local[shape.owner[c as usize] as usize], c);
                }
            });
            // Stored state by state: the block's numbering of its choices (the state outside
            // has none).
            let (mut first, of_block) = choices.into_parts();
            first.push(of_block.len());
            for (j, &c) in of_block.iter().enumerate() {
                local_choice[c as usize] = j as u32;
            }
            let outside = states.len() as u32;
            let to = |t: u32| match local[t as usize] {
                u32::MAX => outside,
                l => l,
            };
            let sh_leaves = states
                .iter()
                .map(|&s| shape.sh_const[s as usize] > 0.0)
                .chain([false])
                .collect();
            let own_leaves = of_block.iter().map(|&c| leaves[c as usize]).collect();
            let g = graph::Skeleton::new(
                first,
                sh_leaves,
                own_leaves,
                &|push| {
                    for part in block.clone() {
                        fail(m.shared(part, |s, t, _| push(local[s as usize], to(t))));
                    }
                },
                &|push| {
                    for part in block.clone() {
                        fail(m.own(part, |c, t, _| push(local_choice[c as usize], to(t))));
                    }
                },
            );
            if let Some(e) = failed
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .take()
            {
                return Err(e);
            }
            for &s in &states {
                local[s as usize] = u32::MAX;
            }
            for &c in &of_block {
                local_choice[c as usize] = u32::MAX;
            }
            let search = move || {
                let mut region = vec![true; states.len()];
                region.push(false);
                graph::maximal_end_components(&g, &region)
                    .into_iter()
                    .map(|ec| {
                        let mut d = Deflate {
                            states: ec.states.iter().map(|&s| states[s as usize]).collect(),
                            exits: ec
                                .exits
                                .iter()
                                .map(|&(_, c)| of_block[c as usize])
                                .collect(),
                        };
                        d.states.sort_unstable();
                        d.exits.sort_unstable();
                        d
                    })
                    .collect::<Vec<_>>()
            };
            if let Some(h) = pending.replace(sc.spawn(search)) {
                out.extend(found(h));
            }
        }
        out.extend(pending.map(found).unwrap_or_default());
        Ok(out)
    })
}

/// The value of every choice of the parts under `x` in one walk (cut at `caps` when
/// given; `-inf` for choices outside the parts): what the strategies are read from.
///
/// # Errors
/// The stream's failures.
pub fn choice_values<S: Stream>(
    m: &S,
    shape: &Shape,
    caps: Option<&Caps>,
    x: &[f64],
) -> Result<Vec<f64>, S::Error> {
    let mut w = Work::new(m, shape, caps);
    let xx: Vec<[f64; 2]> = x.iter().map(|&v| [v, v]).collect();
    let mut out = vec![f64::NEG_INFINITY; shape.owner.len()];
    for part in 0..shape.parts.len() {
        w.apply(part, &xx)?;
        for &c in &w.choices[part] {
            out[c as usize] = w.choice(c as usize)[0];
        }
    }
    Ok(out)
}

/// The stored system's end components among the choices `goes_on` admits, for checking
/// the streamed game solver against the stored one.
impl GameStream for (&super::System, &[u32]) {
    fn end_components(&self, goes_on: &[bool]) -> Result<Vec<Deflate>, NumericError> {
        let (sys, _) = *self;
        let region = vec![true; sys.num_states()];
        Ok(
            super::graph::maximal_end_components_among(sys, &region, &|c| goes_on[c])
                .into_iter()
                .map(|ec| Deflate {
                    states: ec.states,
                    exits: ec.exits.iter().map(|&(_, c)| c).collect(),
                })
                .collect(),
        )
    }
}

/// A stored [`super::System`] streamed entry by entry, for checking the streamed solver
/// against the stored one: the slice gives each state's part (its end components must be
/// given in the shape).
impl Stream for (&super::System, &[u32]) {
    type Error = NumericError;
    fn shared<F: FnMut(u32, u32, f64)>(&self, b: usize, mut f: F) -> Result<(), NumericError> {
        let (sys, part_of) = *self;
        for (s, &part) in part_of.iter().enumerate() {
            if part as usize == b {
                for (t, p) in sys.shared(s) {
                    f(s as u32, t as u32, p);
                }
            }
        }
        Ok(())
    }
    fn own<F: FnMut(u32, u32, f64)>(&self, b: usize, mut f: F) -> Result<(), NumericError> {
        let (sys, part_of) = *self;
        for (s, &part) in part_of.iter().enumerate() {
            if part as usize == b {
                for c in sys.choices(s) {
                    for (t, p) in sys.own.entries(c) {
                        f(c as u32, t as u32, p);
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::graph::maximal_end_components;
    use crate::numeric::{System, SystemBuilder};
    use crate::progress::Silent;

    /// How a stored system is cut for streaming.
    #[derive(Clone, Copy, Debug)]
    enum Cut {
        /// One block of one part.
        Whole,
        /// Its strongly connected components, a block of one part each.
        Components,
        /// One block with every state a part of its own (Gauss-Seidel).
        States,
    }

    /// The shape of a stored system under `cut`, and each state's part.
    fn shape_of(sys: &System, cut: Cut) -> (Shape, Vec<u32>) {
        let n = sys.num_states();
        let sccs = super::super::sound::Blocks::new(sys, matches!(cut, Cut::Components));
        let (parts, blocks): (Vec<Vec<u32>>, Vec<std::ops::Range<usize>>) = match cut {
            Cut::Whole | Cut::Components => {
                let k = sccs.blocks.len();
                (sccs.blocks.clone(), (0..k).map(|b| b..b + 1).collect())
            }
            Cut::States => {
                let every = 0..n;
                ((0..n as u32).map(|s| vec![s]).collect(), vec![every])
            }
        };
        let mut part_of = vec![0u32; n];
        for (i, p) in parts.iter().enumerate() {
            for &s in p {
                part_of[s as usize] = i as u32;
            }
        }
        let ecs = maximal_end_components(sys, &vec![true; n]);
        let mut owner = Vec::new();
        for s in 0..n {
            for _ in sys.choices(s) {
                owner.push(s as u32);
            }
        }
        let end_components = ecs
            .iter()
            .map(|ec| {
                let inside = |t: usize| ec.states.contains(&(t as u32));
                let exits = ec
                    .states
                    .iter()
                    .flat_map(|&s| sys.choices(s as usize))
                    .filter(|&c| {
                        let s = owner[c] as usize;
                        !sys.stays(s, c, &inside)
                    })
                    .map(|c| c as u32)
                    .collect();
                Deflate {
                    states: ec.states.clone(),
                    exits,
                }
            })
            .collect();
        // Strongly connected components of the system before quotienting: every end
        // component lies inside one block.
        let shape = Shape {
            owner,
            sh_const: sys.sh_const.clone(),
            own_const: sys.own_const.clone(),
            parts,
            blocks,
            end_components,
        };
        (shape, part_of)
    }

    /// A gambler's ruin with end components: states 0..4, from `i` the robot may bet
    /// (0.4 up, 0.6 down) or stay (a self-loop); reaching 5 is the target (the constant),
    /// falling below 0 is lost. State 5 is a waiting room: 0 and 5 shuttle between each
    /// other, which wins nothing.
    fn ruin() -> System {
        let mut b = SystemBuilder::new();
        for i in 0..5u32 {
            // bet: one up (to the target from 4), one down (lost from 0)
            if i < 4 {
                b.own(i + 1, 0.4);
            }
            if i > 0 {
                b.own(i - 1, 0.6);
            }
            b.end_choice(
                if i == 4 { 0.4 } else { 0.0 },
                if i == 0 { 0.6 } else { 0.0 },
            );
            // stay
            b.own(i, 1.0);
            b.end_choice(0.0, 0.0);
            if i == 0 {
                b.own(5, 1.0);
                b.end_choice(0.0, 0.0);
            }
            b.end_state(0.0, 0.0);
        }
        b.own(0, 1.0);
        b.end_choice(0.0, 0.0);
        b.end_state(0.0, 0.0);
        b.finish()
    }

    #[test]
    fn two_threads_give_the_one_threads_bounds_to_the_bit() {
        // A random system large enough to split, with self-loops (end components) and
        // mass to value 1 and 0; solved with every part on two threads and on one.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = 3_000u32;
        let mut b = SystemBuilder::new();
        for s in 0..n {
            let sh = rng.gen_bool(0.5);
            if sh {
                b.shared(rng.gen_range(0..n), 0.25);
            }
            let left = if sh { 0.75 } else { 1.0 };
            for _ in 0..rng.gen_range(1..4) {
                if rng.gen_bool(0.2) {
                    b.own(s, left);
                    b.end_choice(0.0, 0.0);
                } else {
                    let t = (s + rng.gen_range(1..5)) % n;
                    b.own(t, left * 0.9);
                    b.end_choice(left * 0.05, left * 0.05);
                }
            }
            b.end_state(0.0, 0.0);
        }
        let sys = b.finish();
        let cfg = SolveConfig {
            epsilon: 1e-9,
            sound: true,
            topological: true,
            ..SolveConfig::default()
        };
        for cut in [Cut::Whole, Cut::Components] {
            let (shape, part_of) = shape_of(&sys, cut);
            assert!(!shape.end_components.is_empty());
            let m = (&sys, part_of.as_slice());
            let one = Work::new(&m, &shape, None).with_parallel(usize::MAX);
            let two = Work::new(&m, &shape, None).with_parallel(2);
            assert!(two.best2.len() == n as usize && one.best2.is_empty());
            let a = solve_on(one, &cfg, &Limits::default(), &Silent).unwrap();
            let b = solve_on(two, &cfg, &Limits::default(), &Silent).unwrap();
            assert_eq!(a.lower, b.lower, "{cut:?}");
            assert_eq!(a.upper, b.upper, "{cut:?}");
            assert_eq!(a.iterations, b.iterations, "{cut:?}");
            let stored =
                crate::numeric::sound::solve(&sys, &cfg, &Limits::default(), &Silent).unwrap();
            let (hi, stored_hi) = (b.upper.as_ref().unwrap(), stored.upper.as_ref().unwrap());
            for (s, (&lo, &h)) in b.lower.iter().zip(hi).enumerate() {
                assert!(lo <= stored_hi[s] + 1e-12, "{cut:?} state {s}");
                assert!(stored.lower[s] <= h + 1e-12, "{cut:?} state {s}");
            }
        }
    }

    #[test]
    fn streamed_interval_iteration_contains_the_stored_solvers_values() {
        let sys = ruin();
        let cfg = SolveConfig {
            epsilon: 1e-9,
            sound: true,
            topological: true,
            ..SolveConfig::default()
        };
        let stored = crate::numeric::sound::solve(&sys, &cfg, &Limits::default(), &Silent).unwrap();
        // Gambler's ruin, p = 0.4, from i of 5 with absorption at 5 and at -1 (6 steps):
        // (1 - (q/p)^(i+1)) / (1 - (q/p)^6).
        let r: f64 = 0.6 / 0.4;
        for cut in [Cut::Whole, Cut::Components, Cut::States] {
            let (shape, part_of) = shape_of(&sys, cut);
            let m = (&sys, part_of.as_slice());
            let sol = solve(&m, &shape, &cfg, &Limits::default(), &Silent).unwrap();
            let hi = sol.upper.as_ref().unwrap();
            for (i, &h) in hi.iter().enumerate() {
                let exact = (1.0 - r.powi(i as i32 % 5 + 1)) / (1.0 - r.powi(6));
                assert!(
                    sol.lower[i] - 1e-12 <= exact && exact <= h + 1e-12,
                    "{cut:?} state {i}: [{}, {h}] misses {exact}",
                    sol.lower[i],
                );
                assert!(h - sol.lower[i] <= 2e-9);
                assert!((stored.lower[i] - exact).abs() <= 2e-9);
            }
        }
    }

    /// The streamed search for end components ([`end_components`]), reading each block's
    /// rows from the stream, finds the stored search's components and exits on random
    /// systems with shared and own parts, some moving to value-1 or value-0 states, under
    /// every cut.
    #[test]
    fn the_streamed_end_components_are_the_stored_searchs() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let mut found = 0;
        for round in 0..200 {
            let n = rng.gen_range(1..9usize);
            let mut b = SystemBuilder::new();
            // Mass out of the system, or none (mostly): to value 1 or to value 0.
            let out = |rng: &mut rand_chacha::ChaCha8Rng| match rng.gen_range(0..8) {
                0 => (0.25, 0.0),
                1 => (0.0, 0.25),
                _ => (0.0, 0.0),
            };
            for _ in 0..n {
                let shared = rng.gen_bool(0.3);
                let (sh_one, sh_zero) = if shared { out(&mut rng) } else { (0.0, 0.0) };
                let mut sh_left = 0.0;
                if shared {
                    sh_left = 0.5 - sh_one - sh_zero;
                    b.shared(rng.gen_range(0..n) as u32, sh_left);
                }
                for _ in 0..rng.gen_range(1..4) {
                    let (one, zero) = out(&mut rng);
                    let left = 1.0 - sh_left - sh_one - sh_zero - one - zero;
                    b.own(rng.gen_range(0..n) as u32, left / 2.0);
                    b.own(rng.gen_range(0..n) as u32, left / 2.0);
                    b.end_choice(one, zero);
                }
                b.end_state(sh_one, sh_zero);
            }
            let sys = b.finish();
            // By the definition, over every set of states: an end component's states each
            // have a choice staying in the set, and those choices connect the set; the
            // maximal ones are the components.
            let stays = |set: u32, s: usize, c: usize| sys.stays(s, c, &|t| set >> t & 1 == 1);
            let is_ec = |set: u32| {
                let inside: Vec<usize> = (0..n).filter(|&s| set >> s & 1 == 1).collect();
                let reach = |from: usize| {
                    let mut seen = 1u32 << from;
                    loop {
                        let mut next = seen;
                        for &s in &inside {
                            for c in sys
                                .choices(s)
                                .filter(|&c| seen >> s & 1 == 1 && stays(set, s, c))
                            {
                                for t in sys
                                    .shared(s)
                                    .map(|e| e.0)
                                    .chain(sys.own.entries(c).map(|e| e.0))
                                {
                                    next |= 1 << t;
                                }
                            }
                        }
                        if next == seen {
                            return seen;
                        }
                        seen = next;
                    }
                };
                set != 0
                    && inside
                        .iter()
                        .all(|&s| sys.choices(s).any(|c| stays(set, s, c)))
                    && inside.iter().all(|&s| reach(s) == set)
            };
            let ecs: Vec<u32> = (1..1u32 << n).filter(|&x| is_ec(x)).collect();
            let mut brute: Vec<Vec<u32>> = ecs
                .iter()
                .filter(|&&x| !ecs.iter().any(|&y| y != x && y & x == x))
                .map(|&x| (0..n as u32).filter(|&s| x >> s & 1 == 1).collect())
                .collect();
            brute.sort();
            // The stream knows the value-1 constants; the value-0 mass is told apart.
            let zero: Vec<u32> = (0..n)
                .flat_map(|s| sys.choices(s).map(move |c| (s, c)))
                .filter(|&(s, c)| sys.sh_zero[s] > 0.0 || sys.own_zero[c] > 0.0)
                .map(|(_, c)| c as u32)
                .collect();
            let runs: Vec<std::ops::Range<u32>> = zero.iter().map(|&c| c..c + 1).collect();
            for cut in [Cut::Whole, Cut::Components, Cut::States] {
                let (shape, part_of) = shape_of(&sys, cut);
                let m = (&sys, part_of.as_slice());
                let mut got = end_components(&m, &shape, &runs).unwrap();
                got.sort_by_key(|d| d.states[0]);
                let mut want = shape.end_components.clone();
                want.sort_by_key(|d| d.states[0]);
                assert_eq!(got, want, "round {round}, {cut:?}");
                let states: Vec<Vec<u32>> = want.iter().map(|d| d.states.clone()).collect();
                assert_eq!(states, brute, "round {round}: the definition's components");
                found += want.len();
            }
        }
        assert!(found > 100, "only {found} end components in all");
    }

    /// The streamed game solver against the stored one ([`crate::numeric::game::solve`]) on
    /// random capped systems with end components, under two cuts: their bounds overlap and
    /// the streamed one stops only once its gap is small. Without deflation the upper
    /// bounds of the end components would never fall (the iteration bound ends the run).
    #[test]
    fn the_streamed_game_solver_agrees_with_the_stored_one() {
        use crate::numeric::game::{self, Caps};
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let cfg = SolveConfig {
            epsilon: 1e-9,
            ..SolveConfig::default()
        };
        for round in 0..60 {
            let n = rng.gen_range(1..7usize);
            let mut b = SystemBuilder::new();
            let mut lo_caps = Vec::new();
            for _ in 0..n {
                for _ in 0..rng.gen_range(1..4) {
                    // Most choices keep all their mass among the states (end components).
                    let mut left = 1.0f64;
                    for _ in 0..rng.gen_range(0..3) {
                        let p = (left * rng.gen_range(0.1..1.0f64) * 100.0).round() / 100.0;
                        if p > 0.0 && p < left {
                            b.own(rng.gen_range(0..n) as u32, p);
                            left -= p;
                        }
                    }
                    // The rest: to value 1, to a state, or lost (value 0); both of the
                    // first and the last leave the system.
                    let (to_one, to_zero, kept) = match rng.gen_range(0..10) {
                        0..=2 => (left, 0.0, false),
                        3..=8 => (0.0, 0.0, true),
                        _ => (0.0, left, false),
                    };
                    if kept {
                        b.own(rng.gen_range(0..n) as u32, left);
                    }
                    b.end_choice(to_one, to_zero);
                    lo_caps.push(if rng.gen_bool(0.4) {
                        rng.gen_range(0.0..1.0f64)
                    } else {
                        f64::INFINITY
                    });
                }
                b.end_state(0.0, 0.0);
            }
            let sys = b.finish();
            let caps = Caps {
                hi: lo_caps.clone(),
                lo: lo_caps,
            };
            let stored = game::solve(&sys, &caps, 0.0, &cfg, &Limits::default(), &Silent).unwrap();
            let shi = stored.upper.as_ref().unwrap();
            for cut in [Cut::Whole, Cut::States] {
                let (shape, part_of) = shape_of(&sys, cut);
                let m = (&sys, part_of.as_slice());
                let start = vec![[0.0, 1.0]; n];
                let sol = solve_game(
                    &m,
                    &shape,
                    &caps,
                    &start,
                    0.0,
                    &cfg,
                    &Limits::default(),
                    &Silent,
                )
                .unwrap_or_else(|e| panic!("round {round} {cut:?}: {e}"));
                let hi = sol.upper.as_ref().unwrap();
                for s in 0..n {
                    assert!(
                        sol.lower[s] <= shi[s] + 1e-12 && stored.lower[s] <= hi[s] + 1e-12,
                        "round {round} {cut:?} state {s}: streamed [{}, {}] stored [{}, {}]",
                        sol.lower[s],
                        hi[s],
                        stored.lower[s],
                        shi[s]
                    );
                    assert!(hi[s] - sol.lower[s] <= 2e-9 + 1e-12);
                }
            }
        }
    }

    #[test]
    fn without_deflation_the_upper_bound_would_stay_at_one() {
        // The same system with its end components withheld: the upper bound of the
        // states that can stay forever never falls, and the iteration bound ends it.
        let sys = ruin();
        let (mut shape, part_of) = shape_of(&sys, Cut::States);
        shape.end_components.clear();
        let cfg = SolveConfig {
            epsilon: 1e-6,
            sound: true,
            max_iterations: 10_000,
            ..SolveConfig::default()
        };
        let m = (&sys, part_of.as_slice());
        let err = solve(&m, &shape, &cfg, &Limits::default(), &Silent).unwrap_err();
        assert!(matches!(
            err,
            NumericError::Limit {
                limit: "--max-iterations",
                ..
            }
        ));
    }

    #[test]
    fn the_horizon_and_the_plain_rule_match_the_stored_ones() {
        let sys = ruin();
        let (shape, part_of) = shape_of(&sys, Cut::States);
        let m = (&sys, part_of.as_slice());
        let cfg = SolveConfig {
            horizon: Some(7),
            ..SolveConfig::default()
        };
        let a = solve(&m, &shape, &cfg, &Limits::default(), &Silent).unwrap();
        let b = crate::numeric::plain::bounded(&sys, 7, &Limits::default(), &Silent).unwrap();
        assert_eq!(a.lower, b.lower);
        let cfg = SolveConfig {
            sound: false,
            method: crate::numeric::ViMethod::Jacobi,
            epsilon: 1e-8,
            ..SolveConfig::default()
        };
        let a = solve(&m, &shape, &cfg, &Limits::default(), &Silent).unwrap();
        let b = crate::numeric::plain::value_iteration(&sys, &cfg, &Limits::default(), &Silent)
            .unwrap();
        assert_eq!(a.iterations, b.iterations);
        for (x, y) in a.lower.iter().zip(&b.lower) {
            assert!((x - y).abs() < 1e-15);
        }
    }
}
