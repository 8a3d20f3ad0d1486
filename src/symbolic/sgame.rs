//! The stochastic game on decision diagrams: the twin of `explicit::sgame` (a
//! probabilistic human who may turn adversarial up to K times; the robot maximises and
//! the adversary minimises the probability of reaching a target, `Pmaxmin_K`).
//!
//! The arena's nodes `(x, q, k)` carry the interventions left in the counter's own
//! meta-variable, as in the reactive game ([`super::game`]). Reachability and the
//! qualitative precomputation run on BDDs over the whole arena: Eq. 1's moves keep the
//! counter (its relation leaves the counter's variables alone), the adversary's take one
//! off. The game's `prob0` is the complement of the robot's positive attractor of the
//! targets and its `prob1` the greatest fixpoint of the attractor inside itself, both
//! least fixpoints of BDD pre-images ([`qualitative`]).
//!
//! The numeric part is the numeric core's ([`numeric::layered`], the code the explicit
//! engine runs): each layer `k` is numbered by an ODD over the product states of its
//! nodes, its rows read from the product's matrices (Eq. 1's ADDs) and its adversary's
//! options from the intervention and failure relations, as for the sparse solver of the
//! MDP ([`super::sparse`]); layer 0 is solved by the MDP's sound solver and each higher
//! layer by bounded value iteration for simple stochastic games.

use super::model::SymbolicMdp;
use super::product::{dfa_relation, Spend, SymbolicProduct};
use super::settings::Solver;
use super::{Checkpoint, SymbolicConfig, SymbolicError};
use crate::dd::{Bdd, DdError, Dim, Odd};
use crate::dfa::{Conjuncts, Dfa};
use crate::domain::{Domain, State};
use crate::encoding::Copy;
use crate::explicit::game::GameConfig;
use crate::limits::Limits;
use crate::metrics::{PhaseTimes, Stopwatch};
use crate::numeric::layered::{self, Layer, Layered};
use crate::numeric::SolveConfig;
use crate::numeric::{Class, Sparse};
use crate::progress::Progress;
use crate::scenario::Scenario;

/// The solved game.
pub struct SymbolicStochasticGame {
    /// The model (its layout has the counter).
    pub mdp: SymbolicMdp,
    /// The product over the product states of all nodes.
    pub product: SymbolicProduct,
    /// The reachable nodes `(x, q, k)`.
    pub arena: Bdd,
    /// Nodes of value 0 (the game's `prob0`).
    pub zero: Bdd,
    /// Nodes of value 1, targets included (the game's `prob1`).
    pub one: Bdd,
    /// The layers as the numeric core solved them, `k = 0` first.
    pub layers: Vec<Layer>,
    /// Their solution.
    pub layered: Layered,
    /// The action value of every choice of every layer.
    actions: Vec<Vec<u32>>,
    /// The interventions (the first options of each choice) of every node of every layer.
    interventions: Vec<Vec<u32>>,
    /// The numbering of every layer's product states.
    odds: Vec<Odd>,
    /// The initial node's number in the top layer.
    pub initial: usize,
    /// The solver that ran: sparse (stored rows) or hybrid (streamed).
    pub solver: Solver,
    /// Reachable nodes.
    pub nodes: u128,
    /// Reachable MDP states (of all nodes).
    pub mdp_states: u128,
    /// Attractor layers of the qualitative precomputation, over all its rounds.
    pub attractor_steps: u64,
    /// Largest number of live nodes seen.
    pub peak_nodes: usize,
    /// Time per phase.
    pub times: PhaseTimes,
}

/// Builds the arena on decision diagrams and solves the game.
///
/// # Errors
/// [`SymbolicError`] as for [`super::solve`].
pub fn solve_stochastic_game(
    sc: &Scenario,
    dfa: &Dfa,
    cfg: &SymbolicConfig,
    game: GameConfig,
    scfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<SymbolicStochasticGame, SymbolicError> {
    if cfg.solver == Solver::Add {
        return Err(SymbolicError::Unsupported(
            "--solver add with --human stochastic-adversarial: the game's layers are solved by the sparse solver (decision diagrams up to the ODD numbering, then the numeric core) or the hybrid one (streamed); use --solver sparse, hybrid or auto".into(),
        ));
    }
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let mut clock = Stopwatch::start();
    let mut times = PhaseTimes::default();
    let k_max = u64::from(game.max_interventions);
    // The games run the enumerated DFA (one part).
    let parts = Conjuncts::single(dfa.clone());
    let (m, mut ck) = super::build_model(sc, &parts, cfg, Some(k_max + 1), limits, progress)?;
    let moves = m.game().map_err(|x| SymbolicError::from_dd("build", x))?;
    times.build = clock.lap();
    ck.phase("arena", progress);
    let e = |x: DdError| SymbolicError::from_dd("arena", x);
    let lay = &m.layout;
    let bm = &m.dd.bm;
    let c = lay.counter.expect("the game layout has a counter");
    let (delta, accepting) = dfa_relation(&m, &parts).map_err(e)?;
    let dec = super::game::decrement(bm, lay, k_max).map_err(e)?;
    let act = bm.cube(&lay.vars(&[lay.action], Copy::Cur)).map_err(e)?;
    // The adversary's moves over product states: a legal human action, and with
    // adversarial failures the failure of the robot's action.
    let inter = moves.human.and(&delta).map_err(e)?;
    let fail = if game.adversarial_failures {
        moves.fail.and(&delta).map_err(e)?
    } else {
        bm.f()
    };
    let mut metas = lay.product_state();
    metas.push(c);
    let spend = Spend {
        mdp: if game.adversarial_failures {
            moves
                .human
                .or(&moves.fail.exists(&act).map_err(e)?)
                .map_err(e)?
        } else {
            moves.human.clone()
        },
        arena: inter
            .or(&fail.exists(&act).map_err(e)?)
            .and_then(|x| x.and(&dec))
            .map_err(e)?,
        start: lay.cube(bm, c, Copy::Cur, k_max).map_err(e)?,
        metas: metas.clone(),
    };
    let q_init = dfa.step(dfa.initial, d.label_bits(&d.initial, atoms));
    let (p, arena) =
        super::product::build_arena(&m, &parts, q_init as u64, &spend, &mut ck, progress)?;
    drop(spend);
    times.product = clock.lap();
    // The qualitative precomputation on the whole arena.
    ck.phase("precompute", progress);
    let e = |x: DdError| SymbolicError::from_dd("precompute", x);
    let targets = arena.and(&accepting).map_err(e)?;
    let moves = Moves {
        inter: inter.and(&dec).map_err(e)?,
        fail: fail.and(&dec).map_err(e)?,
        next: bm.cube(&lay.vars(&metas, Copy::Next)).map_err(e)?,
        to_next: lay.cur_to_next(&metas),
        act: act.clone(),
    };
    let (zero, one, sure, attractor_steps) =
        qualitative(&p, &arena, &targets, &moves, &mut ck, progress)?;
    drop(moves);
    times.precompute = clock.lap();
    // The layers, numbered by ODDs.
    ck.phase("solve (numbering)", progress);
    let e = |x: DdError| SymbolicError::from_dd("solve (numbering)", x);
    let ccube = bm.cube(&lay.vars(&[c], Copy::Cur)).map_err(e)?;
    let in_layer = |set: &Bdd, k: u64| -> Result<Bdd, DdError> {
        set.and(&lay.cube(bm, c, Copy::Cur, k)?)?.exists(&ccube)
    };
    let mut layers = Vec::new();
    let mut actions = Vec::new();
    let mut interventions = Vec::new();
    let mut odds: Vec<Odd> = Vec::new();
    let mut below: Option<(Bdd, Odd)> = None;
    // `--solver hybrid`: each layer streamed and solved as it is read (the layer below's
    // bounds are its caps), each with its share of the precision as in `layered::solve`.
    let streamed = match cfg.solver {
        Solver::Hybrid => true,
        // As for the MDP: the streamed solver once the stored rows of all layers would
        // pass the sparse solver's memory budget.
        Solver::Auto => {
            let mx = p.matrices(&m).map_err(e)?;
            let per_layer = super::sparse::memory_estimate(
                super::sparse::entry_counts(mx, lay, &m.dd.am, &p.reach).map_err(e)?,
            );
            per_layer.saturating_mul(k_max + 1) > super::SPARSE_BUDGET_BYTES
        }
        _ => false,
    };
    let mut streamed_sol = Layered::default();
    let mut inherited: f64 = 0.0;
    let lcfg = SolveConfig {
        sound: true,
        horizon: None,
        epsilon: scfg.epsilon / (k_max + 1) as f64,
        ..scfg.clone()
    };
    let ps = lay.product_state();
    let (to_next, next_vars) = (lay.cur_to_next(&ps), lay.vars(&ps, Copy::Next));
    // The layer below's nodes, and whether the streamed layers copy the one below (see
    // `layered::Layered::saturated_at`: layers over the same nodes as a saturated one).
    let mut prev_nodes: Option<Bdd> = None;
    let mut copying = false;
    for k in 0..=k_max {
        let r = in_layer(&arena, k).map_err(e)?;
        let r_next = r.relabel(&to_next).map_err(e)?;
        let odd_next = Odd::new(&r_next, &next_vars).map_err(e)?;
        let same_as_below = prev_nodes.as_ref() == Some(&r);
        copying &= same_as_below;
        if streamed && copying && k >= 2 {
            fn last<T: Clone>(v: &[T]) -> T {
                v.last().cloned().expect("a layer below")
            }
            layers.push(last(&layers));
            streamed_sol.layers.push(last(&streamed_sol.layers));
            actions.push(last(&actions));
            interventions.push(last(&interventions));
            odds.push(last(&odds));
            below = Some((r_next, odd_next));
            prev_nodes = Some(r);
            ck.check()?;
            continue;
        }
        let sets = LayerSets {
            nodes: r.clone(),
            zero: in_layer(&zero, k).map_err(e)?,
            one: in_layer(&one, k).map_err(e)?,
            target: r.and(&accepting).map_err(e)?,
            sure: in_layer(&sure, k).map_err(e)?,
        };
        let rel = Relations {
            inter: &inter,
            fail: &fail,
        };
        if streamed {
            let idx = LayerIndex::new(&m, &p, &r).map_err(e)?;
            let (inter_k, fail_k) = options(&m, &idx, &r, &rel, below.as_ref()).map_err(e)?;
            let st = solve_streamed(
                &m,
                &p,
                &sets,
                &idx,
                &odd_next,
                (&inter_k, &fail_k),
                streamed_sol.layers.last(),
                inherited,
                &lcfg,
                &mut ck,
                limits,
                progress,
            )?;
            inherited = inherited.max(st.residual);
            streamed_sol.iterations += st.iterations;
            streamed_sol.residual = streamed_sol.residual.max(st.residual);
            streamed_sol.end_components += st.end_components;
            // The strategy's layer: each node with its chosen choice only, what the
            // strategies' chain and the table read.
            let e = |x: DdError| SymbolicError::from_dd("policy", x);
            let mut l = layer_rows(
                &m,
                &p,
                &idx,
                &odd_next,
                (&inter_k, &fail_k),
                Some(&st.sol.choice),
            )
            .map_err(e)?;
            l.target = st.target;
            l.class = st.class;
            l.sure = vec![None; idx.len()];
            l.same_as_below = same_as_below;
            let mut sol = st.sol;
            if streamed_sol.saturated_at.is_none()
                && streamed_sol
                    .layers
                    .last()
                    .is_some_and(|b| layered::saturates(&l, b, &sol.lower, &sol.upper))
            {
                streamed_sol.saturated_at = Some(k as usize);
                copying = true;
            }
            let mut acts = Vec::new();
            let mut answer = Vec::new();
            for v in 0..idx.len() {
                if let Some(c) = sol.choice[v] {
                    sol.choice[v] = Some(l.rows.row_start[v] as u32);
                    acts.push(idx.choices[c as usize].1);
                    answer.push(sol.answer[c as usize]);
                }
            }
            sol.answer = answer;
            streamed_sol.layers.push(sol);
            layers.push(l);
            actions.push(acts);
            interventions.push(inter_k.iter().map(|x| x.len() as u32).collect());
            odds.push(idx.odd);
        } else {
            let (mut layer, odd, acts, inters) =
                read_layer(&m, &p, &sets, &odd_next, &rel, below.as_ref()).map_err(e)?;
            layer.same_as_below = same_as_below;
            layers.push(layer);
            actions.push(acts);
            interventions.push(inters);
            odds.push(odd);
        }
        below = Some((r_next, odd_next));
        prev_nodes = Some(r);
        ck.check()?;
    }
    drop(below);
    let layered = if streamed {
        streamed_sol
    } else {
        ck.phase("solve", progress);
        layered::solve(&layers, scfg, limits, progress)?
    };
    times.solve = clock.lap();
    let e = |x: DdError| SymbolicError::from_dd("solve", x);
    let init = p.initial.pick_path().unwrap_or_default();
    let top = odds.last().expect("K + 1 layers");
    let initial = top
        .index(&|v| init.iter().any(|&(x, b)| x == v && b))
        .expect("the initial node is in the top layer") as usize;
    let nodes = arena.count(&lay.vars(&metas, Copy::Cur)).map_err(e)?;
    let mdp_states = p
        .reach_mdp
        .count(&lay.vars(&lay.state, Copy::Cur))
        .map_err(e)?;
    ck.check()?;
    progress.finish();
    Ok(SymbolicStochasticGame {
        peak_nodes: ck.peak,
        mdp: m,
        product: p,
        arena,
        zero,
        one,
        layers,
        layered,
        actions,
        interventions,
        odds,
        initial,
        solver: if streamed {
            Solver::Hybrid
        } else {
            Solver::Sparse
        },
        nodes,
        mdp_states,
        attractor_steps,
        times,
    })
}

/// The adversary's moves over arena nodes `(x, q, k) -> (x', q', k - 1)`, and the cubes
/// and renaming of their pre-images.
struct Moves {
    /// `(x, q, k, x', q', k')`: a legal human action.
    inter: Bdd,
    /// `(a, x, q, k, x', q', k')`: the failure of `a` (empty without adversarial failures).
    fail: Bdd,
    next: Bdd,
    to_next: Vec<(u32, u32)>,
    act: Bdd,
}

/// The qualitative precomputation as game attractors (the BDD form of
/// `explicit::sgame::Arena::qualitative`): the nodes of value 0, the nodes of value 1
/// (targets included), the choices `(a, x, q, k)` by which the value-1 nodes joined the
/// attractor in the last round (an almost-sure winning strategy), and the attractor steps.
///
/// `Attr(Y)`, the robot's attractor of the targets inside `Y`: a node joins it by a choice
/// whose adversary options all lead into the attractor and whose Eq. 1 outcomes all stay in
/// `Y`, one of them in the attractor. With `Y` all nodes this is the positive attractor,
/// whose complement has value 0; the greatest fixpoint of `Y = Attr(Y)` is where the robot
/// wins almost surely.
fn qualitative(
    p: &SymbolicProduct,
    arena: &Bdd,
    targets: &Bdd,
    mv: &Moves,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<(Bdd, Bdd, Bdd, u64), SymbolicError> {
    let e = |x: DdError| SymbolicError::from_dd("precompute", x);
    let mut y = arena.clone();
    let mut zero = None;
    let mut steps = 0u64;
    loop {
        // Choices whose Eq. 1 outcomes all stay in `y` (the counter kept).
        let usable = p.rel.surely_in(&y).and_then(|u| u.and(&y)).map_err(e)?;
        let mut x = targets.and(&y).map_err(e)?;
        let mut sure = ck.bm.f();
        loop {
            let outside = x.not().and_then(|o| o.relabel(&mv.to_next)).map_err(e)?;
            let bad_node = mv.inter.and_exists(&outside, &mv.next).map_err(e)?;
            let bad_choice = mv.fail.and_exists(&outside, &mv.next).map_err(e)?;
            let good = usable
                .and(&p.rel.some_in(&x).map_err(e)?)
                .and_then(|g| g.and_not(&bad_choice))
                .and_then(|g| g.and_not(&bad_node))
                .and_then(|g| g.and_not(&x))
                .map_err(e)?;
            let new = good.exists(&mv.act).map_err(e)?;
            if new.is_false() {
                break;
            }
            sure = sure.or(&good).map_err(e)?;
            x = x.or(&new).map_err(e)?;
            steps += 1;
            progress.tick(steps, None);
            ck.check()?;
        }
        let zero = match &zero {
            Some(z) => z,
            None => zero.insert(arena.and_not(&x).map_err(e)?),
        };
        if x == y {
            return Ok((zero.clone(), x, sure, steps));
        }
        y = x;
    }
}

/// One layer's sets of product states (the counter projected out).
struct LayerSets {
    nodes: Bdd,
    zero: Bdd,
    one: Bdd,
    target: Bdd,
    /// `(a, x, q)`: the almost-sure choices.
    sure: Bdd,
}

/// The adversary's relations over product states: `(x, q, x', q')` and `(a, x, q, x', q')`.
struct Relations<'a> {
    inter: &'a Bdd,
    fail: &'a Bdd,
}

/// A layer's numbering: its product states by an ODD, its choices sorted by (state,
/// action value), and the 0/1 ADD of its states.
struct LayerIndex {
    odd: Odd,
    choices: Vec<(u32, u32)>,
    /// The position in `choices` of each choice in level order (the numbering of an ODD
    /// over the state and action variables, which the streamed solver's diagrams use).
    level_order: Vec<u32>,
    rows01: crate::dd::Add,
}

impl LayerIndex {
    fn new(m: &SymbolicMdp, p: &SymbolicProduct, nodes: &Bdd) -> Result<Self, DdError> {
        let lay = &m.layout;
        let odd = Odd::new(nodes, &lay.vars(&lay.product_state(), Copy::Cur))?;
        let rows01 = m.dd.am.from_bdd(nodes)?;
        let action_vars = lay.vars(&[lay.action], Copy::Cur);
        let mut listed: Vec<(u32, u32)> = Vec::new();
        p.matrices(m)?.enabled01.times(&rows01)?.for_each_entry(
            &[Dim::Numbered(&odd), Dim::Bits(&action_vars)],
            &mut |k, _| listed.push((k[0] as u32, k[1] as u32)),
        )?;
        let mut choices = listed.clone();
        choices.sort_unstable();
        let level_order = listed
            .iter()
            .map(|x| choices.binary_search(x).expect("listed above") as u32)
            .collect();
        Ok(LayerIndex {
            odd,
            choices,
            level_order,
            rows01,
        })
    }

    fn len(&self) -> usize {
        self.odd.len() as usize
    }

    fn index_of(&self, s: u64, a: u64) -> usize {
        self.choices
            .binary_search(&(s as u32, a as u32))
            .expect("every robot entry belongs to an enabled action")
    }

    /// Per node: whether it is in `set` (product states).
    fn flags(&self, set: &Bdd) -> Result<Vec<bool>, DdError> {
        let mut out = vec![false; self.len()];
        self.odd.ranges_of(set, &mut |start, len| {
            out[start as usize..(start + len) as usize].fill(true)
        })?;
        Ok(out)
    }

    /// Per choice: whether it is in `set` (`(a, x, q)`).
    fn choice_flags(
        &self,
        am: &crate::dd::AddManager,
        action_vars: &[u32],
        set: &Bdd,
    ) -> Result<Vec<bool>, DdError> {
        let mut out = vec![false; self.choices.len()];
        am.from_bdd(set)?.for_each_entry(
            &[Dim::Numbered(&self.odd), Dim::Bits(action_vars)],
            &mut |k, _| out[self.index_of(k[0], k[1])] = true,
        )?;
        Ok(out)
    }

    /// Per node: the first of its choices in `set` (`(a, x, q)`).
    fn first_in(
        &self,
        am: &crate::dd::AddManager,
        action_vars: &[u32],
        set: &Bdd,
    ) -> Result<Vec<Option<u32>>, DdError> {
        let mut out: Vec<Option<u32>> = vec![None; self.len()];
        for (c, inside) in self
            .choice_flags(am, action_vars, set)?
            .into_iter()
            .enumerate()
        {
            let slot = &mut out[self.choices[c].0 as usize];
            if inside && slot.is_none() {
                *slot = Some(c as u32);
            }
        }
        Ok(out)
    }
}

/// The adversary's options: the interventions of every node and the forced failure of
/// every choice, as nodes of the layer below.
type Options = (Vec<Vec<u32>>, Vec<Vec<u32>>);

/// The adversary's options into the layer below (`below`: its product states over next
/// variables and their numbering): the interventions of every node and the forced failure
/// of every choice.
fn options(
    m: &SymbolicMdp,
    idx: &LayerIndex,
    nodes: &Bdd,
    rel: &Relations<'_>,
    below: Option<&(Bdd, Odd)>,
) -> Result<Options, DdError> {
    let am = &m.dd.am;
    let action_vars = m.layout.vars(&[m.layout.action], Copy::Cur);
    let mut inter: Vec<Vec<u32>> = vec![Vec::new(); idx.len()];
    let mut fail: Vec<Vec<u32>> = vec![Vec::new(); idx.choices.len()];
    if let Some((below_next, below_odd)) = below {
        let into = |r: &Bdd| r.and(nodes)?.and(below_next);
        am.from_bdd(&into(rel.inter)?)?.for_each_entry(
            &[Dim::Numbered(&idx.odd), Dim::Numbered(below_odd)],
            &mut |k, _| inter[k[0] as usize].push(k[1] as u32),
        )?;
        am.from_bdd(&into(rel.fail)?)?.for_each_entry(
            &[
                Dim::Numbered(&idx.odd),
                Dim::Bits(&action_vars),
                Dim::Numbered(below_odd),
            ],
            &mut |k, _| fail[idx.index_of(k[0], k[1])].push(k[2] as u32),
        )?;
    }
    Ok((inter, fail))
}

/// The rows of a layer from the product's matrices (per choice the human's entries and
/// the robot's, merged by successor; `odd_next` numbers the layer's product states over
/// next variables) with the adversary's options (interventions, then the forced failure):
/// every choice, or with `keep` only each node's kept choice.
fn layer_rows(
    m: &SymbolicMdp,
    p: &SymbolicProduct,
    idx: &LayerIndex,
    odd_next: &Odd,
    (inter, fail): (&[Vec<u32>], &[Vec<u32>]),
    keep: Option<&[Option<u32>]>,
) -> Result<Layer, DdError> {
    let lay = &m.layout;
    let action_vars = lay.vars(&[lay.action], Copy::Cur);
    let mx = p.matrices(m)?;
    let n = idx.len();
    let kept = |s: usize, c: usize| keep.is_none_or(|k| k[s] == Some(c as u32));
    let mut shared: Vec<(u32, u32, f64)> = Vec::new();
    mx.human.times(&idx.rows01)?.for_each_entry(
        &[Dim::Numbered(&idx.odd), Dim::Numbered(odd_next)],
        &mut |k, v| shared.push((k[0] as u32, k[1] as u32, v)),
    )?;
    let mut own: Vec<(u32, u32, f64)> = Vec::new();
    mx.robot.times(&idx.rows01)?.for_each_entry(
        &[
            Dim::Numbered(&idx.odd),
            Dim::Bits(&action_vars),
            Dim::Numbered(odd_next),
        ],
        &mut |k, v| {
            let c = idx.index_of(k[0], k[1]);
            if kept(k[0] as usize, c) {
                own.push((c as u32, k[2] as u32, v));
            }
        },
    )?;
    shared.sort_unstable_by_key(|x| (x.0, x.1));
    own.sort_unstable_by_key(|x| (x.0, x.1));
    let mut l = Layer {
        rows: Sparse::new(),
        option_start: vec![0],
        ..Layer::default()
    };
    let choices = &idx.choices;
    let (mut si, mut oi, mut ci) = (0, 0, 0);
    for s in 0..n as u32 {
        let s_end = si + shared[si..].partition_point(|x| x.0 == s);
        while ci < choices.len() && choices[ci].0 == s {
            let o_end = oi + own[oi..].partition_point(|x| x.0 as usize == ci);
            if kept(s as usize, ci) {
                let (mut i, mut j) = (si, oi);
                while i < s_end || j < o_end {
                    let (ti, tj) = (
                        shared
                            .get(i)
                            .filter(|_| i < s_end)
                            .map_or(u32::MAX, |x| x.1),
                        own.get(j).filter(|_| j < o_end).map_or(u32::MAX, |x| x.1),
                    );
                    let t = ti.min(tj);
                    let mut pr = 0.0;
                    if ti == t {
                        pr += shared[i].2;
                        i += 1;
                    }
                    if tj == t {
                        pr += own[j].2;
                        j += 1;
                    }
                    l.rows.push_entry(t, pr);
                }
                l.rows.end_choice();
                l.options.extend(&inter[s as usize]);
                l.options.extend(&fail[ci]);
                l.option_start.push(l.options.len() as u32);
            }
            oi = o_end;
            ci += 1;
        }
        si = s_end;
        l.rows.end_state();
    }
    Ok(l)
}

/// A layer read for the numeric core (every choice), its numbering's choices' action
/// values and the interventions of each node.
type ReadLayer = (Layer, Odd, Vec<u32>, Vec<u32>);

/// Reads layer `sets` into the numeric core's form ([`layer_rows`] over a [`LayerIndex`],
/// with the qualitative classes and the almost-sure choices).
fn read_layer(
    m: &SymbolicMdp,
    p: &SymbolicProduct,
    sets: &LayerSets,
    odd_next: &Odd,
    rel: &Relations<'_>,
    below: Option<&(Bdd, Odd)>,
) -> Result<ReadLayer, DdError> {
    let am = &m.dd.am;
    let action_vars = m.layout.vars(&[m.layout.action], Copy::Cur);
    let idx = LayerIndex::new(m, p, &sets.nodes)?;
    let n = idx.len();
    let (inter, fail) = options(m, &idx, &sets.nodes, rel, below)?;
    let mut l = layer_rows(m, p, &idx, odd_next, (&inter, &fail), None)?;
    let (zero, one) = (idx.flags(&sets.zero)?, idx.flags(&sets.one)?);
    l.target = idx.flags(&sets.target)?;
    l.sure = idx.first_in(am, &action_vars, &sets.sure)?;
    l.class = Class::of_states(n, |i| one[i], |i| zero[i]);
    let acts = idx.choices.iter().map(|x| x.1).collect();
    let inters = inter.iter().map(|x| x.len() as u32).collect();
    Ok((l, idx.odd, acts, inters))
}

impl SymbolicStochasticGame {
    /// Bounds on `Pmaxmin_K` from the initial node.
    pub fn bounds(&self) -> (f64, f64) {
        let s = self.layered.layers.last().expect("K + 1 layers");
        (s.lower[self.initial], s.upper[self.initial])
    }

    /// The top layer (`k = K`) and the initial node's number in it.
    pub fn start(&self) -> (usize, usize) {
        (self.layers.len() - 1, self.initial)
    }

    /// The product state `(s, q)` of node `v` of layer `k`.
    pub fn node(&self, d: &Domain, k: usize, v: usize) -> (State, usize) {
        let asg = self.odds[k]
            .assignment(v as u64)
            .expect("a node of the layer");
        let value_of = |x: u32| asg.iter().any(|&(y, b)| y == x && b);
        let lay = &self.mdp.layout;
        (
            super::decode_state(&self.mdp, d, &value_of),
            lay.decode(lay.dfa, Copy::Cur, &value_of) as usize,
        )
    }

    /// The name of the robot action of choice `c` of layer `k`.
    pub fn action_name(&self, d: &Domain, k: usize, c: usize) -> String {
        self.mdp.actions[self.actions[k][c] as usize].name(d, self.mdp.classes.as_ref())
    }

    /// The adversary's answer to choice `c` of node `v` of layer `k` in policy files:
    /// `pass`, the human action it takes, or `fail`.
    pub fn answer_name(
        &self,
        d: &Domain,
        dfa: &Dfa,
        atoms: &[crate::domain::DomainAtom],
        k: usize,
        v: usize,
        c: usize,
    ) -> String {
        let Some(j) = self.layered.layers[k].answer[c] else {
            return "pass".into();
        };
        if j >= self.interventions[k][v] {
            return "fail".into();
        }
        // The human action whose effect is the option's node (decoded, then encoded
        // again to compare codes, so quotient encodings compare classes).
        let t = self.layers[k].options_of(c)[j as usize] as u64;
        let (s, q) = self.node(d, k, v);
        let lay = &self.mdp.layout;
        let number = |x: &State| {
            self.mdp
                .integer_states
                .iter()
                .position(|y| y == x)
                .map(|i| i as u64)
        };
        d.human_actions(&s)
            .into_iter()
            .map(|(h, _)| h)
            .find(|&h| {
                let x = d.human_effect(&s, h);
                let qx = dfa.step(q, d.label_bits(&x, atoms)) as u64;
                let Some(vals) = self.mdp.state_values(d, &x, || number(&x)) else {
                    return false;
                };
                let mut asg = Vec::new();
                for (i, &mm) in lay.state.iter().enumerate() {
                    asg.extend(lay.assignment(mm, Copy::Cur, vals[i]));
                }
                asg.extend(lay.assignment(lay.dfa, Copy::Cur, qx));
                self.odds[k - 1].index(&|y| asg.iter().any(|&(z, b)| z == y && b)) == Some(t)
            })
            .map_or_else(|| "intervene".into(), |h| d.show_human_action(h))
    }
}

/// The streamed form of a layer (`--solver hybrid`, the architecture of the MDP's hybrid
/// solver, [`super::hybrid`]): the undecided nodes' rows of the product's matrices as
/// hybrid decision diagrams per part (cut by distance from the exits), walked once per
/// sweep, with the end components of the adversary's current answers found on BDDs.
struct Streamed<'a> {
    human: Vec<crate::dd::Hdd>,
    robot: Vec<crate::dd::Hdd>,
    idx: &'a LayerIndex,
    choice_odd: Odd,
    mec: std::sync::Mutex<MecInputs<'a>>,
}

/// What the end components of a streamed layer are computed from.
struct MecInputs<'a> {
    m: &'a SymbolicMdp,
    p: &'a SymbolicProduct,
    sp: &'a super::precompute::Spaces,
    maybe: Bdd,
    ck: Checkpoint,
}

impl crate::numeric::stream::Stream for Streamed<'_> {
    type Error = SymbolicError;
    fn shared<F: FnMut(u32, u32, f64)>(&self, b: usize, mut f: F) -> Result<(), SymbolicError> {
        self.human[b].for_each(&mut f);
        Ok(())
    }
    fn own<F: FnMut(u32, u32, f64)>(&self, b: usize, mut f: F) -> Result<(), SymbolicError> {
        let order = &self.idx.level_order;
        self.robot[b].for_each(&mut |c, t, p| f(order[c as usize], t, p));
        Ok(())
    }
}

impl crate::numeric::stream::GameStream for Streamed<'_> {
    fn end_components(
        &self,
        goes_on: &[bool],
    ) -> Result<Vec<crate::numeric::stream::Deflate>, SymbolicError> {
        let mut mi = self
            .mec
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let MecInputs {
            m,
            p,
            sp,
            maybe,
            ck,
        } = &mut *mi;
        let e = |x| SymbolicError::from_dd("solve (end components)", x);
        let am = &m.dd.am;
        let vals: Vec<f64> = self
            .idx
            .level_order
            .iter()
            .map(|&c| f64::from(u8::from(goes_on[c as usize])))
            .collect();
        let allowed = am
            .from_odd(&self.choice_odd, &vals)
            .and_then(|a| a.to_bdd(&m.dd.bm, |v| v > 0.5))
            .map_err(e)?;
        let lay = &m.layout;
        let mecs = super::sound::maximal_end_components_among(
            p,
            sp,
            lay,
            &m.dd.bm,
            std::slice::from_ref(maybe),
            Some(&allowed),
            ck,
        )?;
        let order = &self.idx.level_order;
        let mut out = Vec::with_capacity(mecs.len());
        for mec in mecs {
            let states = self.idx.odd.members(&mec.states).map_err(e)?;
            let exits = self.choice_odd.members(&mec.exits).map_err(e)?;
            let exits = exits.iter().map(|&c| order[c as usize]).collect();
            out.push(crate::numeric::stream::Deflate { states, exits });
        }
        Ok(out)
    }
}

/// What the streamed solution of a layer gives: its bounds and strategies over the layer's
/// numbering (every node, choices in the index's order), the sweeps, the gap and the end
/// components of the last deflation.
struct StreamedLayer {
    sol: layered::LayerSolution,
    /// The layer's qualitative classes and targets, per node.
    class: Vec<Class>,
    target: Vec<bool>,
    iterations: u64,
    residual: f64,
    end_components: usize,
}

/// Solves layer `sets` by streaming (module doc of [`Streamed`]): bounded value iteration
/// over the hybrid diagrams with the adversary's caps from the layer below (`below`: its
/// bounds over its numbering), then the robot's strategy, greedy with progress for the
/// lower bounds as [`crate::numeric::game::greedy`] picks it (the choices within `tol` of
/// a node's best; the progress found on BDDs as a positive attractor through them), and
/// the adversary's answers, as [`layered::solve`] picks them.
#[allow(clippy::too_many_arguments)]
fn solve_streamed(
    m: &SymbolicMdp,
    p: &SymbolicProduct,
    sets: &LayerSets,
    idx: &LayerIndex,
    odd_next: &Odd,
    (inter, fail): (&[Vec<u32>], &[Vec<u32>]),
    below: Option<&layered::LayerSolution>,
    inherited: f64,
    scfg: &SolveConfig,
    ck: &mut Checkpoint,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<StreamedLayer, SymbolicError> {
    use crate::numeric::game::Caps;
    use crate::numeric::stream::{self, Shape};
    let e = |x| SymbolicError::from_dd("solve (hybrid diagrams)", x);
    let lay = &m.layout;
    let (am, bm) = (&m.dd.am, &m.dd.bm);
    let action_vars = lay.vars(&[lay.action], Copy::Cur);
    let n = idx.len();
    let k = idx.choices.len();
    let (zero, one) = (
        idx.flags(&sets.zero).map_err(e)?,
        idx.flags(&sets.one).map_err(e)?,
    );
    let target = idx.flags(&sets.target).map_err(e)?;
    let class = Class::of_states(n, |i| one[i], |i| zero[i]);
    let sure = idx.first_in(am, &action_vars, &sets.sure).map_err(e)?;
    let maybe = sets
        .nodes
        .and_not(&sets.zero)
        .and_then(|x| x.and_not(&sets.one))
        .map_err(e)?;
    // The diagrams of the undecided rows, per part.
    let mut cv = lay.vars(&lay.product_state(), Copy::Cur);
    cv.extend(&action_vars);
    let choice_odd = Odd::new(&p.enabled.and(&sets.nodes).map_err(e)?, &cv).map_err(e)?;
    if choice_odd.len() as usize != k {
        return Err(e(DdError::Support));
    }
    let mx = p.matrices(m).map_err(e)?;
    let parts_bdd = if maybe.is_false() {
        Vec::new()
    } else {
        super::hybrid::layers(p, &maybe).map_err(e)?
    };
    let (mut human, mut robot, mut parts) = (Vec::new(), Vec::new(), Vec::new());
    for part in &parts_bdd {
        parts.push(idx.odd.members(part).map_err(e)?);
        let rows = am.from_bdd(part).map_err(e)?;
        human.push(
            mx.human
                .times(&rows)
                .and_then(|h| h.to_hdd(&idx.odd, odd_next))
                .map_err(e)?,
        );
        robot.push(
            mx.robot
                .times(&rows)
                .and_then(|r| r.to_hdd(&choice_odd, odd_next))
                .map_err(e)?,
        );
        ck.check()?;
    }
    let shape = Shape {
        owner: idx.choices.iter().map(|x| x.0).collect(),
        sh_const: vec![0.0; n],
        own_const: vec![0.0; k],
        blocks: std::iter::once(0..parts.len()).collect(),
        parts,
        end_components: Vec::new(),
    };
    let sp = super::precompute::Spaces::new(bm, lay).map_err(e)?;
    let trav = Streamed {
        human,
        robot,
        idx,
        choice_odd,
        mec: std::sync::Mutex::new(MecInputs {
            m,
            p,
            sp: &sp,
            maybe: maybe.clone(),
            ck: Checkpoint::side("solve (end components)", &m.dd, limits.clone()),
        }),
    };
    // The caps: the cheapest option's bounds in the layer below.
    let mut caps = Caps::none(k);
    let (mut lo_opt, mut arg_opt) = (vec![f64::INFINITY; k], vec![None; k]);
    if let Some(b) = below {
        for (c, &(s, _)) in idx.choices.iter().enumerate() {
            for (i, &t) in inter[s as usize].iter().chain(&fail[c]).enumerate() {
                let t = t as usize;
                caps.lo[c] = caps.lo[c].min(b.lower[t]);
                caps.hi[c] = caps.hi[c].min(b.upper[t]);
                if b.lower[t] < lo_opt[c] {
                    lo_opt[c] = b.lower[t];
                    arg_opt[c] = Some(i as u32);
                }
            }
        }
    }
    let start: Vec<[f64; 2]> = (0..n)
        .map(|v| if one[v] { [1.0, 1.0] } else { [0.0, 0.0] })
        .collect();
    ck.phase("solve", progress);
    let (lower, upper, sol) = match below {
        Some(_) => {
            let sol = stream::solve_game(
                &trav, &shape, &caps, &start, inherited, scfg, limits, progress,
            )?;
            (
                sol.lower.clone(),
                sol.upper.clone().expect("sound bounds"),
                sol,
            )
        }
        None => {
            // Layer 0 is the MDP: the MDP's hybrid solver (topological blocks, its maximal
            // end components deflated from both sides), so `Pmaxmin_0 = Pmax` as the sparse
            // path has it; its vectors over the undecided states, back to the layer's.
            let outside = p
                .reach
                .and_not(&sets.nodes)
                .and_then(|x| x.or(&sets.zero))
                .map_err(e)?;
            let inp = super::Inputs {
                p,
                mdp: m,
                lay,
                dd: &m.dd,
                zero: &outside,
                one: &sets.one,
                initial: &p.initial,
                cfg: scfg,
                limits,
                progress,
                counted: None,
            };
            let out = super::hybrid::solve(&inp, ck)?;
            let hi = out.solution.upper.clone().expect("sound bounds");
            let (mut lower, mut upper): (Vec<f64>, Vec<f64>) =
                start.iter().map(|x| (x[0], x[1])).unzip();
            let rank: Vec<f64> = (0..out.odd.len()).map(|i| i as f64 + 1.0).collect();
            am.from_odd(&out.odd, &rank)
                .and_then(|a| {
                    a.for_each_entry(&[Dim::Numbered(&idx.odd)], &mut |kk, r| {
                        let (v, j) = (kk[0] as usize, r as usize - 1);
                        (lower[v], upper[v]) = (out.solution.lower[j], hi[j]);
                    })
                })
                .map_err(e)?;
            (lower, upper, out.solution)
        }
    };
    // The robot's strategy, greedy with progress for the lower bounds.
    ck.phase("policy", progress);
    let tol = scfg.epsilon.max(1e-12);
    let capped = stream::choice_values(&trav, &shape, Some(&caps), &lower)?;
    let cont = stream::choice_values(&trav, &shape, None, &lower)?;
    let mut best = vec![f64::NEG_INFINITY; n];
    let mut best_c: Vec<Option<u32>> = vec![None; n];
    for (c, &(s, _)) in idx.choices.iter().enumerate() {
        if capped[c] > best[s as usize] {
            best[s as usize] = capped[c];
            best_c[s as usize] = Some(c as u32);
        }
    }
    let into_one = p
        .rel
        .some_in(&sets.one)
        .and_then(|x| x.and(&maybe))
        .map_err(e)?;
    let to_one = idx.choice_flags(am, &action_vars, &into_one).map_err(e)?;
    let mut choice: Vec<Option<u32>> = vec![None; n];
    let mut near = vec![0.0f64; k];
    for (c, &(s, _)) in idx.choices.iter().enumerate() {
        let s = s as usize;
        if best_c[s].is_some() && capped[c] >= best[s] - tol {
            near[c] = 1.0;
            if choice[s].is_none() && (caps.lo[c] < cont[c] || to_one[c]) {
                choice[s] = Some(c as u32);
            }
        }
    }
    for v in 0..n {
        if best_c[v].is_some() && best[v] <= tol {
            choice[v] = best_c[v];
        }
    }
    // Backwards through the near choices from the nodes already ranked.
    let level_vals: Vec<f64> = idx.level_order.iter().map(|&c| near[c as usize]).collect();
    let near_bdd = am
        .from_odd(&trav.choice_odd, &level_vals)
        .and_then(|a| a.to_bdd(bm, |v| v > 0.5))
        .map_err(e)?;
    let ranked: Vec<f64> = (0..n)
        .map(|v| f64::from(u8::from(choice[v].is_some())))
        .collect();
    let ranked_bdd = am
        .from_odd(&idx.odd, &ranked)
        .and_then(|a| a.to_bdd(bm, |v| v > 0.5))
        .map_err(e)?;
    let (_, entering) = super::precompute::positive_attractor(
        p,
        &sp,
        &ranked_bdd,
        &near_bdd,
        "policy",
        ck,
        progress,
    )?;
    let entered = idx.first_in(am, &action_vars, &entering).map_err(e)?;
    for v in 0..n {
        if target[v] {
            choice[v] = None;
        } else if one[v] {
            choice[v] = sure[v].or(choice[v]);
        } else if zero[v] {
            // Any choice: the node's first.
            let c = idx.choices.partition_point(|x| (x.0 as usize) < v);
            choice[v] = (c < k && idx.choices[c].0 as usize == v).then_some(c as u32);
        } else if choice[v].is_none() {
            choice[v] = entered[v].or(best_c[v]);
        }
    }
    if below.is_none() {
        improve_streamed(
            m,
            p,
            idx,
            odd_next,
            (inter, fail),
            &class,
            (&trav, &shape),
            &mut choice,
            limits,
        )?;
    }
    // The adversary's answers: its cheapest option where that is worth less than
    // letting Eq. 1 happen; at value-0 nodes wherever Eq. 1 may leave the value-0 nodes
    // (an option into value 0 exists there, or the node would be in the attractor).
    let mut answer = vec![None; k];
    if below.is_some() {
        for c in 0..k {
            if cont[c] != f64::NEG_INFINITY && lo_opt[c] < cont[c] {
                answer[c] = arg_opt[c];
            }
        }
        let stays = p.rel.surely_in(&sets.zero).map_err(e)?;
        let stay = idx.choice_flags(am, &action_vars, &stays).map_err(e)?;
        for (c, &(s, _)) in idx.choices.iter().enumerate() {
            if zero[s as usize] && !stay[c] {
                answer[c] = arg_opt[c];
            }
        }
    }
    Ok(StreamedLayer {
        sol: layered::LayerSolution {
            lower,
            upper,
            choice,
            answer,
        },
        class,
        target,
        iterations: sol.iterations,
        residual: sol.residual,
        end_components: sol.end_components,
    })
}

/// Policy iteration on a streamed MDP layer (layer 0), as [`crate::numeric::policy::improve`]
/// does on a stored system for the sparse path: the chain of the current choices (its rows
/// read for the chosen choices only) evaluated exactly by state elimination, every
/// undecided node switched to a choice strictly better under those values (one walk of the
/// diagrams), at most 32 rounds of at most [`crate::numeric::sound::PI_MAX_STATES`] states;
/// the greedy choices stay where elimination fills in past its bound.
#[allow(clippy::too_many_arguments)]
fn improve_streamed(
    m: &SymbolicMdp,
    p: &SymbolicProduct,
    idx: &LayerIndex,
    odd_next: &Odd,
    options: (&[Vec<u32>], &[Vec<u32>]),
    class: &[Class],
    (trav, shape): (&Streamed<'_>, &crate::numeric::stream::Shape),
    choice: &mut [Option<u32>],
    limits: &Limits,
) -> Result<(), SymbolicError> {
    let e = |x| SymbolicError::from_dd("policy", x);
    let n = idx.len();
    let maybe = class
        .iter()
        .filter(|c| matches!(c, Class::Maybe(_)))
        .count();
    if maybe == 0 || maybe > crate::numeric::sound::PI_MAX_STATES {
        return Ok(());
    }
    let range = |v: usize| {
        let a = idx.choices.partition_point(|x| (x.0 as usize) < v);
        let b = idx.choices.partition_point(|x| (x.0 as usize) <= v);
        a..b
    };
    for _ in 0..32 {
        let l = layer_rows(m, p, idx, odd_next, options, Some(choice)).map_err(e)?;
        let sys = crate::numeric::System::from_rows(&l.rows, class);
        let local: Vec<usize> = (0..sys.num_states())
            .map(|j| sys.choices(j).start)
            .collect();
        let max_entries = 2 * sys.num_entries() + (1 << 18);
        let Some(vals) =
            crate::numeric::policy::evaluate(&sys, &local, max_entries, &limits.stop())
        else {
            return Ok(());
        };
        let x: Vec<f64> = class
            .iter()
            .map(|c| match c {
                Class::One => 1.0,
                Class::Zero => 0.0,
                Class::Maybe(j) => vals[*j as usize],
            })
            .collect();
        let cv = crate::numeric::stream::choice_values(trav, shape, None, &x)?;
        let mut changed = false;
        for v in 0..n {
            let (Class::Maybe(_), Some(cur)) = (class[v], choice[v]) else {
                continue;
            };
            let mut best = cv[cur as usize];
            for c in range(v) {
                if cv[c] > best + 1e-12 {
                    best = cv[c];
                    choice[v] = Some(c as u32);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Ok(())
}
