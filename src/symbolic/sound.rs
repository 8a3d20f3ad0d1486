//! Sound value iteration on decision diagrams: the symbolic twin of `explicit::sound`.
//! Maximal end components of the undecided states are found as BDD fixpoints (trim the
//! states without an action staying inside, split into strongly connected components by
//! forward-backward reachability, repeat), and each step caps the upper bound on every
//! component by its best exit.

use super::precompute::Spaces;
use super::product::SymbolicProduct;
use super::relation::Transitions;
use super::value_iteration::Stepper;
use super::{Checkpoint, SymbolicError};
use crate::dd::{Add, Bdd, DdError};
use crate::encoding::{Copy, Layout};
use crate::numeric::{SolveConfig, Stopping};
use crate::progress::Progress;

struct Graph<'a> {
    vars: Vec<u32>,
    bm: &'a crate::dd::BddManager,
}

impl Graph<'_> {
    /// What `t` reaches from `from` (or reaches `from`, backwards), frontier by frontier.
    fn closure(t: &Transitions, from: &Bdd, forward: bool) -> Result<Bdd, DdError> {
        let mut r = from.clone();
        let mut front = from.clone();
        loop {
            let step = if forward {
                t.post(&front)?
            } else {
                t.pre(&front)?
            };
            front = step.and_not(&r)?;
            if front.is_false() {
                return Ok(r);
            }
            r = r.or(&front)?;
        }
    }
    fn one_state(&self, c: &Bdd) -> Result<Bdd, DdError> {
        let path = c.pick_path().unwrap_or_default();
        let mut f = self.bm.t();
        for &v in &self.vars {
            let b = path.iter().find(|(x, _)| *x == v).is_some_and(|(_, b)| *b);
            f = f.and(&if b {
                self.bm.var(v)?
            } else {
                self.bm.not_var(v)?
            })?;
        }
        Ok(f)
    }
}

/// A maximal end component: its states and its enabled `(action, state)` pairs with a
/// successor outside it.
pub(crate) struct Mec {
    pub states: Bdd,
    pub exits: Bdd,
}

/// The maximal end components inside `regions` (disjoint sets no end component crosses,
/// such as the DFA's stages), as BDDs over product states. Each piece of the
/// decomposition carries the transitions from its states only, so the relational products
/// shrink with the pieces.
pub(crate) fn maximal_end_components(
    p: &SymbolicProduct,
    sp: &Spaces,
    lay: &Layout,
    bm: &crate::dd::BddManager,
    regions: &[Bdd],
    ck: &mut Checkpoint,
) -> Result<Vec<Mec>, SymbolicError> {
    maximal_end_components_among(p, sp, lay, bm, regions, None, ck)
}

/// [`maximal_end_components`] using only the choices `allowed` admits (`(a, x, q)`; the
/// others count as leaving, so they are among the exits): the stochastic game's streamed
/// layers ask for the end components in which the adversary's answers keep play going.
pub(crate) fn maximal_end_components_among(
    p: &SymbolicProduct,
    sp: &Spaces,
    lay: &Layout,
    bm: &crate::dd::BddManager,
    regions: &[Bdd],
    allowed: Option<&Bdd>,
    ck: &mut Checkpoint,
) -> Result<Vec<Mec>, SymbolicError> {
    let e = |x| SymbolicError::from_dd("solve (sound)", x);
    let ps = lay.product_state();
    let g = Graph {
        vars: lay.vars(&ps, Copy::Cur),
        bm,
    };
    let mut work = Vec::with_capacity(regions.len());
    for r in regions {
        let t = p.rel.restrict_states(r).map_err(e)?;
        let t = match allowed {
            Some(a) => t.restrict_choices(a).map_err(e)?,
            None => t,
        };
        work.push((r.clone(), t));
    }
    let mut out = Vec::new();
    while let Some((mut c, mut t)) = work.pop() {
        // Trim: keep states with an action staying in c, and a predecessor and a
        // successor in c through such actions.
        let (inside, act) = loop {
            let act = t.surely_in(&c).map_err(e)?;
            let inside = t.restrict_choices(&act).map_err(e)?;
            let with = act.exists(&sp.action).map_err(e)?;
            let with = with
                .and(&inside.post(&with).map_err(e)?)
                .and_then(|w| w.and(&inside.pre(&w)?))
                .map_err(e)?;
            if with == c {
                break (inside, act);
            }
            c = with;
            t = t.restrict_states(&c).map_err(e)?;
        };
        if c.is_false() {
            continue;
        }
        ck.check()?;
        // One strongly connected component around a state; if it is all of c, c is maximal.
        let v = g.one_state(&c).map_err(e)?;
        let fw = Graph::closure(&inside, &v, true).map_err(e)?;
        let bw = Graph::closure(&inside, &v, false).map_err(e)?;
        let scc = fw.and(&bw).map_err(e)?;
        if scc == c {
            let exits = p.enabled.and(&c).and_then(|x| x.and_not(&act)).map_err(e)?;
            out.push(Mec { states: c, exits });
            continue;
        }
        // The rest splits at the component: what reaches from it, what reaches it, others.
        let parts = [
            fw.and_not(&scc).map_err(e)?,
            bw.and_not(&fw).map_err(e)?,
            c.and_not(&fw).and_then(|r| r.and_not(&bw)).map_err(e)?,
            scc,
        ];
        for part in parts {
            if !part.is_false() {
                let tp = t.restrict_states(&part).map_err(e)?;
                work.push((part, tp));
            }
        }
    }
    Ok(out)
}

/// What interval iteration computed.
pub(crate) struct SymbolicBounds {
    pub lower: Add,
    pub upper: Add,
    pub iterations: u64,
    pub gap: f64,
    /// Stages solved one after the other (1 without topological order).
    pub stages: usize,
}

/// The undecided states split by the strongly connected components of the DFA states
/// the product moves between (`q -> q'` when some reachable product state with DFA state
/// `q` has a successor with `q'`), sinks first: a stage's successors lie in it or in
/// stages before it. A nested-F task has a chain of DFA states, hence one stage per
/// subgoal; the maximal end components lie inside stages (their states are strongly
/// connected).
pub(super) fn dfa_stages(
    p: &SymbolicProduct,
    lay: &Layout,
    bm: &crate::dd::BddManager,
    maybe: &Bdd,
) -> Result<Vec<Bdd>, DdError> {
    let n = lay.metas[lay.dfa].domain as usize;
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut here = Vec::with_capacity(n);
    for (q, out) in succ.iter_mut().enumerate() {
        let from = maybe.and(&lay.cube(bm, lay.dfa, Copy::Cur, q as u64)?)?;
        let next = if from.is_false() {
            from.clone()
        } else {
            p.rel.post(&from)?
        };
        for r in 0..n {
            if r != q
                && !next
                    .and(&lay.cube(bm, lay.dfa, Copy::Cur, r as u64)?)?
                    .is_false()
            {
                out.push(r as u32);
            }
        }
        here.push(from);
    }
    let comps = crate::numeric::graph::sccs(n, &|_| true, &|q, v| v.extend(&succ[q]));
    let mut stages = Vec::new();
    for comp in comps {
        let mut st = bm.f();
        for q in comp {
            st = st.or(&here[q as usize])?;
        }
        if !st.is_false() {
            stages.push(st);
        }
    }
    Ok(stages)
}

/// Interval iteration with deflation, stage by stage in topological order of the DFA's
/// components (`cfg.topological`; else one stage): a stage's sweeps multiply only its
/// rows, and it stops when its gap is within what it inherits from the stages solved
/// before plus `epsilon / stages`; a final sweep over everything checks `epsilon`.
pub(crate) fn interval_iteration(
    inp: &super::Inputs<'_>,
    sp: &Spaces,
    ck: &mut Checkpoint,
) -> Result<SymbolicBounds, SymbolicError> {
    let (p, lay, dd, cfg, progress) = (inp.p, inp.lay, inp.dd, inp.cfg, inp.progress);
    let (prob0, prob1) = (inp.zero, inp.one);
    let e = |x| SymbolicError::from_dd("solve (sound)", x);
    let am = &dd.am;
    let maybe = p
        .reach
        .and_not(prob0)
        .and_then(|m| m.and_not(prob1))
        .map_err(e)?;
    let one = am.from_bdd(prob1).map_err(e)?;
    let stages = if cfg.topological {
        dfa_stages(p, lay, &dd.bm, &maybe).map_err(e)?
    } else {
        vec![maybe.clone()]
    };
    let mecs = maximal_end_components(p, sp, lay, &dd.bm, &stages, ck)?;
    // Exits of each component: enabled actions that leave it.
    let mut exits = Vec::with_capacity(mecs.len());
    for m in &mecs {
        exits.push(am.from_bdd(&m.exits).map_err(e)?);
    }
    let maybe01 = am.from_bdd(&maybe).map_err(e)?;
    let mut iv = Iv {
        lo: one.clone(),
        hi: one.plus(&maybe01).map_err(e)?,
        iterations: 0,
    };
    let share = cfg.epsilon / stages.len().max(1) as f64;
    // The components with states among `rows`, as 0/1 ADDs beside their exits.
    let comps_within = |rows: &Bdd| -> Result<Vec<(Add, &Add)>, SymbolicError> {
        let mut v = Vec::new();
        for (m, ex) in mecs.iter().zip(&exits) {
            if !m.states.and(rows).map_err(e)?.is_false() {
                v.push((am.from_bdd(&m.states).map_err(e)?, ex));
            }
        }
        Ok(v)
    };
    let cx = Ctx {
        mx: inp.mx().map_err(e)?,
        lay,
        dd,
        sp,
        cfg,
        progress,
    };
    let mut inherited: f64 = 0.0;
    for stage in &stages {
        let g = iv.run(&cx, stage, &comps_within(stage)?, inherited + share, ck)?;
        inherited = inherited.max(g);
    }
    // The configured rule over all undecided states.
    let gap = iv.run(&cx, &maybe, &comps_within(&maybe)?, cfg.epsilon, ck)?;
    Ok(SymbolicBounds {
        lower: iv.lo,
        upper: iv.hi,
        iterations: iv.iterations,
        gap,
        stages: stages.len(),
    })
}

/// What every stage's sweeps read.
struct Ctx<'a> {
    mx: &'a super::product::Matrices,
    lay: &'a Layout,
    dd: &'a super::Dd,
    sp: &'a Spaces,
    cfg: &'a SolveConfig,
    progress: &'a dyn Progress,
}

/// The bounds being iterated.
struct Iv {
    lo: Add,
    hi: Add,
    iterations: u64,
}

impl Iv {
    /// Sweeps the rows of `rows` until their gap is below `target`; returns the gap.
    fn run(
        &mut self,
        cx: &Ctx<'_>,
        rows: &Bdd,
        comps: &[(Add, &Add)],
        target: f64,
        ck: &mut Checkpoint,
    ) -> Result<f64, SymbolicError> {
        let Ctx {
            mx,
            lay,
            dd,
            sp,
            cfg,
            progress,
        } = *cx;
        let e = |x| SymbolicError::from_dd("solve (sound)", x);
        let am = &dd.am;
        let st = Stepper::new(mx, lay, rows, am, sp).map_err(e)?;
        let rows01 = am.from_bdd(rows).map_err(e)?;
        let keep = am.from_bdd(&rows.not().map_err(e)?).map_err(e)?;
        loop {
            let diff = self
                .hi
                .minus(&self.lo)
                .and_then(|d| d.times(&rows01))
                .map_err(e)?;
            let gap = match cfg.stopping {
                Stopping::Absolute => diff.max_value(),
                Stopping::Relative => diff
                    .div(
                        &self
                            .hi
                            .plus(
                                &am.from_bdd(&self.hi.to_bdd(&dd.bm, |x| x <= 0.0).map_err(e)?)
                                    .map_err(e)?,
                            )
                            .map_err(e)?,
                    )
                    .map_err(e)?
                    .max_value(),
            };
            if gap < target {
                return Ok(gap);
            }
            if self.iterations >= cfg.max_iterations {
                return Err(SymbolicError::Limit {
                    limit: "--max-iterations",
                    phase: "solve (sound)",
                    detail: format!(
                        "bounds {gap:.3e} apart after {} iterations",
                        self.iterations
                    ),
                });
            }
            let ql = st.q(&self.lo).map_err(e)?;
            let mut nl = ql
                .max_abstract(&st.action_vars)
                .and_then(|x| x.plus(&self.lo.times(&keep)?))
                .map_err(e)?;
            let qh = st.q(&self.hi).map_err(e)?;
            let mut nh = qh
                .max_abstract(&st.action_vars)
                .and_then(|x| x.plus(&self.hi.times(&keep)?))
                .and_then(|x| x.min(&self.hi))
                .map_err(e)?;
            // Deflate: move both bounds of each component of these rows to its best exit
            // (capping the upper, lifting the lower: the robot reaches any state of an end
            // component almost surely, so each is worth its best exit).
            if !comps.is_empty() {
                let mut cap = am.constant(1.0).map_err(e)?;
                let mut floor = am.zero().map_err(e)?;
                for (m01, ex) in comps {
                    let best = qh.times(ex).map_err(e)?.max_value().max(0.0);
                    cap = cap
                        .min(
                            &m01.scale(best - 1.0)
                                .and_then(|x| x.plus(&am.constant(1.0)?))
                                .map_err(e)?,
                        )
                        .map_err(e)?;
                    let least = ql.times(ex).map_err(e)?.max_value().max(0.0);
                    floor = floor.max(&m01.scale(least).map_err(e)?).map_err(e)?;
                }
                nh = nh.min(&cap).map_err(e)?;
                nl = nl.max(&floor).map_err(e)?;
            }
            self.lo = nl;
            self.hi = nh;
            self.iterations += 1;
            if self.iterations.is_multiple_of(8) {
                progress.tick(self.iterations, Some(gap));
            }
            ck.iteration()?;
        }
    }
}
