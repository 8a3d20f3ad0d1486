//! The stochastic game of a probabilistic human who may turn adversarial up to K times,
//! solved layer by layer: the numeric half that both engines share. Each engine numbers
//! the nodes of every layer (the nodes with `k` interventions left) its own way (the
//! explicit engine by enumeration, the symbolic one by an ODD per layer), runs its
//! qualitative precomputation as game attractors, and hands the layers over as [`Layer`]s;
//! this module solves them `k = 0` up and evaluates the strategies.
//!
//! The counter never grows, so in layer `k` every intervention leads to a node of layer
//! `k - 1` whose bounds are known: layer 0 is the MDP (solved by the MDP's sound solver,
//! [`super::solve`], so `Pmaxmin_0 = Pmax`), and each higher layer is a [`System`] whose
//! choices the adversary may cut at the lower layer's values, solved by bounded value
//! iteration for simple stochastic games ([`super::game`]).

use super::game::{self, Caps};
use super::{policy, Class, NumericError, Sparse, System};
use crate::limits::Limits;
use crate::numeric::SolveConfig;
use crate::progress::Progress;

/// One layer of the game, over the layer's own node numbers.
#[derive(Clone, Debug, Default)]
pub struct Layer {
    /// The robot's choices per node with their Eq. 1 distributions (into this layer).
    pub rows: Sparse,
    /// The targets (no choices).
    pub target: Vec<bool>,
    /// The qualitative precomputation per node: value 1 (targets included), value 0, or
    /// undecided (numbered in node order, as [`Class::of_states`] does).
    pub class: Vec<Class>,
    /// The adversary's options against choice `c` (nodes of the layer below) are
    /// `options[option_start[c]..option_start[c + 1]]`; none in layer 0.
    pub option_start: Vec<u32>,
    /// See `option_start`.
    pub options: Vec<u32>,
    /// An almost-sure winning choice at each value-1 non-target node (the attractor's).
    pub sure: Vec<Option<u32>>,
    /// Whether the layer's nodes are the layer below's (the same product states, numbered
    /// alike). Two such layers above layer 0 have the same rows and options, so once a
    /// layer's bounds equal the layer below's, every higher layer of the run has them too
    /// ([`solve`] copies them up; see [`Layered::saturated_at`]).
    pub same_as_below: bool,
}

impl Layer {
    /// The adversary's options against choice `c`.
    pub fn options_of(&self, c: usize) -> &[u32] {
        &self.options[self.option_start[c] as usize..self.option_start[c + 1] as usize]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.rows.num_states()
    }

    /// Whether the layer has no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The bounds and strategies of one layer.
#[derive(Clone, Debug, Default)]
pub struct LayerSolution {
    /// Lower bounds per node.
    pub lower: Vec<f64>,
    /// Upper bounds per node.
    pub upper: Vec<f64>,
    /// The robot's choice (a choice of the layer's rows) per non-target node.
    pub choice: Vec<Option<u32>>,
    /// The adversary's answer to every choice of the layer: the position of the option it
    /// takes among the choice's options, `None` where it lets Eq. 1 happen.
    pub answer: Vec<Option<u32>>,
}

/// The solved game.
#[derive(Clone, Debug, Default)]
pub struct Layered {
    /// Per layer, `k = 0` first.
    pub layers: Vec<LayerSolution>,
    /// Sweeps over all layers.
    pub iterations: u64,
    /// The largest gap at the end.
    pub residual: f64,
    /// End components deflated in the last deflation of each layer, summed.
    pub end_components: usize,
    /// The first layer `k` whose bounds equal layer `k - 1`'s to the last bit, on the same
    /// nodes, when there is one. From there up, as long as the layers keep the same
    /// nodes, [`solve`] copies layer `k`'s bounds and strategies instead of solving.
    ///
    /// Why that is sound for every higher layer `j` (of this run or of the same game with
    /// a larger K): the layers from `k - 1` up share their game (the same product states,
    /// moves and options) and differ only in the caps, the values of the layer below.
    /// Layer `k`'s lower bound is at most the value of its game with caps from layer
    /// `k - 1`'s lower bound (the solver's soundness), and the value of a layer's game
    /// grows with its caps. If `lo_k = lo_{k-1} <= V_{j-1}`, then `lo_k <= value(caps of
    /// lo_{k-1}) <= value(caps of V_{j-1}) = V_j`; likewise `hi_k >= V_j`. By induction
    /// from `j - 1 = k - 1`, `[lo_k, hi_k]` contains `V_j` for every `j >= k - 1`.
    pub saturated_at: Option<usize>,
}

/// Solves the layers `k = 0` up. The bounds are sound; their gap is at most
/// `2 epsilon` (each of the `K + 1` layers adds at most `2 epsilon / (K + 1)`). The robot's
/// strategy is greedy with progress for the lower bounds (made optimal by policy iteration
/// where there is no adversary), the attractor's choice at value-1 nodes and the first
/// choice at value-0 nodes; the adversary takes its cheapest option where it is worth
/// less than letting Eq. 1 happen (for the lower bounds).
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn solve(
    layers: &[Layer],
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Layered, NumericError> {
    let cfg = SolveConfig {
        sound: true,
        horizon: None,
        epsilon: cfg.epsilon / layers.len().max(1) as f64,
        ..cfg.clone()
    };
    let mut out = Layered::default();
    let mut inherited: f64 = 0.0;
    // Whether every layer from the saturated one up has had the same nodes.
    let mut copying = false;
    for (k, layer) in layers.iter().enumerate() {
        copying &= layer.same_as_below;
        if copying && k >= 2 {
            // Saturated: the layer below's game, caps and so bounds and strategies (see
            // `Layered::saturated_at`).
            let copy = out.layers[k - 1].clone();
            out.layers.push(copy);
            continue;
        }
        progress.phase(if k == 0 {
            "solve (k = 0: the MDP)"
        } else {
            "solve (game layer)"
        });
        let below = k.checked_sub(1).map(|j| &out.layers[j]);
        let ls = LayerSystem::new(layer, below);
        let sys = &ls.sys;
        let sol = match &ls.caps {
            Some(caps) => game::solve(sys, caps, inherited, &cfg, limits, progress)?,
            None => super::solve(sys, &cfg, limits, progress)?,
        };
        let n = layer.len();
        let hi = sol.upper.clone().expect("sound bounds");
        let (mut lower, mut upper) = (vec![0.0; n], vec![0.0; n]);
        for v in 0..n {
            (lower[v], upper[v]) = match layer.class[v] {
                Class::One => (1.0, 1.0),
                Class::Zero => (0.0, 0.0),
                Class::Maybe(j) => (sol.lower[j as usize], hi[j as usize]),
            };
        }
        out.iterations += sol.iterations;
        out.end_components += sol.end_components;
        out.residual = out.residual.max(sol.residual);
        inherited = inherited.max(sol.residual);
        let tol = cfg.epsilon.max(1e-12);
        let local = match &ls.caps {
            Some(caps) => game::greedy(sys, &caps.lo, &sol.lower, tol),
            None => policy::optimal(sys, &sol, tol, &limits.stop()),
        };
        let mut choice = vec![None; n];
        for (j, &g) in local.iter().enumerate() {
            if g != usize::MAX {
                choice[ls.node_of[j]] = Some(ls.of_choice[g] as u32);
            }
        }
        for (v, ch) in choice.iter_mut().enumerate() {
            if !layer.target[v] && ch.is_none() {
                *ch = layer.sure[v].or_else(|| layer.rows.choices(v).next().map(|c| c as u32));
            }
        }
        let mut answer = vec![None; layer.rows.num_choices()];
        if let Some(b) = below {
            for (c, a) in answer.iter_mut().enumerate() {
                let cont = layer.rows.choice_value(c, &lower);
                let best = layer
                    .options_of(c)
                    .iter()
                    .enumerate()
                    .min_by(|x, y| b.lower[*x.1 as usize].total_cmp(&b.lower[*y.1 as usize]));
                if let Some((i, &t)) = best {
                    if b.lower[t as usize] < cont {
                        *a = Some(i as u32);
                    }
                }
            }
        }
        if out.saturated_at.is_none() && below.is_some_and(|b| saturates(layer, b, &lower, &upper))
        {
            out.saturated_at = Some(k);
            copying = true;
        }
        out.layers.push(LayerSolution {
            lower,
            upper,
            choice,
            answer,
        });
    }
    progress.finish();
    Ok(out)
}

/// Whether a layer with bounds `lower` and `upper` saturates the game: its nodes are the
/// layer below's and its bounds equal `below`'s to the last bit
/// ([`Layered::saturated_at`]).
pub fn saturates(layer: &Layer, below: &LayerSolution, lower: &[f64], upper: &[f64]) -> bool {
    layer.same_as_below && below.lower == lower && below.upper == upper
}

/// The system of a layer's undecided nodes with the adversary's caps on its choices
/// (`None` where no choice has an option), and the node and the layer's choice of every
/// state and choice of the system.
struct LayerSystem {
    sys: System,
    caps: Option<Caps>,
    node_of: Vec<usize>,
    of_choice: Vec<usize>,
}

impl LayerSystem {
    fn new(layer: &Layer, below: Option<&LayerSolution>) -> Self {
        let sys = System::from_rows(&layer.rows, &layer.class);
        // The system's states are the undecided nodes in order, each with all its choices.
        let mut of_choice = Vec::with_capacity(sys.num_choices());
        let mut node_of = Vec::with_capacity(sys.num_states());
        for v in 0..layer.len() {
            if let Class::Maybe(_) = layer.class[v] {
                node_of.push(v);
                of_choice.extend(layer.rows.choices(v));
            }
        }
        let mut caps = Caps::none(sys.num_choices());
        let mut capped = false;
        if let Some(b) = below {
            for (g, &c) in of_choice.iter().enumerate() {
                for &t in layer.options_of(c) {
                    caps.lo[g] = caps.lo[g].min(b.lower[t as usize]);
                    caps.hi[g] = caps.hi[g].min(b.upper[t as usize]);
                    capped = true;
                }
            }
        }
        LayerSystem {
            sys,
            caps: capped.then_some(caps),
            node_of,
            of_choice,
        }
    }
}

/// Both strategies fixed: the Markov chain on the nodes of all layers (the adversary's
/// answer taken where it cuts a choice, Eq. 1 where it does not), solved by the numeric
/// core ([`policy::evaluate_chain`], the MDP's code); sound bounds on the probability of
/// reaching a target from node `from` of layer `layer`.
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn evaluate(
    layers: &[Layer],
    sol: &Layered,
    (layer, from): (usize, usize),
    cfg: &SolveConfig,
    limits: &Limits,
) -> Result<(f64, f64), NumericError> {
    let offset = offsets(layers);
    let mut chain = Sparse::new();
    let mut target = Vec::with_capacity(offset[layers.len()]);
    let mut policy: Vec<Option<u32>> = Vec::with_capacity(target.capacity());
    for (k, l) in layers.iter().enumerate() {
        let s = &sol.layers[k];
        for v in 0..l.len() {
            let mut chosen = None;
            if let (false, Some(c)) = (l.target[v], s.choice[v]) {
                let c = c as usize;
                match s.answer[c] {
                    None => {
                        for (t, p) in l.rows.entries(c) {
                            chain.push_entry((offset[k] + t) as u32, p);
                        }
                    }
                    Some(i) => {
                        let t = l.options_of(c)[i as usize] as usize;
                        chain.push_entry((offset[k - 1] + t) as u32, 1.0);
                    }
                }
                chosen = Some(chain.num_choices() as u32);
                chain.end_choice();
            }
            chain.end_state();
            target.push(l.target[v]);
            policy.push(chosen);
        }
    }
    policy::evaluate_chain(&chain, &target, &policy, offset[layer] + from, cfg, limits)
}

/// Where each layer's nodes start in one numbering of all layers (one more entry than
/// layers).
fn offsets(layers: &[Layer]) -> Vec<usize> {
    let mut offset = vec![0usize];
    for l in layers {
        offset.push(offset.last().copied().unwrap_or(0) + l.len());
    }
    offset
}

/// The nodes the robot's strategy visits from node `from` of layer `layer`, against any
/// answer of the adversary and any outcome of Eq. 1, breadth-first, as `(layer, node)`.
pub fn visited(
    layers: &[Layer],
    sol: &Layered,
    (layer, from): (usize, usize),
) -> Vec<(usize, usize)> {
    let offset = offsets(layers);
    let locate = |g: usize| {
        let k = offset.partition_point(|&o| o <= g) - 1;
        (k, g - offset[k])
    };
    let order =
        super::graph::breadth_first(offset[layers.len()], offset[layer] + from, &mut |g, out| {
            let (k, v) = locate(g);
            if let Some(c) = sol.layers[k].choice[v] {
                let (l, c) = (&layers[k], c as usize);
                out.extend(l.rows.entries(c).map(|(t, _)| offset[k] + t));
                if k > 0 {
                    out.extend(l.options_of(c).iter().map(|&t| offset[k - 1] + t as usize));
                }
            }
        });
    order.into_iter().map(locate).collect()
}
