//! Hybrid decision diagrams (PRISM's HDDs, Parker 2002): an ADD over two numbered
//! dimensions (rows and columns, each numbered by an [`Odd`]) converted once into a
//! compact node graph with the ODD offsets on its edges, so that a matrix-vector product
//! is one walk of the graph per sweep without touching the decision-diagram manager.
//!
//! Paths that leave the ODDs' sets or end in 0 are dropped, and chains of nodes with one
//! remaining child are collapsed into one edge carrying the summed offsets, so every inner
//! node has two children and a walk visits fewer than two nodes per entry. Nodes are
//! shared wherever the ADD and both ODDs share a sub-function, which is what keeps an HDD
//! smaller than the sparse rows it stands for on structured models. Written here because
//! no decision-diagram crate offers it.

use oxidd::mtbdd::terminal::F64;
use oxidd::{Function, LevelNo, Manager};
use rustc_hash::FxHashMap;

use super::edges::{id, view, View};
use super::odd::{OddNode, EMPTY};
use super::{Add, DdError, Odd};

/// Marks an edge to a leaf (the rest of `to` indexes `leaves`).
const LEAF_BIT: u32 = 1 << 31;
/// Marks an edge to a flat list of entries (the rest of `to` indexes `list_start`).
const LIST_BIT: u32 = 1 << 30;
/// Sub-diagrams with at most this many entries are stored as flat lists (PRISM's hybrid
/// engine does the same below a level): a loop over a list is cheaper than a walk.
const LIST_MAX: u64 = 32;

#[derive(Clone, Copy, Debug)]
struct Edge {
    to: u32,
    row: u32,
    col: u32,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    els: Edge,
    then: Edge,
}

/// A matrix stored as a hybrid decision diagram; see the module documentation.
#[derive(Clone, Debug)]
pub struct Hdd {
    nodes: Vec<Node>,
    leaves: Vec<f64>,
    /// List `i` is `items[list_start[i]..list_start[i + 1]]`: (row, column, value)
    /// relative to the edge that reaches it.
    list_start: Vec<u32>,
    items: Vec<(u32, u32, f64)>,
    root: Option<Edge>,
    /// The number of entries of the matrix.
    entries: u64,
}

impl Hdd {
    /// The number of non-zero entries of the matrix it stands for.
    pub fn num_entries(&self) -> u64 {
        self.entries
    }

    /// Inner nodes and list entries, the measure of its memory (24 and 16 bytes each).
    pub fn size(&self) -> usize {
        self.nodes.len() + self.items.len()
    }

    /// Calls `f(row, col, value)` for every entry.
    pub fn for_each<F: FnMut(u32, u32, f64)>(&self, f: &mut F) {
        if let Some(e) = self.root {
            self.for_each_from(e, f);
        }
    }

    /// The entries below `e`, relative to it.
    fn for_each_from<F: FnMut(u32, u32, f64)>(&self, e: Edge, f: &mut F) {
        fn rec<F: FnMut(u32, u32, f64)>(h: &Hdd, e: Edge, r: u32, c: u32, f: &mut F) {
            let (r, c) = (r + e.row, c + e.col);
            if e.to & LEAF_BIT != 0 {
                f(r, c, h.leaves[(e.to & !LEAF_BIT) as usize]);
            } else if e.to & LIST_BIT != 0 {
                let i = (e.to & !LIST_BIT) as usize;
                let range = h.list_start[i] as usize..h.list_start[i + 1] as usize;
                for &(dr, dc, v) in &h.items[range] {
                    f(r + dr, c + dc, v);
                }
            } else {
                let n = h.nodes[e.to as usize];
                rec(h, n.els, r, c, f);
                rec(h, n.then, r, c, f);
            }
        }
        rec(self, e, 0, 0, f);
    }
}

impl Hdd {
    /// Replaces every edge (from a node that stays, or the root) to a sub-diagram of at
    /// most [`LIST_MAX`] entries by an edge to a flat list of them, one list per distinct
    /// sub-diagram. Nodes are numbered children first, so counts go up in one pass.
    fn flatten_small(&mut self) {
        let count_of = |count: &[u64], e: Edge| -> u64 {
            if e.to & LEAF_BIT != 0 {
                1
            } else {
                count[e.to as usize]
            }
        };
        let mut count = vec![0u64; self.nodes.len()];
        for i in 0..self.nodes.len() {
            let n = self.nodes[i];
            count[i] = count_of(&count, n.els).saturating_add(count_of(&count, n.then));
        }
        let small = |e: Edge| e.to & LEAF_BIT == 0 && count[e.to as usize] <= LIST_MAX;
        let mut list_of: FxHashMap<u32, u32> = FxHashMap::default();
        let mut buf = Vec::new();
        let mut redirect = |h: &mut Hdd, e: Edge| -> Edge {
            if !small(e) {
                return e;
            }
            let i = *list_of.entry(e.to).or_insert_with(|| {
                buf.clear();
                h.for_each_from(
                    Edge {
                        to: e.to,
                        row: 0,
                        col: 0,
                    },
                    &mut |r, c, v| buf.push((r, c, v)),
                );
                h.items.extend_from_slice(&buf);
                h.list_start.push(h.items.len() as u32);
                (h.list_start.len() - 2) as u32
            });
            Edge {
                to: i | LIST_BIT,
                ..e
            }
        };
        for (i, &c) in count.iter().enumerate() {
            if c > LIST_MAX {
                let n = self.nodes[i];
                let els = redirect(self, n.els);
                let then = redirect(self, n.then);
                self.nodes[i] = Node { els, then };
            }
        }
        if let Some(e) = self.root {
            self.root = Some(redirect(self, e));
            self.entries = count_of(&count, e);
        }
    }
}

impl Add {
    /// The HDD of this function as a matrix: rows numbered by `rows`, columns by `cols`
    /// (assignments outside their sets dropped). The function must depend on no other
    /// variables, and neither ODD may number more than `2^31` assignments.
    ///
    /// # Errors
    /// [`DdError::Support`] on another variable or a numbering too large.
    pub fn to_hdd(&self, rows: &Odd, cols: &Odd) -> Result<Hdd, DdError> {
        if rows.len() >= u64::from(LEAF_BIT) || cols.len() >= u64::from(LEAF_BIT) {
            return Err(DdError::Support);
        }
        if rows.is_empty() || cols.is_empty() {
            return Ok(Hdd {
                nodes: Vec::new(),
                leaves: Vec::new(),
                list_start: vec![0],
                items: Vec::new(),
                root: None,
                entries: 0,
            });
        }
        self.0.with_manager_shared(|am, e| {
            // Every variable of both dimensions by level: (level, dimension).
            let mut order: Vec<(LevelNo, usize)> = rows
                .levels
                .iter()
                .map(|&l| (l, 0))
                .chain(cols.levels.iter().map(|&l| (l, 1)))
                .collect();
            order.sort_unstable();
            struct Build<'b> {
                order: &'b [(LevelNo, usize)],
                odds: [&'b [OddNode]; 2],
                nodes: Vec<Node>,
                leaves: Vec<f64>,
                leaf_of: FxHashMap<u64, u32>,
                memo: FxHashMap<(usize, usize, u32, u32), Option<Edge>>,
            }
            fn rec<M>(
                am: &M,
                e: oxidd_core::util::Ref<'_, M::Edge>,
                k: usize,
                at: [u32; 2],
                b: &mut Build<'_>,
            ) -> Result<Option<Edge>, DdError>
            where
                M: Manager<Terminal = F64>,
                M::InnerNode: oxidd::HasLevel,
            {
                let v = view(am, e);
                if let View::Terminal(t) = &v {
                    if f64::from(*t) == 0.0 {
                        return Ok(None);
                    }
                }
                if k == b.order.len() {
                    let View::Terminal(t) = v else {
                        return Err(DdError::Support);
                    };
                    let x = f64::from(t);
                    let next = b.leaves.len() as u32;
                    let i = *b.leaf_of.entry(x.to_bits()).or_insert(next);
                    if i == next {
                        b.leaves.push(x);
                    }
                    return Ok(Some(Edge {
                        to: i | LEAF_BIT,
                        row: 0,
                        col: 0,
                    }));
                }
                let key = (id(e), k, at[0], at[1]);
                if let Some(&r) = b.memo.get(&key) {
                    return Ok(r);
                }
                let (lvl, d) = b.order[k];
                let (t, el) = match v {
                    View::Inner { level, .. } if level < lvl => return Err(DdError::Support),
                    View::Inner { level, then, els } if level == lvl => (then, els),
                    _ => (e, e),
                };
                let n = b.odds[d][at[d] as usize];
                let child = |node: u32, edge, b: &mut Build<'_>| {
                    if node == EMPTY {
                        return Ok(None);
                    }
                    let mut at2 = at;
                    at2[d] = node;
                    rec(am, edge, k + 1, at2, b)
                };
                let lo = child(n.els, el, b)?;
                let hi = child(n.then, t, b)?.map(|mut x: Edge| {
                    // The then-branch starts after the else-branch's assignments.
                    if d == 0 {
                        x.row += n.else_count as u32;
                    } else {
                        x.col += n.else_count as u32;
                    }
                    x
                });
                let r = match (lo, hi) {
                    (None, x) | (x, None) => x,
                    (Some(els), Some(then)) => {
                        b.nodes.push(Node { els, then });
                        Some(Edge {
                            to: (b.nodes.len() - 1) as u32,
                            row: 0,
                            col: 0,
                        })
                    }
                };
                b.memo.insert(key, r);
                Ok(r)
            }
            let mut b = Build {
                order: &order,
                odds: [&rows.nodes, &cols.nodes],
                nodes: Vec::new(),
                leaves: Vec::new(),
                leaf_of: FxHashMap::default(),
                memo: FxHashMap::default(),
            };
            let root = rec(am, e, 0, [rows.root, cols.root], &mut b)?;
            if b.nodes.len() >= LIST_BIT as usize {
                return Err(DdError::OutOfMemory);
            }
            let mut h = Hdd {
                nodes: b.nodes,
                leaves: b.leaves,
                list_start: vec![0],
                items: Vec::new(),
                root,
                entries: 0,
            };
            h.flatten_small();
            Ok(h)
        })
    }
}
