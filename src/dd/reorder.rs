//! Dynamic variable reordering on live diagrams.
//!
//! OxiDD 0.13 moves a manager to a *given* order (`oxidd_reorder::set_var_order_seq`:
//! adjacent level swaps, each dropping the nodes it leaves unreferenced, safe to call
//! through the manager's exclusive access) and has no search for a good order. This
//! module writes the searches on that one primitive (no crate offers them for OxiDD):
//! Rudell's sifting of blocks (each block moved through every position, kept where the
//! manager held the fewest nodes, with CUDD's `maxGrowth` bound ending a direction early),
//! window permutation of 2 or 3 adjacent blocks, and sifting repeated until a pass saves
//! nothing. A block is a list of variables that stays together in its order: a current
//! bit with its next-state copy (so that renaming between the copies stays monotone), or
//! a whole meta-variable for group sifting. The node count a search minimises is the
//! manager's live inner nodes after garbage collection.

use std::time::Instant;

use oxidd::{Manager as _, ManagerRef as _};

use super::{AddManager, BddManager, DdError};

/// Which search [`reorder`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ReorderMethod {
    /// Rudell's sifting: each block in turn (largest levels first) moved through every
    /// position and left at the best.
    Sift,
    /// Sifting where a block is a whole meta-variable (all its bits, both copies).
    GroupSift,
    /// Each pair of adjacent blocks tried in both orders, top to bottom, until a pass
    /// saves nothing.
    Window2,
    /// Each window of three adjacent blocks tried in all six orders, until a pass saves
    /// nothing.
    Window3,
    /// Sifting repeated until a pass saves nothing.
    Converge,
    /// The exact minimum of the live nodes over every order of whole meta-variables (a
    /// dynamic programme over subsets; at most [`EXACT_MAX_BLOCKS`] of them), for
    /// reference: how far the searches and the presets are from optimal.
    Exact,
}

impl ReorderMethod {
    /// The name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ReorderMethod::Sift => "sift",
            ReorderMethod::GroupSift => "group-sift",
            ReorderMethod::Window2 => "window2",
            ReorderMethod::Window3 => "window3",
            ReorderMethod::Converge => "converge",
            ReorderMethod::Exact => "exact",
        }
    }

    /// Whether the method moves whole meta-variables rather than bits.
    pub fn groups(self) -> bool {
        matches!(self, ReorderMethod::GroupSift | ReorderMethod::Exact)
    }
}

/// What one reordering did.
#[derive(Clone, Debug, PartialEq)]
pub struct ReorderStats {
    /// Live nodes before (after garbage collection).
    pub nodes_before: usize,
    /// Live nodes after.
    pub nodes_after: usize,
    /// Block moves tried.
    pub moves: u64,
    /// Wall time in seconds.
    pub time_s: f64,
    /// Whether the job's time limit ended the search (with the best order found kept).
    pub cut: bool,
}

/// The most blocks [`ReorderMethod::Exact`] takes: its dynamic programme measures
/// `k * 2^(k-1)` arrangements of `k` blocks.
pub const EXACT_MAX_BLOCKS: usize = 10;

/// One reordering asked of [`reorder`].
#[derive(Clone, Copy, Debug)]
pub struct ReorderJob<'a> {
    /// Every variable in exactly one block; a block's variables stay together in the
    /// order given.
    pub blocks: &'a [Vec<u32>],
    /// The search.
    pub method: ReorderMethod,
    /// A sift direction ends once the nodes pass this factor of the best count seen
    /// (CUDD's `maxGrowth`, 1.2 there).
    pub max_growth: f64,
    /// Seconds after which the search ends normally, keeping the best order found so far
    /// (Sylvan's reordering time limit; `None`: no bound).
    pub time_limit: Option<f64>,
    /// The BDD manager's garbage was collected just before (so the search need not
    /// collect again: each collection clears OxiDD's apply cache).
    pub collected: bool,
    /// Sifting moves at most this many blocks per pass, those whose levels hold the most
    /// nodes (CUDD's `siftMaxVar`; `None`: all).
    pub max_blocks: Option<usize>,
}

/// The manager a search works on: its variable order read and set, its live nodes counted.
trait Ordered {
    fn order(&self) -> Vec<u32>;
    fn set_order(&mut self, order: &[u32]);
    fn live(&self) -> usize;
    /// The inner nodes at one level.
    fn level_len(&self, level: u32) -> usize;
}

/// A manager inside one reordering scope (`Manager::reorder`): the moves of a search are
/// nested in it, so the apply cache is cleared once for the search, not once per move
/// (which took 3.4 ms of each of blocks6's moves).
struct Scope<'a, M>(&'a mut M);

impl<M> Ordered for Scope<'_, M>
where
    M: oxidd::Manager,
    M::InnerNode: oxidd::HasLevel,
{
    fn order(&self) -> Vec<u32> {
        (0..self.0.num_levels())
            .map(|l| self.0.level_to_var(l))
            .collect()
    }
    fn set_order(&mut self, order: &[u32]) {
        oxidd_reorder::set_var_order_seq(self.0, order)
    }
    fn live(&self) -> usize {
        // Exact without collecting, once garbage was collected before the search: a level
        // swap removes the nodes it leaves unreferenced (measured: equal to the count
        // after a collection at each of blocks6's 700 moves under `location`).
        self.0.num_inner_nodes()
    }
    fn level_len(&self, level: u32) -> usize {
        use oxidd_core::LevelView as _;
        self.0.level(level).len()
    }
}

impl BddManager {
    /// The variables from the top level down.
    pub fn order(&self) -> Vec<u32> {
        self.with_raw(|r| {
            r.with_manager_shared(|m| (0..m.num_levels()).map(|l| m.level_to_var(l)).collect())
        })
    }

    /// Moves every diagram of the manager to `order` (the variables from the top down;
    /// variables it leaves out keep their places as far as they can). Functions keep their
    /// meaning; only node counts change.
    pub fn set_order(&self, order: &[u32]) {
        self.with_raw(|r| r.with_manager_exclusive(|m| oxidd_reorder::set_var_order_seq(m, order)))
    }
}

impl AddManager {
    /// The variables from the top level down.
    pub fn order(&self) -> Vec<u32> {
        self.mref
            .with_manager_shared(|m| (0..m.num_levels()).map(|l| m.level_to_var(l)).collect())
    }

    /// As [`BddManager::set_order`].
    pub fn set_order(&self, order: &[u32]) {
        self.mref
            .with_manager_exclusive(|m| oxidd_reorder::set_var_order_seq(m, order))
    }
}

/// Reorders the BDD manager as `job` says, then moves the ADD manager to the same order,
/// as the bridges between them work level by level. `stop` is asked between moves; when
/// it says so, the best order found so far is set and [`DdError::Interrupted`] returned.
/// The job's time limit ends the search the same way but normally (`cut` in the stats).
///
/// # Errors
/// [`DdError::Interrupted`]; [`DdError::ExactTooLarge`] when [`ReorderMethod::Exact`] is
/// asked of more than [`EXACT_MAX_BLOCKS`] blocks.
pub fn reorder(
    bm: &BddManager,
    am: &AddManager,
    job: &ReorderJob<'_>,
    stop: &dyn Fn() -> bool,
) -> Result<ReorderStats, DdError> {
    let nonempty = job.blocks.iter().filter(|b| !b.is_empty()).count();
    if job.method == ReorderMethod::Exact && nonempty > EXACT_MAX_BLOCKS {
        return Err(DdError::ExactTooLarge {
            blocks: nonempty,
            max: EXACT_MAX_BLOCKS,
        });
    }
    let start = Instant::now();
    let deadline = job
        .time_limit
        .map(|s| start + std::time::Duration::from_secs_f64(s.clamp(0.0, 1e9)));
    if !job.collected {
        bm.gc();
    }
    let result = bm.with_raw(|r| {
        r.with_manager_exclusive(|m| {
            m.reorder(|m| search(&mut Scope(m), job, &|| halt(stop, deadline)))
        })
    });
    // The level swaps dropped every node they left unreferenced: nothing to collect.
    am.gc();
    am.set_order(&bm.order());
    let (before, after, moves, cut) = result?;
    Ok(ReorderStats {
        nodes_before: before,
        nodes_after: after,
        moves,
        time_s: start.elapsed().as_secs_f64(),
        cut,
    })
}

/// Why a search ends before its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Halt {
    /// The run must stop: the error goes up.
    Interrupted,
    /// The job's time is up: the best order so far is the answer.
    TimeUp,
}

fn halt(stop: &dyn Fn() -> bool, deadline: Option<Instant>) -> Option<Halt> {
    if stop() {
        Some(Halt::Interrupted)
    } else if deadline.is_some_and(|d| Instant::now() >= d) {
        Some(Halt::TimeUp)
    } else {
        None
    }
}

/// The search of [`reorder`] on a manager in its reordering scope: (live nodes before,
/// after, moves, cut by the time limit), or [`DdError::Interrupted`] with the best order
/// found set.
fn search(
    m: &mut dyn Ordered,
    job: &ReorderJob<'_>,
    halt: &dyn Fn() -> Option<Halt>,
) -> Result<(usize, usize, u64, bool), DdError> {
    let before = m.live();
    let original = m.order();
    let blocks = blocks_in_order(&*m, job.blocks);
    let mut search = Search {
        m,
        blocks,
        best: before,
        moves: 0,
        max_growth: job.max_growth.max(1.0),
        max_blocks: job.max_blocks.unwrap_or(usize::MAX),
        halt,
    };
    // The blocks brought together (where the order had them apart) are where the search
    // starts.
    let blocks_now = search.blocks.clone();
    let result = search.measure(&blocks_now).map(|c| search.best = c);
    let result = result.and_then(|()| match job.method {
        ReorderMethod::Sift | ReorderMethod::GroupSift => search.sift_pass().map(|_| ()),
        ReorderMethod::Converge => loop {
            match search.sift_pass() {
                Ok(true) => continue,
                Ok(false) => break Ok(()),
                Err(e) => break Err(e),
            }
        },
        ReorderMethod::Window2 => search.windows(2),
        ReorderMethod::Window3 => search.windows(3),
        ReorderMethod::Exact => search.exact(),
    });
    if search.best >= before || search.moves == 0 {
        // The search saved nothing (bringing the blocks together may even have cost
        // more), or was stopped before its first move: the order as it was.
        search.m.set_order(&original);
    } else {
        search.apply();
    }
    let moves = search.moves;
    let after = search.m.live();
    match result {
        Ok(()) => Ok((before, after, moves, false)),
        Err(Halt::TimeUp) => Ok((before, after, moves, true)),
        Err(Halt::Interrupted) => Err(DdError::Interrupted),
    }
}

/// The blocks sorted by the current level of their first variable (a block's variables
/// then follow each other from there, in the block's order).
fn blocks_in_order(m: &dyn Ordered, blocks: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let order = m.order();
    let mut level = vec![0usize; order.len()];
    for (l, &v) in order.iter().enumerate() {
        level[v as usize] = l;
    }
    let mut b: Vec<Vec<u32>> = blocks.iter().filter(|b| !b.is_empty()).cloned().collect();
    b.sort_by_key(|b| level[b[0] as usize]);
    b
}

struct Search<'a> {
    m: &'a mut dyn Ordered,
    /// The blocks from the top down, in the best order found.
    blocks: Vec<Vec<u32>>,
    /// The live nodes in that order.
    best: usize,
    moves: u64,
    max_growth: f64,
    max_blocks: usize,
    halt: &'a dyn Fn() -> Option<Halt>,
}

impl Search<'_> {
    /// Moves the manager to `blocks` and returns its live nodes.
    fn measure(&mut self, blocks: &[Vec<u32>]) -> Result<usize, Halt> {
        if let Some(h) = (self.halt)() {
            return Err(h);
        }
        self.moves += 1;
        let order: Vec<u32> = blocks.iter().flatten().copied().collect();
        self.m.set_order(&order);
        Ok(self.m.live())
    }

    /// Sets the best order found.
    fn apply(&mut self) {
        let order: Vec<u32> = self.blocks.iter().flatten().copied().collect();
        self.m.set_order(&order);
    }

    /// The inner nodes at each block's levels, in the order the manager is in now.
    fn block_sizes(&self, blocks: &[Vec<u32>]) -> Vec<usize> {
        let mut at = 0u32;
        blocks
            .iter()
            .map(|b| {
                let n = (at..at + b.len() as u32).map(|l| self.m.level_len(l)).sum();
                at += b.len() as u32;
                n
            })
            .collect()
    }

    /// One sifting pass: every block, the one whose levels hold the most nodes first
    /// (CUDD's order, so that a pass cut short by the time limit has done the moves that
    /// matter most), moved to the nearer end, then to the other, and left where the count
    /// was lowest. Returns whether the pass saved nodes.
    fn sift_pass(&mut self) -> Result<bool, Halt> {
        let start = self.best;
        let sizes = self.block_sizes(&self.blocks);
        let mut todo: Vec<(usize, Vec<u32>)> = sizes.into_iter().zip(self.blocks.clone()).collect();
        todo.sort_by_key(|(n, _)| std::cmp::Reverse(*n));
        todo.truncate(self.max_blocks);
        for (_, b) in todo {
            let Some(mut at) = self.blocks.iter().position(|x| *x == b) else {
                continue;
            };
            let n = self.blocks.len();
            let mut cur = self.blocks.clone();
            let (mut best_at, mut best) = (at, self.best);
            // Towards the nearer end first, then back past the start to the other end.
            let dirs = if 2 * at < n { [-1isize, 1] } else { [1, -1] };
            let mut outcome = Ok(());
            'dirs: for dir in dirs {
                loop {
                    let next = at as isize + dir;
                    if next < 0 || next as usize >= n {
                        break;
                    }
                    cur.swap(at, next as usize);
                    at = next as usize;
                    let c = match self.measure(&cur) {
                        Ok(c) => c,
                        Err(h) => {
                            outcome = Err(h);
                            break 'dirs;
                        }
                    };
                    if c < best {
                        (best, best_at) = (c, at);
                    }
                    if c as f64 > self.max_growth * best as f64 {
                        break;
                    }
                }
            }
            let block = cur.remove(at);
            cur.insert(best_at, block);
            self.blocks = cur;
            self.best = best;
            // The manager is wherever the sift ended; the next block's sift starts from
            // the best order, so set it.
            self.apply();
            outcome?;
        }
        Ok(self.best < start)
    }

    /// Window permutation: every window of `w` adjacent blocks tried in each order,
    /// passes from the top until one saves nothing.
    fn windows(&mut self, w: usize) -> Result<(), Halt> {
        let perms: &[&[usize]] = if w == 2 {
            &[&[1, 0]]
        } else {
            &[&[0, 2, 1], &[1, 0, 2], &[1, 2, 0], &[2, 0, 1], &[2, 1, 0]]
        };
        loop {
            let start = self.best;
            let n = self.blocks.len();
            for i in 0..n.saturating_sub(w - 1) {
                let mut best_window: Option<Vec<Vec<u32>>> = None;
                for p in perms {
                    let mut cur = self.blocks.clone();
                    for (k, &j) in p.iter().enumerate() {
                        cur[i + k] = self.blocks[i + j].clone();
                    }
                    let c = self.measure(&cur)?;
                    if c < self.best {
                        self.best = c;
                        best_window = Some(cur);
                    }
                }
                if let Some(b) = best_window {
                    self.blocks = b;
                }
                self.apply();
            }
            if self.best >= start {
                return Ok(());
            }
        }
    }

    /// The exact minimum over all orders of the blocks (Friedman and Supowit's dynamic
    /// programme over subsets): the nodes at a block's levels depend only on the *set* of
    /// blocks above it, so the best cost of a set `S` on top is the least, over its
    /// members `b`, of the best cost of `S \ b` plus the nodes at `b`'s levels right
    /// under `S \ b`. Each of those `k * 2^(k-1)` counts is one arrangement of the
    /// manager.
    fn exact(&mut self) -> Result<(), Halt> {
        let k = self.blocks.len();
        if k < 2 {
            return Ok(());
        }
        let blocks = self.blocks.clone();
        let full = (1usize << k) - 1;
        // cost[S]: the fewest nodes on the levels of the blocks of S with S on top;
        // last[S]: the block at the bottom of S in that best arrangement.
        let mut cost = vec![usize::MAX; 1 << k];
        let mut last = vec![usize::MAX; 1 << k];
        cost[0] = 0;
        let order_of = |s: usize, last: &[usize]| -> Vec<usize> {
            let mut out = Vec::new();
            let mut s = s;
            while s != 0 {
                let b = last[s];
                out.push(b);
                s &= !(1 << b);
            }
            out.reverse();
            out
        };
        let mut by_size: Vec<usize> = (1..=full).collect();
        by_size.sort_by_key(|s| s.count_ones());
        for s in by_size {
            for b in (0..k).filter(|b| s >> b & 1 == 1) {
                let above = s & !(1 << b);
                if cost[above] == usize::MAX {
                    continue;
                }
                // Above: the best arrangement of `above`; then `b`; then the rest as
                // they stand.
                let mut arr: Vec<usize> = order_of(above, &last);
                arr.push(b);
                arr.extend((0..k).filter(|x| s >> x & 1 == 0));
                let cur: Vec<Vec<u32>> = arr.iter().map(|&i| blocks[i].clone()).collect();
                self.measure(&cur)?;
                let top: usize = (0..k)
                    .filter(|x| above >> x & 1 == 1)
                    .map(|x| blocks[x].len())
                    .sum();
                let here: usize = (top as u32..(top + blocks[b].len()) as u32)
                    .map(|l| self.m.level_len(l))
                    .sum();
                let c = cost[above] + here;
                if c < cost[s] {
                    cost[s] = c;
                    last[s] = b;
                }
            }
        }
        let best: Vec<Vec<u32>> = order_of(full, &last)
            .into_iter()
            .map(|i| blocks[i].clone())
            .collect();
        let c = self.measure(&best)?;
        if c <= self.best {
            self.best = c;
            self.blocks = best;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    //! Reordering keeps every function's truth table (BDDs and the ADDs made from them,
    //! before and after), ends with each block together in its order and never leaves
    //! more nodes than it found.
    use super::super::Bdd;
    use super::*;
    use proptest::prelude::*;

    const N: u32 = 8;

    /// A random function: a fold of the operations over literals and the seeds.
    fn build(bm: &BddManager, ops: &[(u8, u32, bool)]) -> Bdd {
        let mut f = bm.f();
        for &(op, v, neg) in ops {
            let lit = if neg {
                bm.not_var(v % N)
            } else {
                bm.var(v % N)
            }
            .unwrap();
            f = match op % 4 {
                0 => f.and(&lit),
                1 => f.or(&lit),
                2 => f.xor(&lit),
                _ => f.iff(&lit),
            }
            .unwrap();
        }
        f
    }

    fn table(f: &Bdd) -> Vec<bool> {
        (0..1u32 << N)
            .map(|x| f.eval(&(0..N).map(|v| (v, x >> v & 1 == 1)).collect::<Vec<_>>()))
            .collect()
    }

    fn add_table(f: &super::super::Add) -> Vec<f64> {
        (0..1u32 << N)
            .map(|x| f.eval(&|v| x >> v & 1 == 1))
            .collect()
    }

    fn method(i: u8) -> ReorderMethod {
        [
            ReorderMethod::Sift,
            ReorderMethod::GroupSift,
            ReorderMethod::Window2,
            ReorderMethod::Window3,
            ReorderMethod::Converge,
            ReorderMethod::Exact,
        ][i as usize % 6]
    }

    fn job(blocks: &[Vec<u32>], method: ReorderMethod) -> ReorderJob<'_> {
        ReorderJob {
            blocks,
            method,
            max_growth: 1.2,
            time_limit: None,
            max_blocks: None,
            collected: false,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn reordering_keeps_every_truth_table(
            fs in proptest::collection::vec(proptest::collection::vec((0u8..4, 0u32..N, any::<bool>()), 1..24), 1..4),
            perm in Just((0..N).collect::<Vec<u32>>()).prop_shuffle(),
            m in 0u8..6,
        ) {
            let bm = BddManager::new(1 << 12, 1 << 10, 1);
            let am = AddManager::new(1 << 12, 1 << 10, 1 << 10);
            bm.add_vars(N);
            am.add_vars(N);
            let funcs: Vec<Bdd> = fs.iter().map(|ops| build(&bm, ops)).collect();
            let adds: Vec<_> = funcs.iter().map(|f| am.from_bdd(f).unwrap()).collect();
            let before: Vec<Vec<bool>> = funcs.iter().map(table).collect();
            let add_before: Vec<Vec<f64>> = adds.iter().map(add_table).collect();
            // A random order set directly, then a search over pairs (bits 2i, 2i+1 as a
            // current bit and its copy).
            bm.set_order(&perm);
            am.set_order(&perm);
            prop_assert_eq!(bm.order(), perm.clone());
            for (f, t) in funcs.iter().zip(&before) {
                prop_assert_eq!(&table(f), t);
            }
            let blocks: Vec<Vec<u32>> = (0..N / 2).map(|i| vec![2 * i, 2 * i + 1]).collect();
            let s = reorder(&bm, &am, &job(&blocks, method(m)), &|| false).unwrap();
            prop_assert!(s.nodes_after <= s.nodes_before, "{:?}", s);
            let order = bm.order();
            prop_assert_eq!(am.order(), order.clone());
            // Each block together, unless the order was left as it was.
            if order != perm {
                for i in 0..N / 2 {
                    let at = order.iter().position(|&v| v == 2 * i).unwrap();
                    prop_assert_eq!(order[at + 1], 2 * i + 1, "block {} split in {:?}", i, order);
                }
            }
            for (f, t) in funcs.iter().zip(&before) {
                prop_assert_eq!(&table(f), t);
            }
            for (f, t) in adds.iter().zip(&add_before) {
                prop_assert_eq!(&add_table(f), t);
            }
            // New functions made after the reordering mean what they meant before.
            let again: Vec<Vec<bool>> = fs.iter().map(|ops| table(&build(&bm, ops))).collect();
            prop_assert_eq!(again, before);
        }
    }

    #[test]
    fn sifting_finds_the_interleaved_order_of_an_equality() {
        // x_i <-> y_i for i < 4 with all x above all y has 3 * 2^4 - ... nodes (exponential);
        // interleaved it has 3 per pair. Blocks of one variable each.
        let (bm, am, f) = equality_of_halves();
        let blocks: Vec<Vec<u32>> = (0..8).map(|v| vec![v]).collect();
        let before = f.node_count();
        let j = ReorderJob {
            max_growth: 2.0,
            ..job(&blocks, ReorderMethod::Converge)
        };
        let s = reorder(&bm, &am, &j, &|| false).unwrap();
        assert!(before > 40, "{before}");
        assert_eq!(f.node_count(), 3 * 4 + 2, "{s:?} {:?}", bm.order());
    }

    #[test]
    fn a_stop_ends_the_search_with_the_best_order_set() {
        let bm = BddManager::new(1 << 12, 1 << 10, 1);
        let am = AddManager::new(1 << 12, 1 << 10, 1 << 10);
        bm.add_vars(4);
        am.add_vars(4);
        let f = bm.var(0).unwrap().and(&bm.var(3).unwrap()).unwrap();
        let t = table_n(&f, 4);
        let blocks: Vec<Vec<u32>> = (0..4).map(|v| vec![v]).collect();
        let r = reorder(&bm, &am, &job(&blocks, ReorderMethod::Sift), &|| true);
        assert_eq!(r, Err(DdError::Interrupted));
        assert_eq!(table_n(&f, 4), t);
        assert_eq!(bm.order(), am.order());
    }

    #[test]
    fn the_exact_minimum_is_no_larger_than_any_order_of_the_blocks() {
        // Three pairs (x_i, y_i) as blocks of one function mixing them unevenly; every one
        // of the 6 block orders set by hand, the exact search must match the smallest.
        let bm = BddManager::new(1 << 12, 1 << 10, 1);
        let am = AddManager::new(1 << 12, 1 << 10, 1 << 10);
        bm.add_vars(6);
        am.add_vars(6);
        let v = |i| bm.var(i).unwrap();
        let f = v(0)
            .xor(&v(3))
            .unwrap()
            .and(&v(1).iff(&v(5)).unwrap())
            .unwrap()
            .or(&v(2).and(&v(4)).unwrap())
            .unwrap();
        let t = table_n(&f, 6);
        let blocks: Vec<Vec<u32>> = vec![vec![0, 1], vec![2, 3], vec![4, 5]];
        let perms = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let mut least = usize::MAX;
        for p in perms {
            let order: Vec<u32> = p.iter().flat_map(|&b| blocks[b].clone()).collect();
            bm.set_order(&order);
            least = least.min(f.node_count());
        }
        bm.set_order(&[4, 5, 2, 3, 0, 1]);
        am.set_order(&[4, 5, 2, 3, 0, 1]);
        let s = reorder(&bm, &am, &job(&blocks, ReorderMethod::Exact), &|| false).unwrap();
        assert_eq!(f.node_count(), least, "{s:?} {:?}", bm.order());
        assert_eq!(table_n(&f, 6), t);
        // Too many blocks is an error naming the limit.
        let many: Vec<Vec<u32>> = (0..EXACT_MAX_BLOCKS as u32 + 1).map(|v| vec![v]).collect();
        let r = reorder(&bm, &am, &job(&many, ReorderMethod::Exact), &|| false);
        assert!(matches!(r, Err(DdError::ExactTooLarge { .. })), "{r:?}");
    }

    #[test]
    fn a_time_limit_ends_the_search_normally_with_the_best_order() {
        let (bm, am, f) = equality_of_halves();
        let t = table_n(&f, 8);
        let blocks: Vec<Vec<u32>> = (0..8).map(|v| vec![v]).collect();
        let j = ReorderJob {
            time_limit: Some(0.0),
            ..job(&blocks, ReorderMethod::Converge)
        };
        let s = reorder(&bm, &am, &j, &|| false).unwrap();
        assert!(s.cut, "{s:?}");
        assert!(s.nodes_after <= s.nodes_before, "{s:?}");
        assert_eq!(table_n(&f, 8), t);
        assert_eq!(bm.order(), am.order());
    }

    /// `x_i <-> y_i` for `i < 4`, the x variables 0..4 above the y variables 4..8.
    fn equality_of_halves() -> (BddManager, AddManager, Bdd) {
        let bm = BddManager::new(1 << 12, 1 << 10, 1);
        let am = AddManager::new(1 << 12, 1 << 10, 1 << 10);
        bm.add_vars(8);
        am.add_vars(8);
        let mut f = bm.t();
        for i in 0..4 {
            f = f
                .and(&bm.var(i).unwrap().iff(&bm.var(4 + i).unwrap()).unwrap())
                .unwrap();
        }
        (bm, am, f)
    }

    fn table_n(f: &Bdd, n: u32) -> Vec<bool> {
        (0..1u32 << n)
            .map(|x| f.eval(&(0..n).map(|v| (v, x >> v & 1 == 1)).collect::<Vec<_>>()))
            .collect()
    }
}
