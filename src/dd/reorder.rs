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
        }
    }

    /// Whether the method moves whole meta-variables rather than bits.
    pub fn groups(self) -> bool {
        self == ReorderMethod::GroupSift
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
}

/// The manager a search works on: its variable order read and set, its live nodes counted.
trait Ordered {
    fn order(&self) -> Vec<u32>;
    fn set_order(&mut self, order: &[u32]);
    fn live(&self) -> usize;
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

/// Reorders the BDD manager by `method` over `blocks` (every variable in exactly one block;
/// a block's variables stay together in the order given), then moves the ADD manager to the
/// same order, as the bridges between them work level by level. `max_growth` ends a sift
/// direction once the nodes pass that factor of the best count seen (CUDD's `maxGrowth`,
/// 1.2 there). `stop` is asked between moves; when it says so, the best order found so far
/// is set and [`DdError::Interrupted`] returned.
///
/// # Errors
/// [`DdError::Interrupted`].
pub fn reorder(
    bm: &BddManager,
    am: &AddManager,
    blocks: &[Vec<u32>],
    method: ReorderMethod,
    max_growth: f64,
    stop: &dyn Fn() -> bool,
) -> Result<ReorderStats, DdError> {
    let start = Instant::now();
    bm.gc();
    let result = bm.with_raw(|r| {
        r.with_manager_exclusive(|m| {
            m.reorder(|m| search(&mut Scope(m), blocks, method, max_growth, stop))
        })
    });
    am.gc();
    am.set_order(&bm.order());
    bm.gc();
    let (before, after, moves) = result?;
    Ok(ReorderStats {
        nodes_before: before,
        nodes_after: after,
        moves,
        time_s: start.elapsed().as_secs_f64(),
    })
}

/// The search of [`reorder`] on a manager in its reordering scope: (live nodes before,
/// after, moves), or [`DdError::Interrupted`] with the best order found set.
fn search(
    m: &mut dyn Ordered,
    blocks: &[Vec<u32>],
    method: ReorderMethod,
    max_growth: f64,
    stop: &dyn Fn() -> bool,
) -> Result<(usize, usize, u64), DdError> {
    let before = m.live();
    let original = m.order();
    let blocks = blocks_in_order(&*m, blocks);
    let mut search = Search {
        m,
        blocks,
        best: before,
        moves: 0,
        max_growth: max_growth.max(1.0),
        stop,
    };
    // The blocks brought together (where the order had them apart) are where the search
    // starts.
    let blocks_now = search.blocks.clone();
    let result = search.measure(&blocks_now).map(|c| search.best = c);
    let result = result.and_then(|()| match method {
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
    });
    if search.best > before || search.moves == 0 {
        // Bringing the blocks together cost more than the search saved (or the search was
        // stopped before its first move): the order as it was.
        search.m.set_order(&original);
    } else {
        search.apply();
    }
    let moves = search.moves;
    let after = search.m.live();
    result.map(|()| (before, after, moves))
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
    stop: &'a dyn Fn() -> bool,
}

impl Search<'_> {
    /// Moves the manager to `blocks` and returns its live nodes.
    fn measure(&mut self, blocks: &[Vec<u32>]) -> Result<usize, DdError> {
        if (self.stop)() {
            return Err(DdError::Interrupted);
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

    /// One sifting pass: every block, the one with the most variables first (a stand-in
    /// for CUDD's "largest level first" that needs no level sizes), moved to the nearer
    /// end, then to the other, and left where the count was lowest. Returns whether
    /// the pass saved nodes.
    fn sift_pass(&mut self) -> Result<bool, DdError> {
        let start = self.best;
        let mut todo: Vec<Vec<u32>> = self.blocks.clone();
        todo.sort_by_key(|b| std::cmp::Reverse(b.len()));
        for b in todo {
            let Some(mut at) = self.blocks.iter().position(|x| *x == b) else {
                continue;
            };
            let n = self.blocks.len();
            let mut cur = self.blocks.clone();
            let (mut best_at, mut best) = (at, self.best);
            // Towards the nearer end first, then back past the start to the other end.
            let dirs = if 2 * at < n { [-1isize, 1] } else { [1, -1] };
            for dir in dirs {
                loop {
                    let next = at as isize + dir;
                    if next < 0 || next as usize >= n {
                        break;
                    }
                    cur.swap(at, next as usize);
                    at = next as usize;
                    let c = self.measure(&cur)?;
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
        }
        Ok(self.best < start)
    }

    /// Window permutation: every window of `w` adjacent blocks tried in each order,
    /// passes from the top until one saves nothing.
    fn windows(&mut self, w: usize) -> Result<(), DdError> {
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
        ][i as usize % 5]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn reordering_keeps_every_truth_table(
            fs in proptest::collection::vec(proptest::collection::vec((0u8..4, 0u32..N, any::<bool>()), 1..24), 1..4),
            perm in Just((0..N).collect::<Vec<u32>>()).prop_shuffle(),
            m in 0u8..5,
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
            let s = reorder(&bm, &am, &blocks, method(m), 1.2, &|| false).unwrap();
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
        let blocks: Vec<Vec<u32>> = (0..8).map(|v| vec![v]).collect();
        let before = f.node_count();
        let s = reorder(&bm, &am, &blocks, ReorderMethod::Converge, 2.0, &|| false).unwrap();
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
        let t = table4(&f);
        let blocks: Vec<Vec<u32>> = (0..4).map(|v| vec![v]).collect();
        let r = reorder(&bm, &am, &blocks, ReorderMethod::Sift, 1.2, &|| true);
        assert_eq!(r, Err(DdError::Interrupted));
        assert_eq!(table4(&f), t);
        assert_eq!(bm.order(), am.order());
    }

    fn table4(f: &Bdd) -> Vec<bool> {
        (0..16u32)
            .map(|x| f.eval(&(0..4).map(|v| (v, x >> v & 1 == 1)).collect::<Vec<_>>()))
            .collect()
    }
}
