//! Sound bounds for one layer of the stochastic game: a [`System`] whose choices the
//! adversary may cut short.
//!
//! In the stochastic game of `explicit::sgame` the robot picks a choice, then the
//! adversary either lets it take effect (the choice's distribution, Eq. 1) or spends an
//! intervention, which ends the layer: the play goes on in the layer with one intervention
//! fewer, whose values are already known. For the layer that makes the value of choice `c`
//! `min(cap(c), shared(s) . x + own(c) . x + b)`, with `cap(c)` the best intervention's
//! value (at least 1 where there is none), and the layer's value the least fixpoint of
//! `x(s) = max_c min(cap(c), ...)`: a simple stochastic game with the robot maximising
//! and the adversary minimising.
//!
//! The caps are themselves intervals (the lower layer's bounds), so the lower bound
//! iterates with the lower caps and the upper bound with the upper caps; both stay sound.
//! The lower bound rises from 0 to the least fixpoint. The upper bound falls from 1 but can
//! stick above the value where play may stay forever: the bounded value iteration of
//! Kelmendi, Kramer, Kretinsky and Weininger (CAV 2018) repairs that by deflation. Every
//! few sweeps it restricts the adversary to its choices that are optimal for the current
//! lower bound (let the choice go on, where `cont_L(c) <= cap_L(c)`; a choice the
//! adversary cuts counts as leaving), finds the maximal end components of what is left,
//! and lowers the upper bound of each to the best value by which the robot can leave it
//! (`max` over its exits of `min(cap_U(c), cont_U(c))`). Deflating any such set is sound
//! (the adversary can keep play inside by letting every staying choice go on, and
//! staying forever is worth 0), and deflating these sets makes the upper bound converge
//! (their Theorem 2).
//!
//! End components cannot be collapsed beforehand as for MDPs (the states of an end
//! component of a game need not share a value), and the sweeps run over the whole layer
//! in state order (no topological blocks).

use super::graph::maximal_end_components_among;
use super::sound::{gap, Budget};
use super::system::outward;
use super::{NumericError, Solution, System};
use crate::limits::Limits;
use crate::numeric::SolveConfig;
use crate::progress::Progress;

/// The adversary's caps on the choices of a [`System`], lower and upper bounds of the
/// best intervention's value per choice (`>= 1` where it has none).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Caps {
    /// Lower bounds, one per choice.
    pub lo: Vec<f64>,
    /// Upper bounds, one per choice.
    pub hi: Vec<f64>,
}

impl Caps {
    /// No caps on any of `n` choices (the MDP).
    pub fn none(n: usize) -> Caps {
        Caps {
            lo: vec![f64::INFINITY; n],
            hi: vec![f64::INFINITY; n],
        }
    }
}

/// The value of choice `c` of `s` under `x` when the adversary may cut it at `cap`.
pub fn capped(sys: &System, s: usize, c: usize, x: &[f64], cap: f64) -> f64 {
    cap.min(sys.choice_value(s, c, x))
}

/// The max-min Bellman update of `s` (0 without choices).
pub fn bellman(sys: &System, s: usize, x: &[f64], caps: &[f64]) -> f64 {
    let cont = sys.shared_value(s, x);
    let best = sys
        .choices(s)
        .map(|c| caps[c].min(cont + sys.own_value(c, x)))
        .fold(f64::NEG_INFINITY, f64::max);
    if best == f64::NEG_INFINITY {
        0.0
    } else {
        best
    }
}

/// Lowers the upper bounds of the end components in which the adversary's answers that are
/// optimal for `lo` keep play going to their best exit; returns how many there were.
fn deflate(sys: &System, caps: &Caps, lo: &[f64], hi: &mut [f64]) -> usize {
    let n = sys.num_states();
    let mut goes_on = vec![false; sys.num_choices()];
    for s in 0..n {
        for c in sys.choices(s) {
            goes_on[c] = sys.choice_value(s, c, lo) <= caps.lo[c];
        }
    }
    let ecs = maximal_end_components_among(sys, &vec![true; n], &|c| goes_on[c]);
    for ec in &ecs {
        let best = ec
            .exits
            .iter()
            .map(|&(s, c)| {
                let (s, c) = (s as usize, c as usize);
                outward(capped(sys, s, c, hi, caps.hi[c]), sys.terms(s)).1
            })
            .fold(0.0, f64::max);
        for &s in &ec.states {
            let s = s as usize;
            hi[s] = hi[s].min(best);
        }
    }
    ecs.len()
}

/// Sound bounds on the layer `sys` with the adversary's `caps`: bounded value iteration,
/// Gauss-Seidel sweeps of both bounds with deflation after sweeps 1, 2, 4, 8, ... and every
/// 32nd, until `upper - lower <= inherited + 2 epsilon` everywhere (`inherited`: the largest
/// gap of the caps; relative to the upper bound with `--relative`).
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn solve(
    sys: &System,
    caps: &Caps,
    inherited: f64,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, NumericError> {
    let n = sys.num_states();
    let mut lo = vec![0.0f64; n];
    let mut hi = vec![1.0f64; n];
    let mut budget = Budget::new(cfg, limits, progress);
    let tol = inherited + 2.0 * cfg.epsilon;
    let width = |lo: &[f64], hi: &[f64]| {
        (0..n)
            .map(|s| gap(lo[s], hi[s], cfg.stopping))
            .fold(0.0, f64::max)
    };
    let mut sweeps = 0u64;
    let mut end_components = 0;
    loop {
        for s in 0..n {
            // Rounded outward as in `sound` (`outward`): a cap is exact, so the bound of
            // the capped sum is the sum's.
            let k = sys.terms(s);
            lo[s] = lo[s].max(outward(bellman(sys, s, &lo, &caps.lo), k).0);
            hi[s] = hi[s].min(outward(bellman(sys, s, &hi, &caps.hi), k).1);
        }
        sweeps += 1;
        if sweeps.is_power_of_two() || sweeps.is_multiple_of(32) {
            end_components = deflate(sys, caps, &lo, &mut hi);
        }
        let g = width(&lo, &hi);
        if g <= tol {
            break;
        }
        budget.sweep(g)?;
    }
    progress.finish();
    Ok(Solution {
        choice: None,
        residual: width(&lo, &hi),
        lower: lo,
        upper: Some(hi),
        iterations: sweeps,
        blocks: 1,
        end_components,
        method:
            "bounded value iteration for stochastic games (Gauss-Seidel, end components deflated)"
                .into(),
    })
}

/// A robot strategy for the layer, greedy for the lower bounds `x` with progress: among
/// the choices within `tol` of a state's best, one that the adversary optimally cuts
/// (the layer ends), or one through which mass leaves towards value 1, or one leading to a
/// state already ranked (breadth-first backwards), so that ties cannot trap the robot in a
/// loop; a state left unranked takes its best choice.
pub fn greedy(sys: &System, caps: &[f64], x: &[f64], tol: f64) -> Vec<usize> {
    let n = sys.num_states();
    let mut best_c = vec![usize::MAX; n];
    let mut best_v = vec![f64::NEG_INFINITY; n];
    for s in 0..n {
        for c in sys.choices(s) {
            let v = capped(sys, s, c, x, caps[c]);
            if v > best_v[s] {
                best_v[s] = v;
                best_c[s] = c;
            }
        }
    }
    let near = |s: usize, c: usize| capped(sys, s, c, x, caps[c]) >= best_v[s] - tol;
    let mut chosen = vec![usize::MAX; n];
    let mut frontier = Vec::new();
    for s in 0..n {
        if best_c[s] == usize::MAX {
            continue;
        }
        if best_v[s] <= tol {
            chosen[s] = best_c[s];
            frontier.push(s);
            continue;
        }
        if let Some(c) = sys.choices(s).find(|&c| {
            near(s, c)
                && (caps[c] < sys.choice_value(s, c, x) || sys.sh_const[s] + sys.own_const[c] > 0.0)
        }) {
            chosen[s] = c;
            frontier.push(s);
        }
    }
    // Backwards over the choices near the best: a state is ranked once one of them reaches
    // a ranked state.
    let mut pred: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    for s in 0..n {
        for c in sys.choices(s) {
            for (t, _) in sys.shared(s).chain(sys.own.entries(c)) {
                pred[t].push((s as u32, c as u32));
            }
        }
    }
    while let Some(t) = frontier.pop() {
        for &(s, c) in &pred[t] {
            let (s, c) = (s as usize, c as usize);
            if chosen[s] == usize::MAX && near(s, c) {
                chosen[s] = c;
                frontier.push(s);
            }
        }
    }
    for s in 0..n {
        if chosen[s] == usize::MAX {
            chosen[s] = best_c[s];
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::SystemBuilder;

    /// A: `cut` to B (the adversary cuts it at 0.2) or a self-loop; B: back to A, or
    /// 0.9 to a value-1 state. Values: B = 0.9, A = min(0.2, B) = 0.2. Upper bounds
    /// need deflation twice over: {A, B} while the lower bound is low, then {A} alone
    /// once the adversary's cut is optimal.
    #[test]
    fn deflation_finds_the_value_inside_end_components() {
        let mut b = SystemBuilder::new();
        b.own(1, 1.0); // A -> B, capped
        b.end_choice(0.0, 0.0);
        b.own(0, 1.0); // A -> A
        b.end_choice(0.0, 0.0);
        b.end_state(0.0, 0.0);
        b.own(0, 1.0); // B -> A
        b.end_choice(0.0, 0.0);
        b.end_choice(0.9, 0.1); // B: 0.9 to value 1, 0.1 to value 0
        b.end_state(0.0, 0.0);
        let sys = b.finish();
        let caps = Caps {
            lo: vec![0.2, f64::INFINITY, f64::INFINITY, f64::INFINITY],
            hi: vec![0.2, f64::INFINITY, f64::INFINITY, f64::INFINITY],
        };
        let cfg = SolveConfig {
            epsilon: 1e-9,
            ..SolveConfig::default()
        };
        let sol = solve(
            &sys,
            &caps,
            0.0,
            &cfg,
            &Limits::default(),
            &crate::progress::Silent,
        )
        .unwrap();
        let hi = sol.upper.unwrap();
        for (s, v) in [(0, 0.2), (1, 0.9)] {
            assert!(
                sol.lower[s] <= v + 1e-12 && v <= hi[s] + 1e-12 && hi[s] - sol.lower[s] <= 2e-9,
                "state {s}: [{}, {}] vs {v}",
                sol.lower[s],
                hi[s]
            );
        }
        // The robot's strategy: A takes the cut choice (the loop is worth nothing), B
        // leaves.
        assert_eq!(greedy(&sys, &caps.lo, &sol.lower, 1e-9), vec![0, 3]);
    }

    /// The value of the game with both positional strategies fixed: `choice[s]` for the
    /// robot, `cut[c]` for the adversary; exact by Gaussian elimination over the states
    /// that reach positive mass (the others have value 0).
    fn chain_value(sys: &System, caps: &[f64], choice: &[usize], cut: &[bool]) -> Vec<f64> {
        let n = sys.num_states();
        // Row of each state: successors and the constant.
        let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
        for (s, &c) in choice.iter().enumerate() {
            if cut[c] {
                rows.push((Vec::new(), caps[c]));
            } else {
                let succ: Vec<(usize, f64)> = sys.shared(s).chain(sys.own.entries(c)).collect();
                rows.push((succ, sys.sh_const[s] + sys.own_const[c]));
            }
        }
        // States that reach positive constant mass.
        let mut good: Vec<bool> = rows.iter().map(|r| r.1 > 0.0).collect();
        loop {
            let mut changed = false;
            for s in 0..n {
                if !good[s] && rows[s].0.iter().any(|&(t, p)| p > 0.0 && good[t]) {
                    good[s] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        // (I - P) x = b on the good states.
        let idx: Vec<usize> = (0..n).filter(|&s| good[s]).collect();
        let k = idx.len();
        let pos = |s: usize| idx.iter().position(|&t| t == s);
        let mut a = vec![vec![0.0; k + 1]; k];
        for (i, &s) in idx.iter().enumerate() {
            a[i][i] += 1.0;
            for &(t, p) in &rows[s].0 {
                if let Some(j) = pos(t) {
                    a[i][j] -= p;
                }
            }
            a[i][k] = rows[s].1;
        }
        for col in 0..k {
            let piv = (col..k)
                .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
                .unwrap();
            a.swap(col, piv);
            let pivot = a[col].clone();
            for (r, row) in a.iter_mut().enumerate() {
                if r != col {
                    let f = row[col] / pivot[col];
                    for (x, p) in row.iter_mut().zip(&pivot).skip(col) {
                        *x -= f * p;
                    }
                }
            }
        }
        let mut x = vec![0.0; n];
        for (i, &s) in idx.iter().enumerate() {
            x[s] = a[i][k] / a[i][i];
        }
        x
    }

    /// Every positional strategy pair of a small random game: the value is
    /// `max_robot min_adversary` of the chain values (positional strategies suffice for
    /// both players in simple stochastic games), and the solver's bounds must contain it.
    fn exact_value(sys: &System, caps: &[f64]) -> Vec<f64> {
        let n = sys.num_states();
        let m = sys.num_choices();
        let per: Vec<Vec<usize>> = (0..n).map(|s| sys.choices(s).collect()).collect();
        let mut best = vec![f64::NEG_INFINITY; n];
        let robots: usize = per.iter().map(|c| c.len()).product();
        for r in 0..robots {
            let mut code = r;
            let choice: Vec<usize> = per
                .iter()
                .map(|cs| {
                    let c = cs[code % cs.len()];
                    code /= cs.len();
                    c
                })
                .collect();
            let mut worst = vec![f64::INFINITY; n];
            for a in 0..(1usize << m) {
                let cut: Vec<bool> = (0..m)
                    .map(|c| a >> c & 1 == 1 && caps[c].is_finite())
                    .collect();
                let v = chain_value(sys, caps, &choice, &cut);
                for s in 0..n {
                    worst[s] = worst[s].min(v[s]);
                }
            }
            // The robot's strategy must be best from every state at once for positional
            // optimality; the value per state is the best over strategies of that state's
            // worst case.
            for s in 0..n {
                best[s] = best[s].max(worst[s]);
            }
        }
        best
    }

    fn random_game() -> impl Strategy<Value = (System, Vec<f64>)> {
        use proptest::collection::vec;
        // Per state: a shared mass and its targets, then 1 or 2 choices, each with own
        // weights to states, to value 1 and to value 0, and maybe a cap.
        (1usize..=3).prop_flat_map(|n| {
            vec(
                (
                    0.0f64..0.5,
                    vec(0usize..n, 0..=2),
                    vec(
                        (
                            vec((0usize..n, 0.01f64..1.0), 0..=2),
                            0.0f64..1.0,
                            0.0f64..1.0,
                            proptest::option::of(0.0f64..1.0),
                        ),
                        1..=2,
                    ),
                ),
                n,
            )
            .prop_map(move |states| {
                let mut b = SystemBuilder::new();
                let mut caps = Vec::new();
                for (sh, sh_to, choices) in &states {
                    let sh = if sh_to.is_empty() { 0.0 } else { *sh };
                    for &t in sh_to {
                        b.shared(t as u32, sh / sh_to.len() as f64);
                    }
                    for (own, one, zero, cap) in choices {
                        let total: f64 = own.iter().map(|e| e.1).sum::<f64>() + one + zero;
                        let scale = if total > 0.0 { (1.0 - sh) / total } else { 0.0 };
                        for &(t, w) in own {
                            b.own(t as u32, w * scale);
                        }
                        let to_one = if total > 0.0 { one * scale } else { 0.0 };
                        let to_zero = if total > 0.0 { zero * scale } else { 1.0 - sh };
                        b.end_choice(to_one, to_zero);
                        caps.push(cap.unwrap_or(f64::INFINITY));
                    }
                    b.end_state(0.0, 0.0);
                }
                (b.finish(), caps)
            })
        })
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn bounds_contain_the_value_of_every_small_game((sys, caps) in random_game()) {
            let cfg = SolveConfig { epsilon: 1e-9, ..SolveConfig::default() };
            let caps = Caps { lo: caps.clone(), hi: caps };
            let sol = solve(&sys, &caps, 0.0, &cfg, &Limits::default(), &crate::progress::Silent).unwrap();
            let hi = sol.upper.clone().unwrap();
            let exact = exact_value(&sys, &caps.lo);
            for s in 0..sys.num_states() {
                prop_assert!(
                    sol.lower[s] <= exact[s] + 1e-7 && exact[s] <= hi[s] + 1e-7,
                    "state {s}: [{}, {}] vs exact {}", sol.lower[s], hi[s], exact[s]
                );
            }
        }
    }
}
