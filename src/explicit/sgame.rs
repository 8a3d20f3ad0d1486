//! The stochastic game on the explicit arena: a probabilistic human who may turn
//! adversarial up to K times.
//!
//! A node is a product state with the interventions the adversary has left, `(s, q, k)`.
//! At each step the robot chooses an action `a`; then, while `k > 0`, the adversary may
//! spend an intervention: any legal human action (the reactive game's set, `T_e(s, e)`)
//! or, with adversarial failures, the failure of `a`; the play goes on at `k - 1`.
//! Otherwise the step follows Eq. 1 at the same `k`. The robot maximises, the adversary
//! minimises the probability of reaching an accepting DFA state: `Pmaxmin_K`.
//!
//! The counter never grows, so the game is solved layer by layer, `k = 0` first: layer 0
//! is the MDP (solved by the MDP's sound solver, so `Pmaxmin_0 = Pmax`), and in layer `k`
//! every intervention leads to a node of layer `k - 1` whose bounds are known, which makes
//! each choice a capped choice of [`crate::numeric::game`] (the adversary cuts it where its
//! best intervention is worth less than letting Eq. 1 happen). An adversary with more
//! budget may leave it unused, so `Pmaxmin_K` never grows with K.
//!
//! Nodes outside the robot's positive attractor of the targets have value 0 and nodes of
//! its almost-sure winning region value 1 (the qualitative precomputation, as game
//! attractors: [`Arena::qualitative`]); the rest is left to the numeric core,
//! whose deflation handles the end components.

use rustc_hash::FxHashMap;

use super::game::GameConfig;
use super::policy::Choices;
use super::{ExplicitError, Sparse};
use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom, HumanAction, RobotAction, State};
use crate::limits::Limits;
use crate::numeric::layered::{Layer, Layered};
use crate::numeric::SolveConfig;
use crate::numeric::{self, Class};
use crate::progress::Progress;

/// The game arena: nodes, the robot's choices with their Eq. 1 distributions, and the
/// adversary's interventions.
#[derive(Clone, Debug, Default)]
pub struct Arena {
    /// The product states `(s, q)` of the nodes, each once.
    pub states: Vec<(State, u32)>,
    /// The nodes reachable under any play, the initial one first: a product state (an
    /// index into `states`) and the interventions left.
    pub nodes: Vec<(u32, u32)>,
    /// Whether each node is a target (accepting DFA state; no choices).
    pub target: Vec<bool>,
    /// The robot's choices of each node and their Eq. 1 distributions (nodes of the same
    /// layer).
    pub eq1: Sparse,
    /// The robot action of each choice.
    pub actions: Vec<RobotAction>,
    /// Node `v`'s interventions are `inter[inter_start[v]..inter_start[v + 1]]` (the
    /// human's legal actions, into layer `k - 1`; none at `k = 0` or at targets).
    inter_start: Vec<u32>,
    inter: Vec<(HumanAction, u32)>,
    /// The failure of each choice when the adversary may force it (into layer `k - 1`).
    pub failure: Vec<Option<u32>>,
}

/// What the adversary does after the robot's choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    /// Eq. 1 takes its course.
    Pass,
    /// The human's action, spending an intervention; the node it leads to.
    Intervene(HumanAction, u32),
    /// The robot's action fails, spending an intervention; the node it leads to.
    Fail(u32),
}

impl Answer {
    /// The answer in policy files: `pass`, the human action, or `fail`.
    pub fn show(self, d: &Domain) -> String {
        match self {
            Answer::Pass => "pass".into(),
            Answer::Intervene(e, _) => d.show_human_action(e),
            Answer::Fail(_) => "fail".into(),
        }
    }
}

/// The solved stochastic game.
#[derive(Clone, Debug)]
pub struct StochasticGameSolution {
    /// The arena.
    pub arena: Arena,
    /// Lower bounds per node.
    pub lower: Vec<f64>,
    /// Upper bounds per node.
    pub upper: Vec<f64>,
    /// The robot's choice (an index into the arena's choices) per non-target node.
    pub strategy: Choices,
    /// The adversary's answer to every choice of the arena.
    pub answer: Vec<Answer>,
    /// Sweeps over all layers.
    pub iterations: u64,
    /// The largest gap at the end.
    pub residual: f64,
    /// End components deflated in the last deflation of each layer, summed.
    pub end_components: usize,
    /// Nodes of each layer, `k = 0` first.
    pub layer_sizes: Vec<usize>,
    /// The layers as the numeric core solved them.
    pub layers: Vec<Layer>,
    /// Their solution.
    pub layered: Layered,
    /// The arena node of every node of every layer.
    pub members: Vec<Vec<u32>>,
}

impl StochasticGameSolution {
    /// Bounds on `Pmaxmin_K` from the initial node.
    pub fn bounds(&self) -> (f64, f64) {
        (self.lower[0], self.upper[0])
    }

    /// The arena choice of choice `c` of node `v` of layer `k` (the layers keep the arena's
    /// order of choices).
    pub fn arena_choice(&self, k: usize, v: usize, c: usize) -> usize {
        let a = self.members[k][v] as usize;
        self.arena.eq1.row_start[a] + c - self.layers[k].rows.row_start[v]
    }

    /// The robot action at node `v`.
    pub fn action(&self, v: usize) -> Option<RobotAction> {
        self.strategy[v].map(|c| self.arena.actions[c as usize])
    }
}

/// Enumerates the arena from the initial node.
///
/// # Errors
/// [`ExplicitError::Limit`] when `--max-states` or the deadline is passed.
pub fn build_arena(
    domain: &Domain,
    atoms: &[DomainAtom],
    dfa: &Dfa,
    cfg: GameConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Arena, ExplicitError> {
    progress.phase("arena");
    let step = |q: u32, s: &State| dfa.step(q as usize, domain.label_bits(s, atoms)) as u32;
    let layers = cfg.max_interventions as usize + 1;
    // Product states are numbered and expanded once (Eq. 1's rows, the interventions and
    // the failures, over product-state numbers); a node is a product state and a layer.
    let mut pids: FxHashMap<(State, u32), u32> = FxHashMap::default();
    let mut pstates: Vec<(State, u32)> = Vec::new();
    let mut expanded: Vec<Option<Expanded>> = Vec::new();
    let mut node_at: Vec<u32> = Vec::new();
    let mut pid = |pstates: &mut Vec<(State, u32)>,
                   expanded: &mut Vec<Option<Expanded>>,
                   node_at: &mut Vec<u32>,
                   s: State,
                   q: u32|
     -> u32 {
        let key = (s, q);
        if let Some(&i) = pids.get(&key) {
            return i;
        }
        let i = pstates.len() as u32;
        pstates.push(key.clone());
        pids.insert(key, i);
        expanded.push(None);
        node_at.extend(std::iter::repeat_n(u32::MAX, layers));
        i
    };
    let mut ar = Arena {
        eq1: Sparse::new(),
        inter_start: vec![0],
        ..Arena::default()
    };
    let mut of_node: Vec<(u32, u32)> = Vec::new();
    let node = |of_node: &mut Vec<(u32, u32)>,
                node_at: &mut Vec<u32>,
                p: u32,
                k: u32|
     -> Result<u32, ExplicitError> {
        let slot = &mut node_at[p as usize * layers + k as usize];
        if *slot == u32::MAX {
            if limits.max_states.is_some_and(|m| of_node.len() >= m) {
                return Err(ExplicitError::Limit {
                    limit: "--max-states",
                    phase: "arena",
                    detail: format!("more than {} game nodes", of_node.len()),
                });
            }
            *slot = of_node.len() as u32;
            of_node.push((p, k));
        }
        Ok(*slot)
    };
    let s0 = domain.initial.clone();
    let q0 = step(dfa.initial as u32, &s0);
    let p0 = pid(&mut pstates, &mut expanded, &mut node_at, s0, q0);
    node(&mut of_node, &mut node_at, p0, cfg.max_interventions)?;
    let mut next = 0;
    while next < of_node.len() {
        if next % 4096 == 0 {
            progress.tick(next as u64, None);
            if limits.expired() {
                return Err(ExplicitError::Limit {
                    limit: "--timeout",
                    phase: "arena",
                    detail: format!("{} game nodes", of_node.len()),
                });
            }
        }
        let (p, k) = of_node[next];
        let (state, q) = pstates[p as usize].clone();
        let is_target = dfa.accepting[q as usize];
        if !is_target && expanded[p as usize].is_none() {
            let mut at = |t: State| {
                let qt = step(q, &t);
                pid(&mut pstates, &mut expanded, &mut node_at, t, qt)
            };
            let inter: Vec<(HumanAction, u32)> = domain
                .human_actions(&state)
                .into_iter()
                .map(|(e, _)| (e, at(domain.human_effect(&state, e))))
                .collect();
            let human = domain.human_distribution(&state);
            let choices = domain
                .robot_actions(&state)
                .into_iter()
                .map(|a| {
                    let row: Vec<(u32, f64)> = domain
                        .combine(&human, &state, a)
                        .into_iter()
                        .map(|(t, pr)| (at(t), pr))
                        .collect();
                    let fail = if cfg.adversarial_failures {
                        domain.robot_failure(&state, a).map(&mut at)
                    } else {
                        None
                    };
                    (a, row, fail)
                })
                .collect();
            expanded[p as usize] = Some(Expanded { inter, choices });
        }
        if !is_target {
            let ex = expanded[p as usize].take().expect("expanded above");
            if k > 0 {
                for &(e, t) in &ex.inter {
                    let j = node(&mut of_node, &mut node_at, t, k - 1)?;
                    ar.inter.push((e, j));
                }
            }
            for (a, row, fail) in &ex.choices {
                for &(t, pr) in row {
                    let j = node(&mut of_node, &mut node_at, t, k)?;
                    ar.eq1.push_entry(j, pr);
                }
                ar.eq1.end_choice();
                ar.actions.push(*a);
                ar.failure.push(match (k > 0, fail) {
                    (true, Some(f)) => Some(node(&mut of_node, &mut node_at, *f, k - 1)?),
                    _ => None,
                });
            }
            expanded[p as usize] = Some(ex);
        }
        ar.target.push(is_target);
        ar.inter_start.push(ar.inter.len() as u32);
        ar.eq1.end_state();
        next += 1;
    }
    ar.nodes = of_node;
    ar.states = pstates;
    progress.finish();
    Ok(ar)
}

/// A product state's moves, over product-state numbers.
struct Expanded {
    inter: Vec<(HumanAction, u32)>,
    choices: Vec<ExpandedChoice>,
}

/// A robot action, its Eq. 1 row and its failure.
type ExpandedChoice = (RobotAction, Vec<(u32, f64)>, Option<u32>);

impl Arena {
    /// The domain state of node `v`.
    pub fn state(&self, v: usize) -> &State {
        &self.states[self.nodes[v].0 as usize].0
    }

    /// The DFA state of node `v`.
    pub fn q(&self, v: usize) -> u32 {
        self.states[self.nodes[v].0 as usize].1
    }

    /// The interventions node `v`'s adversary has left.
    pub fn left(&self, v: usize) -> u32 {
        self.nodes[v].1
    }

    /// Node `v`'s interventions: the human's legal actions and the nodes they lead to.
    pub fn interventions(&self, v: usize) -> &[(HumanAction, u32)] {
        &self.inter[self.inter_start[v] as usize..self.inter_start[v + 1] as usize]
    }

    /// The qualitative precomputation as game attractors: the nodes of value 0 and the
    /// nodes of value 1 (targets included).
    ///
    /// `Attr(Y)`, the robot's attractor of the targets inside `Y`: a node joins it by a
    /// choice whose adversary options all lead into the attractor and whose Eq. 1
    /// outcomes all stay in `Y`, one of them already in the attractor. With `Y` all nodes
    /// this is the positive attractor: outside it every choice has an answer that keeps
    /// play outside for sure, so no target is ever reached (value 0, the game's `prob0`).
    /// The greatest fixpoint of `Y = Attr(Y)` is where the robot wins almost surely
    /// (value 1, `prob1`); the choice by which each of its non-target nodes joined it in the
    /// last round is an almost-sure winning strategy (the third vector).
    pub fn qualitative(&self) -> (Vec<bool>, Vec<bool>, Vec<Option<u32>>) {
        let (start, items) = self.preds();
        let n = self.nodes.len();
        let m = self.actions.len();
        let owner = self.eq1.choice_owner();
        let mut y = vec![true; n];
        let mut zero = None;
        loop {
            let mut missing: Vec<u32> = vec![0; m];
            let mut hit = vec![false; m];
            let mut usable = vec![true; m];
            for v in 0..n {
                for c in self.eq1.choices(v) {
                    missing[c] = self.options(v, c).count() as u32;
                    usable[c] = y[v] && self.eq1.entries(c).all(|(t, _)| y[t]);
                }
            }
            let mut x: Vec<bool> = (0..n).map(|v| self.target[v] && y[v]).collect();
            let mut sure: Vec<Option<u32>> = vec![None; n];
            let mut stack: Vec<usize> = (0..n).filter(|&v| x[v]).collect();
            while let Some(t) = stack.pop() {
                for &(c, option) in &items[start[t] as usize..start[t + 1] as usize] {
                    let c = c as usize;
                    if option {
                        missing[c] -= 1;
                    } else {
                        hit[c] = true;
                    }
                    let v = owner[c] as usize;
                    if !x[v] && usable[c] && hit[c] && missing[c] == 0 {
                        x[v] = true;
                        sure[v] = Some(c as u32);
                        stack.push(v);
                    }
                }
            }
            let zero = zero.get_or_insert_with(|| x.iter().map(|p| !p).collect::<Vec<bool>>());
            if x == y {
                return (zero.clone(), x, sure);
            }
            y = x;
        }
    }

    /// The layers of the numeric core ([`numeric::layered`]): the nodes of each layer in
    /// product-state order with their choices in arena order, the adversary's options as
    /// [`Arena::options`] lists them; and the arena node of every node of every layer.
    pub fn layers(
        &self,
        zero: &[bool],
        one: &[bool],
        sure: &[Option<u32>],
        max_interventions: u32,
    ) -> (Vec<Layer>, Vec<Vec<u32>>) {
        let n = self.nodes.len();
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); max_interventions as usize + 1];
        for v in 0..n {
            members[self.left(v) as usize].push(v as u32);
        }
        // Each layer in product-state order, so that two layers over the same product
        // states are numbered alike (the initial node, product state 0, comes first).
        let mut local = vec![0u32; n];
        for m in &mut members {
            m.sort_unstable_by_key(|&v| self.nodes[v as usize].0);
            for (i, &v) in m.iter().enumerate() {
                local[v as usize] = i as u32;
            }
        }
        let same: Vec<bool> = (0..members.len())
            .map(|k| {
                k > 0 && {
                    let pid = |m: &Vec<u32>| -> Vec<u32> {
                        m.iter().map(|&v| self.nodes[v as usize].0).collect()
                    };
                    pid(&members[k]) == pid(&members[k - 1])
                }
            })
            .collect();
        let layers = members
            .iter()
            .zip(same)
            .map(|(m, same_as_below)| {
                let mut l = Layer {
                    rows: Sparse::new(),
                    option_start: vec![0],
                    same_as_below,
                    ..Layer::default()
                };
                for &v in m {
                    let v = v as usize;
                    for c in self.eq1.choices(v) {
                        for (t, p) in self.eq1.entries(c) {
                            l.rows.push_entry(local[t], p);
                        }
                        l.rows.end_choice();
                        l.options.extend(self.options(v, c).map(|(_, t)| local[t]));
                        l.option_start.push(l.options.len() as u32);
                    }
                    l.rows.end_state();
                    l.target.push(self.target[v]);
                    l.sure.push(sure[v].map(|c| {
                        c - self.eq1.row_start[v] as u32
                            + l.rows.row_start[l.target.len() - 1] as u32
                    }));
                }
                l.class =
                    Class::of_states(m.len(), |i| one[m[i] as usize], |i| zero[m[i] as usize]);
                l
            })
            .collect();
        (layers, members)
    }

    /// For every node, `(choice, whether as an adversary option)` of each choice it is a
    /// successor of, in compressed rows: `(start, items)`.
    fn preds(&self) -> (Vec<u32>, Vec<(u32, bool)>) {
        let n = self.nodes.len();
        let mut count = vec![0u32; n + 1];
        let each = |f: &mut dyn FnMut(usize, u32, bool)| {
            for v in 0..n {
                for c in self.eq1.choices(v) {
                    for (t, _) in self.eq1.entries(c) {
                        f(t, c as u32, false);
                    }
                    for (_, t) in self.options(v, c) {
                        f(t, c as u32, true);
                    }
                }
            }
        };
        each(&mut |t, _, _| count[t + 1] += 1);
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut items = vec![(0u32, false); count[n] as usize];
        each(&mut |t, c, o| {
            items[fill[t] as usize] = (c, o);
            fill[t] += 1;
        });
        (count, items)
    }

    /// The adversary's options against choice `c` of node `v`, with their nodes.
    fn options(&self, v: usize, c: usize) -> impl Iterator<Item = (Answer, usize)> + '_ {
        self.interventions(v)
            .iter()
            .map(|&(e, t)| (Answer::Intervene(e, t), t as usize))
            .chain(self.failure[c].map(|t| (Answer::Fail(t), t as usize)))
    }
}

/// Builds and solves the game: the arena, its qualitative precomputation, then its layers
/// by the numeric core ([`numeric::layered::solve`]). The bounds are sound; their gap is at
/// most `2 epsilon`.
///
/// # Errors
/// [`ExplicitError::Limit`] on `--max-states`, the iteration bound or the deadline.
pub fn solve_stochastic_game(
    domain: &Domain,
    atoms: &[DomainAtom],
    dfa: &Dfa,
    game: GameConfig,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<StochasticGameSolution, ExplicitError> {
    let ar = build_arena(domain, atoms, dfa, game, limits, progress)?;
    let n = ar.nodes.len();
    let (zero, one, sure) = ar.qualitative();
    let (layers, members) = ar.layers(&zero, &one, &sure, game.max_interventions);
    let layered = numeric::layered::solve(&layers, cfg, limits, progress)?;
    // Back to the arena's numbering.
    let mut lower = vec![0.0; n];
    let mut upper = vec![0.0; n];
    let mut strategy: Choices = vec![None; n];
    let mut answer = vec![Answer::Pass; ar.actions.len()];
    for ((l, s), m) in layers.iter().zip(&layered.layers).zip(&members) {
        for (i, &v) in m.iter().enumerate() {
            let v = v as usize;
            (lower[v], upper[v]) = (s.lower[i], s.upper[i]);
            let first = ar.eq1.row_start[v];
            let of = |c: usize| first + c - l.rows.row_start[i];
            strategy[v] = s.choice[i].map(|c| of(c as usize) as u32);
            for c in l.rows.choices(i) {
                if let Some(j) = s.answer[c] {
                    let arena_c = of(c);
                    answer[arena_c] = ar
                        .options(v, arena_c)
                        .nth(j as usize)
                        .expect("the layer's options are the arena's")
                        .0;
                }
            }
        }
    }
    Ok(StochasticGameSolution {
        layer_sizes: members.iter().map(Vec::len).collect(),
        arena: ar,
        lower,
        upper,
        strategy,
        answer,
        iterations: layered.iterations,
        residual: layered.residual,
        end_components: layered.end_components,
        layers,
        layered,
        members,
    })
}

/// Both strategies fixed: the Markov chain on the nodes they visit from the initial one,
/// solved by the numeric core ([`numeric::layered::evaluate`]); sound bounds on the
/// probability of reaching a target.
///
/// # Errors
/// [`ExplicitError::Limit`] on the iteration bound or the deadline.
pub fn evaluate_strategies(
    g: &StochasticGameSolution,
    cfg: &SolveConfig,
    limits: &Limits,
) -> Result<(f64, f64), ExplicitError> {
    let top = g.layers.len() - 1;
    Ok(numeric::layered::evaluate(
        &g.layers,
        &g.layered,
        (top, 0),
        cfg,
        limits,
    )?)
}
