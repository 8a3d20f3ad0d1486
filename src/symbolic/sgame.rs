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
use super::{Checkpoint, SymbolicConfig, SymbolicError};
use crate::config::{Limits, SolveConfig, Solver};
use crate::dd::{Bdd, DdError, Dim, Odd};
use crate::dfa::Dfa;
use crate::domain::{Domain, State};
use crate::encoding::Copy;
use crate::explicit::game::GameConfig;
use crate::metrics::{PhaseTimes, Stopwatch};
use crate::numeric::layered::{self, Layer, Layered};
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
    if let s @ (Solver::Add | Solver::Hybrid) = scfg.solver {
        return Err(SymbolicError::Unsupported(format!(
            "--solver {} with --human stochastic-adversarial: the game's layers are solved by the sparse solver (decision diagrams up to the ODD numbering, then the numeric core); use --solver sparse or auto",
            s.name()
        )));
    }
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let mut clock = Stopwatch::start();
    let mut times = PhaseTimes::default();
    let k_max = u64::from(game.max_interventions);
    let (m, mut ck) = super::build_model(sc, dfa, cfg, Some(k_max + 1), limits, progress)?;
    times.build = clock.lap();
    ck.phase("arena", progress);
    let e = |x: DdError| SymbolicError::from_dd("arena", x);
    let lay = &m.layout;
    let bm = &m.dd.bm;
    let c = lay.counter.expect("the game layout has a counter");
    let (delta, accepting) = dfa_relation(&m, dfa).map_err(e)?;
    let mut dec = bm.f();
    for j in 1..=k_max {
        dec = dec
            .or(&lay
                .cube(bm, c, Copy::Cur, j)
                .and_then(|x| x.and(&lay.cube(bm, c, Copy::Next, j - 1)?))
                .map_err(e)?)
            .map_err(e)?;
    }
    let act = bm.cube(&lay.vars(&[lay.action], Copy::Cur)).map_err(e)?;
    // The adversary's moves over product states: a legal human action, and with
    // adversarial failures the failure of the robot's action.
    let inter = m.game.human.and(&delta).map_err(e)?;
    let fail = if game.adversarial_failures {
        m.game.fail.and(&delta).map_err(e)?
    } else {
        bm.f()
    };
    let mut metas = lay.product_state();
    metas.push(c);
    let spend = Spend {
        mdp: if game.adversarial_failures {
            m.game
                .human
                .or(&m.game.fail.exists(&act).map_err(e)?)
                .map_err(e)?
        } else {
            m.game.human.clone()
        },
        arena: inter
            .or(&fail.exists(&act).map_err(e)?)
            .and_then(|x| x.and(&dec))
            .map_err(e)?,
        start: lay.cube(bm, c, Copy::Cur, k_max).map_err(e)?,
        metas: metas.clone(),
    };
    let q_init = dfa.step(dfa.initial, d.label_bits(&d.initial, atoms));
    let (p, arena) = super::product::build_arena(&m, dfa, q_init, &spend, &mut ck, progress)?;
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
    let ps = lay.product_state();
    let (to_next, next_vars) = (lay.cur_to_next(&ps), lay.vars(&ps, Copy::Next));
    for k in 0..=k_max {
        let r = in_layer(&arena, k).map_err(e)?;
        let r_next = r.relabel(&to_next).map_err(e)?;
        let odd_next = Odd::new(&r_next, &next_vars).map_err(e)?;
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
        let (layer, odd, acts, inters) =
            read_layer(&m, &p, &sets, &odd_next, &rel, below.as_ref()).map_err(e)?;
        below = Some((r_next, odd_next));
        layers.push(layer);
        actions.push(acts);
        interventions.push(inters);
        odds.push(odd);
        ck.check()?;
    }
    drop(below);
    ck.phase("solve", progress);
    let layered = layered::solve(&layers, scfg, limits, progress)?;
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

/// A layer read for the numeric core, its numbering, the action value of each of its
/// choices and the interventions of each node.
type ReadLayer = (Layer, Odd, Vec<u32>, Vec<u32>);

/// Reads layer `sets` into the numeric core's form: its product states numbered by an ODD,
/// each choice's Eq. 1 row from the product's matrices (the human's part and the robot's
/// merged; `odd_next` numbers the layer's product states over next variables), the
/// adversary's options (interventions, then the forced failure) into the layer below
/// (`below`: its product states over next variables and their numbering).
fn read_layer(
    m: &SymbolicMdp,
    p: &SymbolicProduct,
    sets: &LayerSets,
    odd_next: &Odd,
    rel: &Relations<'_>,
    below: Option<&(Bdd, Odd)>,
) -> Result<ReadLayer, DdError> {
    let lay = &m.layout;
    let am = &m.dd.am;
    let cur = lay.vars(&lay.product_state(), Copy::Cur);
    let action_vars = lay.vars(&[lay.action], Copy::Cur);
    let odd = Odd::new(&sets.nodes, &cur)?;
    let n = odd.len() as usize;
    let rows01 = am.from_bdd(&sets.nodes)?;
    let mx = p.matrices(m)?;
    let choice_dims = [Dim::Numbered(&odd), Dim::Bits(&action_vars)];
    let mut choices: Vec<(u32, u32)> = Vec::new();
    mx.enabled01
        .times(&rows01)?
        .for_each_entry(&choice_dims, &mut |k, _| {
            choices.push((k[0] as u32, k[1] as u32))
        })?;
    choices.sort_unstable();
    let index_of = |s: u64, a: u64| {
        choices
            .binary_search(&(s as u32, a as u32))
            .expect("every robot entry belongs to an enabled action")
    };
    let mut shared: Vec<(u32, u32, f64)> = Vec::new();
    mx.human.times(&rows01)?.for_each_entry(
        &[Dim::Numbered(&odd), Dim::Numbered(odd_next)],
        &mut |k, v| shared.push((k[0] as u32, k[1] as u32, v)),
    )?;
    let mut own: Vec<(u32, u32, f64)> = Vec::new();
    mx.robot.times(&rows01)?.for_each_entry(
        &[
            Dim::Numbered(&odd),
            Dim::Bits(&action_vars),
            Dim::Numbered(odd_next),
        ],
        &mut |k, v| own.push((index_of(k[0], k[1]) as u32, k[2] as u32, v)),
    )?;
    shared.sort_unstable_by_key(|x| (x.0, x.1));
    own.sort_unstable_by_key(|x| (x.0, x.1));
    // The adversary's options into the layer below.
    let mut inter: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut fail: Vec<Vec<u32>> = vec![Vec::new(); choices.len()];
    if let Some((below_next, below_odd)) = below {
        let into = |r: &Bdd| r.and(&sets.nodes)?.and(below_next);
        am.from_bdd(&into(rel.inter)?)?.for_each_entry(
            &[Dim::Numbered(&odd), Dim::Numbered(below_odd)],
            &mut |k, _| inter[k[0] as usize].push(k[1] as u32),
        )?;
        am.from_bdd(&into(rel.fail)?)?.for_each_entry(
            &[
                Dim::Numbered(&odd),
                Dim::Bits(&action_vars),
                Dim::Numbered(below_odd),
            ],
            &mut |k, _| fail[index_of(k[0], k[1])].push(k[2] as u32),
        )?;
    }
    let flags = |set: &Bdd| -> Result<Vec<bool>, DdError> {
        let mut out = vec![false; n];
        am.from_bdd(set)?
            .for_each_entry(&[Dim::Numbered(&odd)], &mut |k, _| {
                out[k[0] as usize] = true
            })?;
        Ok(out)
    };
    let (zero, one, target) = (flags(&sets.zero)?, flags(&sets.one)?, flags(&sets.target)?);
    let mut sure = vec![None; n];
    am.from_bdd(&sets.sure)?
        .for_each_entry(&choice_dims, &mut |k, _| {
            let slot = &mut sure[k[0] as usize];
            if slot.is_none() {
                *slot = Some(index_of(k[0], k[1]) as u32);
            }
        })?;
    // The rows: per choice the human's entries and the robot's, merged by successor.
    let mut l = Layer {
        rows: Sparse::new(),
        option_start: vec![0],
        ..Layer::default()
    };
    let (mut si, mut oi, mut ci) = (0, 0, 0);
    for s in 0..n as u32 {
        let s_end = si + shared[si..].partition_point(|x| x.0 == s);
        while ci < choices.len() && choices[ci].0 == s {
            let o_end = oi + own[oi..].partition_point(|x| x.0 as usize == ci);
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
            oi = o_end;
            ci += 1;
        }
        si = s_end;
        l.rows.end_state();
    }
    l.target = target;
    l.sure = sure;
    l.class = Class::of_states(n, |i| one[i], |i| zero[i]);
    let acts = choices.iter().map(|x| x.1).collect();
    let inters = inter.iter().map(|x| x.len() as u32).collect();
    Ok((l, odd, acts, inters))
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
