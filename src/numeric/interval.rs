//! Sound interval iteration in topological order.
//!
//! The states are split into strongly connected components and solved sinks first, each
//! block once its successors are final: a block of one state without a self-loop is one
//! exact Bellman update of both bounds; a larger block is swept Gauss-Seidel style, a
//! lower bound rising from 0 and an upper bound falling from 1, until they meet. Upper
//! bounds do not converge inside end components (staying forever has 1 as a fixpoint),
//! so after each sweep every maximal end component of the block is *deflated*: its upper
//! bounds are capped by the best choice leaving it (Haddad and Monmege 2018; Kelmendi,
//! Kramer, Kretinsky and Weininger 2018; Hartmanns and Kaminski 2020).
//!
//! Precision: a block's gap cannot end below the largest gap it inherits from its
//! successors, and adds at most its own tolerance to it. Each block that needs sweeps
//! stops at its inherited gap plus `2 epsilon / L`, where `L` is the longest chain of such
//! blocks, so every state ends with `upper - lower <= 2 epsilon`; a final check over all
//! states enforces the configured stopping rule (absolute or relative) with further
//! sweeps if it is not met.

use super::graph::{maximal_end_components, sccs, EndComponent};
use super::{NumericError, Solution, System};
use crate::config::{Limits, SolveConfig, Stopping};
use crate::progress::Progress;

/// The blocks of a system in the order they are solved, each with its end components.
pub struct Blocks {
    /// States of each block, in the order they are swept.
    pub blocks: Vec<Vec<u32>>,
    /// Whether a block needs sweeps (more than one state, or a self-loop).
    pub cyclic: Vec<bool>,
    /// The block of each state.
    pub block_of: Vec<u32>,
    /// The maximal end components of each block.
    pub end_components: Vec<Vec<EndComponent>>,
    /// The longest chain of cyclic blocks.
    pub chain: usize,
}

impl Blocks {
    /// The strongly connected components of `sys` (sinks first), or one block of every
    /// state when `topological` is off.
    pub fn new(sys: &System, topological: bool) -> Blocks {
        let n = sys.num_states();
        let blocks: Vec<Vec<u32>> = if topological {
            sccs(n, &|_| true, &|s, out| sys.successors(s, out))
        } else if n == 0 {
            Vec::new()
        } else {
            vec![(0..n as u32).collect()]
        };
        let mut block_of = vec![0u32; n];
        for (i, b) in blocks.iter().enumerate() {
            for &s in b {
                block_of[s as usize] = i as u32;
            }
        }
        let mut buf = Vec::new();
        let cyclic: Vec<bool> = blocks
            .iter()
            .map(|b| {
                b.len() > 1 || {
                    buf.clear();
                    sys.successors(b[0] as usize, &mut buf);
                    buf.contains(&b[0])
                }
            })
            .collect();
        // Longest chain of cyclic blocks: successors' blocks come first.
        let mut chain = vec![0usize; blocks.len()];
        for (i, b) in blocks.iter().enumerate() {
            let mut best = 0;
            for &s in b {
                buf.clear();
                sys.successors(s as usize, &mut buf);
                for &t in &buf {
                    let j = block_of[t as usize] as usize;
                    if j != i {
                        best = best.max(chain[j]);
                    }
                }
            }
            chain[i] = best + usize::from(cyclic[i]);
        }
        let region: Vec<bool> = (0..n).map(|s| cyclic[block_of[s] as usize]).collect();
        let mut end_components: Vec<Vec<EndComponent>> = vec![Vec::new(); blocks.len()];
        for ec in maximal_end_components(sys, &region) {
            end_components[block_of[ec.states[0] as usize] as usize].push(ec);
        }
        Blocks { chain: chain.into_iter().max().unwrap_or(0).max(1), blocks, cyclic, block_of, end_components }
    }
}

fn gap(lo: f64, hi: f64, stopping: Stopping) -> f64 {
    let d = (hi - lo).max(0.0);
    match stopping {
        Stopping::Absolute => d,
        Stopping::Relative => if hi > 0.0 { d / hi } else { d },
    }
}

fn deflate(sys: &System, ecs: &[EndComponent], hi: &mut [f64]) {
    for ec in ecs {
        let exit = ec.exits.iter().map(|&(s, c)| sys.choice_value(s as usize, c as usize, hi)).fold(0.0, f64::max);
        for &s in &ec.states {
            hi[s as usize] = hi[s as usize].min(exit);
        }
    }
}

/// Interval iteration on `sys`: a lower and an upper bound per state, `upper - lower <=
/// 2 epsilon` everywhere (or relative to the upper bound with `--relative`).
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn interval_iteration(sys: &System, cfg: &SolveConfig, limits: &Limits, progress: &dyn Progress) -> Result<Solution, NumericError> {
    let n = sys.num_states();
    let blocks = Blocks::new(sys, cfg.topological);
    let mut lo = vec![0.0; n];
    let mut hi = vec![1.0; n];
    let tol = 2.0 * cfg.epsilon / blocks.chain as f64;
    let mut iterations = 0u64;
    let mut buf = Vec::new();
    let limit = |iterations: u64, g: f64| -> Result<(), NumericError> {
        if iterations >= cfg.max_iterations {
            return Err(NumericError::Limit { limit: "--max-iterations", phase: "solve (sound)", detail: format!("bounds {g:.3e} apart after {iterations} sweeps") });
        }
        if limits.expired() {
            return Err(NumericError::Limit { limit: "--timeout", phase: "solve (sound)", detail: format!("{iterations} sweeps, bounds {g:.3e} apart") });
        }
        Ok(())
    };
    for (i, block) in blocks.blocks.iter().enumerate() {
        if !blocks.cyclic[i] {
            let s = block[0] as usize;
            lo[s] = sys.bellman(s, &lo);
            hi[s] = sys.bellman(s, &hi).min(1.0);
            continue;
        }
        // The largest gap the block inherits.
        let mut inherited: f64 = 0.0;
        for &s in block {
            buf.clear();
            sys.successors(s as usize, &mut buf);
            for &t in &buf {
                if blocks.block_of[t as usize] as usize != i {
                    inherited = inherited.max(gap(lo[t as usize], hi[t as usize], cfg.stopping));
                }
            }
        }
        let ecs = &blocks.end_components[i];
        loop {
            for &s in block {
                let s = s as usize;
                lo[s] = lo[s].max(sys.bellman(s, &lo));
                hi[s] = hi[s].min(sys.bellman(s, &hi));
            }
            deflate(sys, ecs, &mut hi);
            iterations += 1;
            let g = block.iter().map(|&s| gap(lo[s as usize], hi[s as usize], cfg.stopping)).fold(0.0, f64::max);
            if iterations % 16 == 0 {
                progress.tick(iterations, Some(g));
            }
            if g <= inherited + tol {
                break;
            }
            limit(iterations, g)?;
        }
    }
    // The configured rule over all states; sweeps over everything until it holds.
    let all_ecs: Vec<EndComponent> = blocks.end_components.iter().flatten().cloned().collect();
    let order: Vec<u32> = blocks.blocks.iter().flatten().copied().collect();
    loop {
        let g = (0..n).map(|s| gap(lo[s], hi[s], cfg.stopping)).fold(0.0, f64::max);
        if g <= 2.0 * cfg.epsilon {
            progress.finish();
            return Ok(Solution {
                residual: (0..n).map(|s| (hi[s] - lo[s]).max(0.0)).fold(0.0, f64::max),
                lower: lo,
                upper: Some(hi),
                iterations,
                blocks: blocks.blocks.len(),
                end_components: all_ecs.len(),
                method: format!("interval iteration (Gauss-Seidel{}, end components deflated)", if cfg.topological { ", topological order" } else { "" }),
            });
        }
        limit(iterations, g)?;
        for &s in &order {
            let s = s as usize;
            lo[s] = lo[s].max(sys.bellman(s, &lo));
            hi[s] = hi[s].min(sys.bellman(s, &hi));
        }
        deflate(sys, &all_ecs, &mut hi);
        iterations += 1;
    }
}
