//! Symbolic reachability, the DFA encoded in decision-diagram variables, and the product
//! `MDP x DFA` (SPEC 5): `(x, q) --a--> (x', delta(q, L(x')))`, targets absorbing.

use super::model::{Dd, SymbolicMdp};
use super::relation::Transitions;
use super::{Checkpoint, SymbolicError};
use crate::dd::{Add, Bdd, Cube, DdError};
use crate::dfa::Conjuncts;
use crate::encoding::Copy;
use crate::progress::Progress;

/// The product's matrices the solvers read, rows only at reachable non-target states.
pub(crate) struct Matrices {
    /// The robot part of Eq. 1.
    pub robot: Add,
    /// Its human part, without action variables.
    pub human: Add,
    /// `(a, x, q)` with the action enabled, as a 0/1 ADD.
    pub enabled01: Add,
}

/// The product, restricted to its reachable part.
pub struct SymbolicProduct {
    /// `T(a, x, q, x', q')`, rows only at reachable non-target states (`--relation
    /// monolithic` only; the solvers read the matrices).
    pub trans: Option<Add>,
    /// `(q, x', q')`: the DFA's step; the rows of the matrices are the reachable states
    /// with it ([`on_rows`]).
    delta: Bdd,
    /// The solvers' matrices, made on first use.
    matrices: std::sync::OnceLock<Matrices>,
    /// The qualitative transition relation (partitioned or monolithic), rows as `robot`.
    pub(crate) rel: Transitions,
    /// `(a, x, q)` pairs with some successor (the enabled actions).
    pub enabled: Bdd,
    /// Reachable MDP states.
    pub reach_mdp: Bdd,
    /// Reachable product states.
    pub reach: Bdd,
    /// The initial product state.
    pub initial: Bdd,
    /// Reachable target states.
    pub target: Bdd,
    /// Accepting DFA states (over the current DFA variable).
    pub accepting: Bdd,
}

/// Least fixpoint of `from` under the image `post` (successors as current states): the
/// states reachable, frontier by frontier.
pub(crate) fn reachable(
    from: &Bdd,
    post: &dyn Fn(&Bdd) -> Result<Bdd, DdError>,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<Bdd, SymbolicError> {
    let mut r = from.clone();
    let mut frontier = from.clone();
    let mut step = 0u64;
    loop {
        let img = post(&frontier).map_err(|e| ck.dd(e))?;
        let new = img.and_not(&r).map_err(|e| ck.dd(e))?;
        if new.is_false() {
            return Ok(r);
        }
        r = r.or(&new).map_err(|e| ck.dd(e))?;
        frontier = new;
        step += 1;
        progress.tick(step, None);
        ck.check()?;
    }
}

/// The image through one BDD relation `rel(cur, next)` (the game's moves, the action
/// already quantified): `s` to the successors over current variables.
pub(crate) fn image<'a>(
    dd: &Dd,
    rel: &'a Bdd,
    cur_vars: &[u32],
    next_to_cur: Vec<(u32, u32)>,
) -> Result<impl Fn(&Bdd) -> Result<Bdd, DdError> + 'a, DdError> {
    let cube = dd.bm.cube(cur_vars)?;
    Ok(move |s: &Bdd| s.and_exists(rel, &cube)?.relabel(&next_to_cur))
}

fn guard_bdd(dd: &Dd, cubes: &[Cube], labels: &[Bdd]) -> Result<Bdd, DdError> {
    let mut g = dd.bm.f();
    for c in cubes {
        let mut t = dd.bm.t();
        for (j, l) in labels.iter().enumerate() {
            if c.pos >> j & 1 == 1 {
                t = t.and(l)?;
            } else if c.neg >> j & 1 == 1 {
                t = t.and_not(l)?;
            }
        }
        g = g.or(&t)?;
    }
    Ok(g)
}

/// The DFA as relations: `delta(q, x', q')` (the step on the next state's label, from
/// non-accepting `q` only: targets are absorbing) and `accepting(q)`.
///
/// With several conjuncts (the symbolic DFA), each part's states sit in its own bits of
/// the DFA variable: `delta` is the conjunction of the parts' step relations (each over
/// its own bits and the next state's labels) outside the accepting codes, and
/// `accepting` the conjunction of the parts' accepting sets. One part is the enumerated
/// DFA, and the same code builds its relation. With a sink (see `Conjuncts`), a step into
/// a code where some part is dead goes to the sink instead (its bit set, the parts' bits
/// zero), and the sink loops on every letter.
pub(crate) fn dfa_relation(m: &SymbolicMdp, dfa: &Conjuncts) -> Result<(Bdd, Bdd), DdError> {
    let dd = &m.dd;
    let lay = &m.layout;
    let labels_next: Vec<Bdd> = m
        .labels
        .iter()
        .map(|l| l.relabel(&lay.cur_to_next(&lay.state)))
        .collect::<Result<_, _>>()?;
    let meta = &lay.metas[lay.dfa];
    // `part = v` over the bits of part `i`, copy `c`.
    let cube = |i: usize, c: Copy, v: usize| -> Result<Bdd, DdError> {
        let (o, w) = (dfa.offsets[i] as usize, dfa.widths[i] as usize);
        let mut f = dd.bm.t();
        for (k, &x) in meta.vars(c)[o..o + w].iter().enumerate() {
            f = f.and(&if v >> k & 1 == 1 {
                dd.bm.var(x)?
            } else {
                dd.bm.not_var(x)?
            })?;
        }
        Ok(f)
    };
    let mut delta = dd.bm.t();
    let mut accepting = dd.bm.t();
    for (i, part) in dfa.parts.iter().enumerate() {
        let mut step = dd.bm.f();
        let mut acc = dd.bm.f();
        for q in 0..part.num_states() {
            let here = cube(i, Copy::Cur, q)?;
            if part.accepting[q] {
                acc = acc.or(&here)?;
                if dfa.len() == 1 {
                    continue;
                }
            }
            for edge in &part.edges[q] {
                let g = guard_bdd(dd, &edge.guard.disjoint_cubes(), &labels_next)?;
                let to = cube(i, Copy::Next, edge.target)?;
                step = step.or(&here.and(&g)?.and(&to)?)?;
            }
            dd.step()?;
        }
        delta = delta.and(&step)?;
        accepting = accepting.and(&acc)?;
    }
    if let Some(sink) = dfa.sink {
        let bit = sink.trailing_zeros() as usize;
        let (fc, fnext) = (meta.cur[bit], meta.next[bit]);
        let parts_bits = |c: Copy| meta.vars(c)[..bit].to_vec();
        let zero = |c: Copy| -> Result<Bdd, DdError> {
            let mut f = dd.bm.t();
            for x in parts_bits(c) {
                f = f.and(&dd.bm.not_var(x)?)?;
            }
            Ok(f)
        };
        let mut dead_next = dd.bm.f();
        for (i, dead) in dfa.dead.iter().enumerate() {
            for (q, _) in dead.iter().enumerate().filter(|(_, &d)| d) {
                dead_next = dead_next.or(&cube(i, Copy::Next, q)?)?;
            }
        }
        let (not_fc, not_fn) = (dd.bm.not_var(fc)?, dd.bm.not_var(fnext)?);
        let (is_fc, is_fn) = (dd.bm.var(fc)?, dd.bm.var(fnext)?);
        let to_live = delta.and_not(&dead_next)?.and(&not_fn)?;
        let into_dead = delta
            .and(&dead_next)?
            .exists(&dd.bm.cube(&parts_bits(Copy::Next))?)?;
        let to_sink = into_dead.and(&is_fn)?.and(&zero(Copy::Next)?)?;
        let from_sink = is_fc
            .and(&zero(Copy::Cur)?)?
            .and(&is_fn)?
            .and(&zero(Copy::Next)?)?;
        delta = not_fc.and(&to_live.or(&to_sink)?)?.or(&from_sink)?;
        accepting = accepting.and(&not_fc)?;
    }
    Ok((delta.and_not(&accepting)?, accepting))
}

/// The moves by which the stochastic game's adversary spends an intervention, for the
/// reachability of its arena (nodes `(x, q, k)`, the counter `k` in its own
/// meta-variable): Eq. 1's moves keep the counter, these take one off.
pub(crate) struct Spend {
    /// `(x, x')`: the MDP states an intervention or a forced failure leads to.
    pub mdp: Bdd,
    /// `(x, q, k, x', q', k')`: the arena's moves that spend an intervention.
    pub arena: Bdd,
    /// `k`: the counter's value at the initial node.
    pub start: Bdd,
    /// The arena's meta-variables: the product state's and the counter.
    pub metas: Vec<usize>,
}

/// Builds the reachable product of `m` with `dfa`; `q_init` is `delta(q0, L(s0))`.
pub(crate) fn build(
    m: &SymbolicMdp,
    dfa: &Conjuncts,
    q_init: u64,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<SymbolicProduct, SymbolicError> {
    Ok(build_with(m, dfa, q_init, None, ck, progress)?.0)
}

/// Builds the product of `m` with `dfa` over the product states of the stochastic game's
/// arena, and the arena's reachable nodes `(x, q, k)`: from the initial node, Eq. 1's moves
/// and the adversary's (`spend`). The product's rows are the product states of all nodes,
/// so each layer's rows are a restriction of its matrices.
pub(crate) fn build_arena(
    m: &SymbolicMdp,
    dfa: &Conjuncts,
    q_init: u64,
    spend: &Spend,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<(SymbolicProduct, Bdd), SymbolicError> {
    let (p, arena) = build_with(m, dfa, q_init, Some(spend), ck, progress)?;
    Ok((p, arena.expect("an arena with spend")))
}

fn build_with(
    m: &SymbolicMdp,
    dfa: &Conjuncts,
    q_init: u64,
    spend: Option<&Spend>,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<(SymbolicProduct, Option<Bdd>), SymbolicError> {
    let dd = &m.dd;
    let bm = &dd.bm;
    let lay = &m.layout;
    let e = |r: Result<Bdd, DdError>, ck: &Checkpoint| r.map_err(|e| ck.dd(e));
    // MDP reachability.
    ck.phase("reach", progress);
    let mdp_rel = Transitions::of_mdp(
        bm,
        lay,
        (&m.robot01, &m.human01, &m.enabled),
        m.trans.as_ref(),
        m.relation == super::settings::Relation::Split,
    )
    .map_err(|x| ck.dd(x))?;
    let spend_mdp = match spend {
        Some(sp) => Some(
            image(
                dd,
                &sp.mdp,
                &lay.vars(&lay.state, Copy::Cur),
                lay.next_to_cur(&lay.state),
            )
            .map_err(|x| ck.dd(x))?,
        ),
        None => None,
    };
    let reach_mdp = reachable(
        &m.initial,
        &|s| match &spend_mdp {
            Some(adv) => mdp_rel.post(s)?.or(&adv(s)?),
            None => mdp_rel.post(s),
        },
        ck,
        progress,
    )?;
    // The DFA, reading the label of the next state.
    ck.phase("product", progress);
    let (delta, accepting) = dfa_relation(m, dfa).map_err(|x| ck.dd(x))?;
    let choices = e(
        m.enabled
            .and(&reach_mdp)
            .and_then(|c| c.and_not(&accepting)),
        ck,
    )?;
    let rel = mdp_rel
        .with_dfa(bm, lay, &delta, &choices)
        .map_err(|x| ck.dd(x))?;
    drop(mdp_rel);
    ck.check()?;
    let initial = e(
        m.initial
            .and(&e(lay.cube(bm, lay.dfa, Copy::Cur, q_init), ck)?),
        ck,
    )?;
    let (reach, arena) = match spend {
        None => (reachable(&initial, &|s| rel.post(s), ck, progress)?, None),
        Some(sp) => {
            // Eq. 1's relation leaves the counter's variables alone, so its image keeps
            // the counter; the adversary's moves take one off.
            ck.phase("arena", progress);
            let adv = image(
                dd,
                &sp.arena,
                &lay.vars(&sp.metas, Copy::Cur),
                lay.next_to_cur(&sp.metas),
            )
            .map_err(|x| ck.dd(x))?;
            let from = e(initial.and(&sp.start), ck)?;
            let arena = reachable(&from, &|s| rel.post(s)?.or(&adv(s)?), ck, progress)?;
            let counter: Vec<usize> = sp
                .metas
                .iter()
                .copied()
                .filter(|x| !lay.product_state().contains(x))
                .collect();
            let cube = e(bm.cube(&lay.vars(&counter, Copy::Cur)), ck)?;
            (e(arena.exists(&cube), ck)?, Some(arena))
        }
    };
    let rel = rel.restrict_rows(&reach).map_err(|x| ck.dd(x))?;
    let enabled = rel.choices().clone();
    let target = e(reach.and(&accepting), ck)?;
    let mut p = SymbolicProduct {
        trans: None,
        delta,
        matrices: std::sync::OnceLock::new(),
        rel,
        enabled,
        reach_mdp,
        reach,
        initial,
        target,
        accepting,
    };
    if let Some(t) = &m.trans {
        // The first pipeline: the whole transition ADD and the matrices at once.
        let rows = p.rows01(&dd.am).map_err(|x| ck.dd(x))?;
        p.trans = Some(on_rows(t, &rows).map_err(|x| ck.dd(x))?);
        p.matrices(m).map_err(|x| ck.dd(x))?;
    }
    ck.check()?;
    Ok((p, arena))
}

/// `f(.., x, x', ..)` on the product's rows with their DFA step, `rows` as
/// [`SymbolicProduct::rows01`] made them: `f [reach(x, q)] [delta(q, x', q')]`, in that
/// order. The rows as one diagram, `reach and delta`, are far larger than either
/// (temporal4 under `object`: 195,384 nodes against 7,526 and 416), and the robot's matrix
/// took 0.40 s through them against 0.23 s through the two.
fn on_rows(f: &Add, (reach, delta): &(Add, Add)) -> Result<Add, DdError> {
    f.times(reach)?.times(delta)
}

impl SymbolicProduct {
    /// The solvers' matrices: Eq. 1's ADDs restricted to the rows (made on the first call).
    ///
    /// # Errors
    /// [`DdError`] when a manager is full or the deadline passes.
    pub(crate) fn matrices(&self, m: &SymbolicMdp) -> Result<&Matrices, DdError> {
        if let Some(x) = self.matrices.get() {
            return Ok(x);
        }
        let eq1 = m.eq1_within(&self.reach_mdp)?;
        let am = &m.dd.am;
        let rows = self.rows01(am)?;
        let x = Matrices {
            robot: on_rows(&eq1.robot, &rows)?,
            human: on_rows(&eq1.human, &rows)?,
            enabled01: am.from_bdd(&self.enabled)?,
        };
        Ok(self.matrices.get_or_init(|| x))
    }

    /// The product's rows and their DFA step as 0/1 ADDs, `[reach(x, q)]` and `[delta(q,
    /// x', q')]`, for [`on_rows`].
    fn rows01(&self, am: &crate::dd::AddManager) -> Result<(Add, Add), DdError> {
        Ok((am.from_bdd(&self.reach)?, am.from_bdd(&self.delta)?))
    }

    /// Node counts of the transition relation as stored: the transition ADD under
    /// `--relation monolithic`, else the relation's pieces.
    pub(crate) fn relation_nodes(&self) -> usize {
        self.trans
            .as_ref()
            .map_or_else(|| self.rel.node_count(), Add::node_count)
    }
}
