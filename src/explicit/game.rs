//! Reactive synthesis on the explicit game graph (the reference for the symbolic game):
//! a turn-based game on the product with the DFA where, in each step, the robot chooses an
//! action and the adversarial human either intervenes with one of its legal actions (if it
//! has interventions left; one is used up) or lets the action take effect, which then
//! succeeds (or, with adversarial failures, fails if the adversary so chooses). The robot
//! wins by reaching an accepting DFA state; winning states are the robot's attractor of
//! the targets.

use rustc_hash::FxHashMap;

use super::ExplicitError;
use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom, RobotAction, State};
use crate::limits::Limits;
use crate::progress::Progress;

/// Settings of the game.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GameConfig {
    /// Interventions the human may make in a run.
    pub max_interventions: u32,
    /// Whether a robot action's failure outcome is the adversary's choice too.
    pub adversarial_failures: bool,
}

impl GameConfig {
    /// The same game with `k` interventions.
    pub fn with_interventions(self, k: u32) -> Self {
        GameConfig {
            max_interventions: k,
            ..self
        }
    }
}

/// One level of a reactive game: the product states of its nodes (those with one count
/// of interventions left) and of its winning nodes, and their numbers, in a form two levels
/// can be compared in (sorted lists, or BDDs).
pub struct Level<T> {
    /// The product states of the level's nodes.
    pub nodes: T,
    /// Those of its winning nodes.
    pub winning: T,
    /// How many nodes.
    pub size: u128,
    /// How many winning nodes.
    pub winning_size: u128,
}

/// A game node: domain state, DFA state (after reading the state's label), interventions
/// left.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Node {
    /// The domain state.
    pub state: State,
    /// The DFA state.
    pub q: u32,
    /// Interventions the human has left.
    pub left: u32,
}

/// The solved game.
#[derive(Clone, Debug)]
pub struct GameSolution {
    /// The reachable nodes (under any play), the initial one first.
    pub nodes: Vec<Node>,
    /// Whether each node is a target (accepting DFA state).
    pub target: Vec<bool>,
    /// Whether the robot wins from each node.
    pub winning: Vec<bool>,
    /// The robot's winning action at each winning non-target node.
    pub strategy: Vec<Option<RobotAction>>,
    /// Each choice of each node: the action and the adversary's possible results.
    pub moves: Vec<Vec<(RobotAction, Vec<u32>)>>,
    /// Layers of the attractor (fixpoint iterations).
    pub iterations: u64,
}

impl GameSolution {
    /// Whether the robot wins from the initial node.
    pub fn realizable(&self) -> bool {
        self.winning[0]
    }

    /// Number of winning nodes.
    pub fn winning_states(&self) -> usize {
        self.winning.iter().filter(|&&w| w).count()
    }

    /// Per count of interventions left `k = 0..=K`: the product states of the nodes with
    /// `k` left and of the winning ones, with their numbers (what saturation compares,
    /// see `synth::probing`).
    pub fn levels(&self, k_max: u32) -> Vec<Level<Vec<(&State, u32)>>> {
        let mut nodes: Vec<Vec<(&State, u32)>> = vec![Vec::new(); k_max as usize + 1];
        let mut winning = nodes.clone();
        for (n, &w) in self.nodes.iter().zip(&self.winning) {
            nodes[n.left as usize].push((&n.state, n.q));
            if w {
                winning[n.left as usize].push((&n.state, n.q));
            }
        }
        nodes
            .into_iter()
            .zip(winning)
            .map(|(mut nodes, mut winning)| {
                nodes.sort_unstable();
                winning.sort_unstable();
                Level {
                    size: nodes.len() as u128,
                    winning_size: winning.len() as u128,
                    nodes,
                    winning,
                }
            })
            .collect()
    }
}

/// Builds and solves the game.
///
/// # Errors
/// [`ExplicitError::Limit`] when `--max-states` or the deadline is passed.
pub fn solve_game(
    domain: &Domain,
    atoms: &[DomainAtom],
    dfa: &Dfa,
    cfg: GameConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<GameSolution, ExplicitError> {
    progress.phase("game");
    let step = |q: u32, s: &State| dfa.step(q as usize, domain.label_bits(s, atoms)) as u32;
    let mut nodes: Vec<Node> = Vec::new();
    let mut index: FxHashMap<Node, u32> = FxHashMap::default();
    let mut intern = |nodes: &mut Vec<Node>, n: Node| -> Result<u32, ExplicitError> {
        if let Some(&i) = index.get(&n) {
            return Ok(i);
        }
        if limits.max_states.is_some_and(|m| nodes.len() >= m) {
            return Err(ExplicitError::Limit {
                limit: "--max-states",
                phase: "game",
                detail: format!("more than {} game states", nodes.len()),
            });
        }
        let i = nodes.len() as u32;
        index.insert(n.clone(), i);
        nodes.push(n);
        Ok(i)
    };
    let s0 = domain.initial.clone();
    let q0 = step(dfa.initial as u32, &s0);
    intern(
        &mut nodes,
        Node {
            state: s0,
            q: q0,
            left: cfg.max_interventions,
        },
    )?;
    let mut moves: Vec<Vec<(RobotAction, Vec<u32>)>> = Vec::new();
    let mut target = Vec::new();
    let mut next = 0;
    while next < nodes.len() {
        if next % 4096 == 0 {
            progress.tick(next as u64, None);
            if limits.expired() {
                return Err(ExplicitError::Limit {
                    limit: "--timeout",
                    phase: "game",
                    detail: format!("{} game states", nodes.len()),
                });
            }
        }
        let n = nodes[next].clone();
        let is_target = dfa.accepting[n.q as usize];
        target.push(is_target);
        let mut ms = Vec::new();
        if !is_target {
            // The human's interventions are the same for every robot action.
            let mut human = Vec::new();
            if n.left > 0 {
                for (e, _) in domain.human_actions(&n.state) {
                    let t = domain.human_effect(&n.state, e);
                    let q = step(n.q, &t);
                    human.push(intern(
                        &mut nodes,
                        Node {
                            state: t,
                            q,
                            left: n.left - 1,
                        },
                    )?);
                }
            }
            for a in domain.robot_actions(&n.state) {
                let mut res = human.clone();
                let t = domain.robot_effect(&n.state, a);
                let q = step(n.q, &t);
                res.push(intern(
                    &mut nodes,
                    Node {
                        state: t,
                        q,
                        left: n.left,
                    },
                )?);
                if cfg.adversarial_failures {
                    if let Some(f) = domain.robot_failure(&n.state, a) {
                        let q = step(n.q, &f);
                        res.push(intern(
                            &mut nodes,
                            Node {
                                state: f,
                                q,
                                left: n.left,
                            },
                        )?);
                    }
                }
                res.sort_unstable();
                res.dedup();
                ms.push((a, res));
            }
        }
        moves.push(ms);
        next += 1;
    }
    // Attractor: a node wins when some action has all its results winning.
    let n = nodes.len();
    let mut pending: Vec<Vec<u32>> = moves
        .iter()
        .map(|ms| ms.iter().map(|(_, r)| r.len() as u32).collect())
        .collect();
    let mut pred: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    for (v, ms) in moves.iter().enumerate() {
        for (k, (_, res)) in ms.iter().enumerate() {
            for &t in res {
                pred[t as usize].push((v as u32, k as u32));
            }
        }
    }
    let mut winning = target.clone();
    let mut strategy: Vec<Option<RobotAction>> = vec![None; n];
    let mut layer: Vec<u32> = (0..n as u32).filter(|&v| target[v as usize]).collect();
    let mut iterations = 0u64;
    while !layer.is_empty() {
        let mut next_layer = Vec::new();
        for &t in &layer {
            for &(v, k) in &pred[t as usize] {
                let (v, k) = (v as usize, k as usize);
                pending[v][k] -= 1;
                if pending[v][k] == 0 && !winning[v] {
                    winning[v] = true;
                    strategy[v] = Some(moves[v][k].0);
                    next_layer.push(v as u32);
                }
            }
        }
        if !next_layer.is_empty() {
            iterations += 1;
        }
        layer = next_layer;
    }
    progress.finish();
    Ok(GameSolution {
        nodes,
        target,
        winning,
        strategy,
        moves,
        iterations,
    })
}

/// Plays `strategy` against every adversary choice from the initial node: true when every
/// play reaches a target (no play can avoid one forever).
pub fn strategy_wins(g: &GameSolution, strategy: &dyn Fn(usize) -> Option<RobotAction>) -> bool {
    let n = g.nodes.len();
    // Nodes reachable under the strategy, then the least fixpoint "every result wins".
    let mut seen = vec![false; n];
    let mut stack = vec![0usize];
    seen[0] = true;
    let mut order = Vec::new();
    while let Some(v) = stack.pop() {
        order.push(v);
        if g.target[v] {
            continue;
        }
        let Some(a) = strategy(v) else { return false };
        let Some((_, res)) = g.moves[v].iter().find(|(b, _)| *b == a) else {
            return false;
        };
        for &t in res {
            if !seen[t as usize] {
                seen[t as usize] = true;
                stack.push(t as usize);
            }
        }
    }
    let mut good: Vec<bool> = (0..n).map(|v| g.target[v]).collect();
    let mut changed = true;
    while changed {
        changed = false;
        for &v in &order {
            if good[v] {
                continue;
            }
            let a = strategy(v).expect("checked above");
            let res = &g.moves[v]
                .iter()
                .find(|(b, _)| *b == a)
                .expect("checked above")
                .1;
            if res.iter().all(|&t| good[t as usize]) {
                good[v] = true;
                changed = true;
            }
        }
    }
    good[0]
}
