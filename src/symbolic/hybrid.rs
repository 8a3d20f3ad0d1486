//! The hybrid solver of the symbolic engine (the architecture of PRISM's hybrid engine):
//! as in the sparse solver, model, reachability, product and the qualitative
//! precomputation stay on decision diagrams and the undecided states are numbered by an
//! offset-labelled BDD, but the matrix is never stored as rows. The product's ADDs are
//! converted once per part into hybrid decision diagrams ([`Hdd`]: the ODD offsets on
//! their edges) and each sweep walks them while the numeric core's streamed iteration
//! ([`numeric::stream`]) multiplies the entries as they come: memory is the diagrams plus
//! a few vectors over states and choices. The human's part of a row is walked once per
//! state, the robot's once per choice, as Eq. 1 separates them.
//!
//! Order: the blocks are the stages of the DFA's components (sinks first, as the ADD
//! solver's), each cut into parts by distance from its exits ([`layers`]); maximal end
//! components are found by the numeric core's search on the graph of each block's rows,
//! read from the diagrams ([`stream::end_components`]), and deflated in every sweep.

use super::sparse::Numbering;
use super::{Checkpoint, Inputs, SymbolicError};
use crate::dd::{Add, Bdd, DdError, Dim, Hdd, Odd};
use crate::numeric::stream::{self, Shape, Stream};
use crate::numeric::{self};

/// What the hybrid solver computed.
pub(crate) struct HybridOutcome {
    /// Lower bounds of every product state (1 on `one`), over current variables.
    pub values: Add,
    /// Bounds at the initial product state (`None` under the plain rule).
    pub initial_bounds: Option<(f64, f64)>,
    /// The numeric core's report.
    pub solution: numeric::Solution,
    /// The numbering of the undecided states the solution's vectors follow.
    pub odd: Odd,
}

/// The product's matrices, restricted to each block's rows, as hybrid decision diagrams
/// (the ODD offsets on their edges): the human's part over (state, successor), the
/// robot's over (choice, successor).
struct Traversal {
    human: Vec<Hdd>,
    robot: Vec<Hdd>,
}

impl Stream for Traversal {
    type Error = SymbolicError;
    fn shared<F: FnMut(u32, u32, f64)>(&self, b: usize, mut f: F) -> Result<(), SymbolicError> {
        self.human[b].for_each(&mut f);
        Ok(())
    }
    fn own<F: FnMut(u32, u32, f64)>(&self, b: usize, mut f: F) -> Result<(), SymbolicError> {
        self.robot[b].for_each(&mut f);
        Ok(())
    }
}

/// The most parts a block is cut into.
const MAX_PARTS: usize = 64;

/// The states of `stage` in layers by their distance from its exits, nearest first: layer
/// 0 has a successor outside the stage, layer `i + 1` a successor in layer `i`. Every
/// undecided state reaches a target, so the layers cover the stage. Sweeping the layers
/// in this order carries the values in from the exits within one sweep, as Gauss-Seidel
/// in a good order would. More than [`MAX_PARTS`] layers are merged, consecutive ones
/// together.
pub(super) fn layers(
    p: &super::product::SymbolicProduct,
    stage: &Bdd,
) -> Result<Vec<Bdd>, DdError> {
    let pre = |x: &Bdd| super::precompute::pre(p, x);
    let mut out = Vec::new();
    let mut left = stage.clone();
    let mut front = pre(&stage.not()?)?.and(stage)?;
    while !front.is_false() {
        out.push(front.clone());
        left = left.and_not(&front)?;
        front = pre(&front)?.and(&left)?;
    }
    if !left.is_false() {
        out.push(left);
    }
    if out.len() > MAX_PARTS {
        let per = out.len().div_ceil(MAX_PARTS);
        let mut merged = Vec::with_capacity(MAX_PARTS);
        for group in out.chunks(per) {
            let mut u = group[0].clone();
            for x in &group[1..] {
                u = u.or(x)?;
            }
            merged.push(u);
        }
        out = merged;
    }
    Ok(out)
}

/// Solves the undecided states `reach \ (zero | one)` by streamed Jacobi sweeps:
/// interval iteration with deflation, the plain rule, or the bounded horizon, as `cfg`
/// says.
pub(crate) fn solve(inp: &Inputs<'_>, ck: &mut Checkpoint) -> Result<HybridOutcome, SymbolicError> {
    let e = |x| SymbolicError::from_dd("solve (numbering)", x);
    let Inputs {
        p,
        lay,
        dd,
        cfg,
        limits,
        progress,
        ..
    } = *inp;
    ck.phase("solve (numbering)", progress);
    let mx = inp.mx().map_err(e)?;
    let num = Numbering::new(inp, false).map_err(e)?;
    let n = num.len();
    // Choices numbered by an ODD over current and action variables; the k-th enabled
    // (state, action) pair read in level order is choice k, so its state is the owner,
    // read in runs by walking that ODD and the states' together.
    let choice_odd = num.choice_odd(inp).map_err(e)?;
    let k = choice_odd.len() as usize;
    let mut owner = Vec::with_capacity(k);
    choice_odd
        .owners(&num.odd, &mut |start, len, s, follows| {
            debug_assert_eq!(start as usize, owner.len());
            let s = s as u32;
            if follows {
                owner.extend(s..s + len as u32);
            } else {
                owner.extend(std::iter::repeat_n(s, len as usize));
            }
        })
        .map_err(e)?;
    if owner.len() != k {
        return Err(e(DdError::Support));
    }
    // (Exits are not needed: deflation works on the end components themselves.)
    let first = |key: &[u64]| key[0] as usize;
    let sh_const = num
        .to_one(&mx.human, &[Dim::Numbered(&num.odd)], &first, n)
        .map_err(e)?;
    let own_const = num
        .to_one(&mx.robot, &[Dim::Numbered(&choice_odd)], &first, k)
        .map_err(e)?;
    ck.check()?;
    // Blocks: the DFA's stages, cut into parts by distance from their exits, each part
    // with its rows of the diagrams (one part for the plain rule and the horizon, which
    // sweep Jacobi-style throughout).
    let sound = cfg.sound && cfg.horizon.is_none();
    ck.phase("solve (hybrid diagrams)", progress);
    let stages = if cfg.topological && sound {
        super::sound::dfa_stages(p, lay, &dd.bm, &num.maybe).map_err(e)?
    } else {
        vec![num.maybe.clone()]
    };
    let (mut parts, mut blocks) = (Vec::new(), Vec::new());
    let (mut human, mut robot) = (Vec::new(), Vec::new());
    for st in &stages {
        let layers = if sound {
            layers(p, st).map_err(e)?
        } else {
            vec![st.clone()]
        };
        blocks.push(parts.len()..parts.len() + layers.len());
        for part in &layers {
            parts.push(num.odd.members(part).map_err(e)?);
            let (h, r) = if stages.len() == 1 && layers.len() == 1 {
                (mx.human.clone(), mx.robot.clone())
            } else {
                let rows = dd.am.from_bdd(part).map_err(e)?;
                (
                    mx.human.times(&rows).map_err(e)?,
                    mx.robot.times(&rows).map_err(e)?,
                )
            };
            human.push(h.to_hdd(&num.odd, &num.odd_next).map_err(e)?);
            robot.push(r.to_hdd(&choice_odd, &num.odd_next).map_err(e)?);
            ck.check()?;
        }
    }
    let hdd_nodes: usize = human.iter().chain(&robot).map(Hdd::size).sum();
    let entries: u64 = human.iter().chain(&robot).map(Hdd::num_entries).sum();
    ck.check()?;
    let mut shape = Shape {
        owner,
        sh_const,
        own_const,
        parts,
        blocks,
        end_components: Vec::new(),
    };
    let trav = Traversal { human, robot };
    // Maximal end components and their exits, for deflation: the numeric core's search on
    // the graph of each block's rows, read from the diagrams just made (faster than BDD
    // fixpoints where a block holds hundreds of components: temporal5's five blocks hold
    // 501 each). The diagrams keep only the undecided successors, so the choices that
    // may also move to a value-0 state are found on BDDs.
    if sound {
        ck.phase("solve (end components)", progress);
        let among = p.enabled.and(&num.maybe).map_err(e)?;
        let to_zero = p.rel.some_in_among(inp.zero, &among).map_err(e)?;
        let mut runs = Vec::new();
        choice_odd
            .ranges_of(&to_zero, &mut |start, len| {
                runs.push(start as u32..(start + len) as u32)
            })
            .map_err(e)?;
        ck.check()?;
        shape.end_components = stream::end_components(&trav, &shape, &runs)?;
    }
    ck.phase("solve", progress);
    let mut solution = stream::solve(&trav, &shape, cfg, limits, progress)?;
    solution.method = format!(
        "{}, one walk of the matrix diagrams per sweep ({entries} entries in {hdd_nodes} HDD nodes and list items)",
        solution.method
    );
    let (values, initial_bounds) = num
        .finish(inp, &solution)
        .map_err(|x| SymbolicError::from_dd("solve", x))?;
    ck.check()?;
    Ok(HybridOutcome {
        values,
        initial_bounds,
        solution,
        odd: num.odd,
    })
}
