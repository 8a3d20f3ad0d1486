//! Moore partition refinement over the symbolic alphabet. Each round relabels the leaves
//! of every state's atom diagram with the successor's current block and reduces the
//! result in one shared unique table, so two states get the same signature exactly when
//! they have the same block and, for every letter, successors in the same block. (The
//! relabel-and-reduce table is written here because no crate offers a decision diagram
//! with arbitrary integer leaves that can be rebuilt per round this cheaply.)

use rustc_hash::FxHashMap as HashMap;

use super::build::{AtomDag, Child, RawDfa};

/// Identifier in a round's unique table: leaves are block numbers, inner nodes start at
/// `INNER`.
const INNER: u64 = 1 << 40;

/// One round's reduced diagrams.
pub(crate) struct Reduced {
    /// (atom, then, else) of each inner node `INNER + k`.
    pub nodes: Vec<(u32, u64, u64)>,
    unique: HashMap<(u32, u64, u64), u64>,
}

impl Reduced {
    /// An empty table.
    pub fn new() -> Self {
        Reduced {
            nodes: Vec::new(),
            unique: HashMap::default(),
        }
    }

    fn mk(&mut self, var: u32, hi: u64, lo: u64) -> u64 {
        if hi == lo {
            return hi;
        }
        if let Some(&id) = self.unique.get(&(var, hi, lo)) {
            return id;
        }
        let id = INNER + self.nodes.len() as u64;
        self.nodes.push((var, hi, lo));
        self.unique.insert((var, hi, lo), id);
        id
    }

    /// The reduced diagram of `dag` with leaf `s` relabelled `block[s]`.
    pub fn relabel(&mut self, dag: &AtomDag, block: &[u32]) -> u64 {
        let mut ids = Vec::with_capacity(dag.nodes.len());
        let get = |c: Child, ids: &Vec<u64>| match c {
            Child::Leaf(s) => u64::from(block[s as usize]),
            Child::Node(k) => ids[k as usize],
        };
        for &(v, h, l) in &dag.nodes {
            let (h, l) = (get(h, &ids), get(l, &ids));
            ids.push(self.mk(v, h, l));
        }
        get(dag.root.expect("a built state has a root"), &ids)
    }

    /// The paths of the diagram rooted at `id`: each (positive atoms, negative atoms,
    /// leaf block), disjoint and covering.
    pub fn paths(&self, id: u64, pos: u64, neg: u64, out: &mut Vec<(u64, u64, u32)>) {
        if id < INNER {
            out.push((pos, neg, id as u32));
            return;
        }
        let (v, h, l) = self.nodes[(id - INNER) as usize];
        self.paths(h, pos | 1 << v, neg, out);
        self.paths(l, pos, neg | 1 << v, out);
    }
}

/// The coarsest partition of the states that respects acceptance and transitions: the
/// block of each state and the number of blocks.
pub(crate) fn refine(dags: &[AtomDag], accepting: &[bool]) -> (Vec<u32>, u32) {
    let n = dags.len();
    let mut block: Vec<u32> = vec![0; n];
    let mut count = {
        let mut ids: HashMap<bool, u32> = HashMap::default();
        for s in 0..n {
            let k = ids.len() as u32;
            block[s] = *ids.entry(accepting[s]).or_insert(k);
        }
        ids.len() as u32
    };
    loop {
        let mut table = Reduced::new();
        let mut sig: HashMap<(u32, u64), u32> = HashMap::default();
        let mut next = vec![0u32; n];
        for s in 0..n {
            let root = table.relabel(&dags[s], &block);
            let k = sig.len() as u32;
            next[s] = *sig.entry((block[s], root)).or_insert(k);
        }
        let new_count = sig.len() as u32;
        block = next;
        if new_count == count {
            return (block, count);
        }
        count = new_count;
    }
}

/// The minimal automaton of `raw`, states numbered breadth-first from the initial one.
pub(crate) fn minimal(raw: &RawDfa) -> RawDfa {
    let (block, count) = refine(&raw.dags, &raw.accepting);
    let count = count as usize;
    // Breadth-first over blocks, from a representative of each.
    let mut rep = vec![usize::MAX; count];
    for (s, &b) in block.iter().enumerate() {
        if rep[b as usize] == usize::MAX {
            rep[b as usize] = s;
        }
    }
    let mut number = vec![u32::MAX; count];
    let mut order: Vec<usize> = vec![block[0] as usize];
    number[block[0] as usize] = 0;
    let mut dags = Vec::with_capacity(count);
    let mut accepting = Vec::with_capacity(count);
    let mut next = 0;
    while next < order.len() {
        let s = rep[order[next]];
        let src = &raw.dags[s];
        // Copy the representative's diagram with its leaves renamed to block numbers.
        let mut dag = AtomDag {
            nodes: Vec::with_capacity(src.nodes.len()),
            root: None,
        };
        let mut rename = |c: Child, order: &mut Vec<usize>| match c {
            Child::Node(k) => Child::Node(k),
            Child::Leaf(t) => {
                let b = block[t as usize] as usize;
                if number[b] == u32::MAX {
                    number[b] = order.len() as u32;
                    order.push(b);
                }
                Child::Leaf(number[b])
            }
        };
        for &(v, h, l) in &src.nodes {
            let h = rename(h, &mut order);
            let l = rename(l, &mut order);
            dag.nodes.push((v, h, l));
        }
        dag.root = Some(rename(
            src.root.expect("a built state has a root"),
            &mut order,
        ));
        dags.push(dag);
        accepting.push(raw.accepting[s]);
        next += 1;
    }
    RawDfa { dags, accepting }
}
