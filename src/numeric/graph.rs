//! Graph structure of a [`System`]: strongly connected components in topological order
//! and maximal end components (of any [`ChoiceGraph`]: a stored system, or a [`Skeleton`]
//! of successors read from a streamed one); and the breadth-first order of any graph
//! given by its successors (the states a policy or strategy visits).

use super::System;

/// Takes one `(row, item)` pair ([`Rows::from_pairs`]).
pub type Push<'a> = &'a mut dyn FnMut(u32, u32);

/// Lists of items per row in compressed form (`item[start[r]..start[r + 1]]`), built
/// from `(row, item)` pairs in two passes over them (count, then place), with no vector
/// per row: the predecessor lists of the numeric core, which as one `Vec` per state took
/// a tenth of temporal4's solve in allocation. `pairs` is called twice and must give the
/// same pairs both times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rows {
    start: Vec<usize>,
    item: Vec<u32>,
}

impl Rows {
    /// The rows `0..n` of the pairs `pairs(push)` pushes, each row's items in the order
    /// they were pushed.
    pub fn from_pairs(n: usize, pairs: &dyn Fn(Push<'_>)) -> Rows {
        let mut start = vec![0usize; n + 1];
        pairs(&mut |r, _| start[r as usize + 1] += 1);
        for r in 0..n {
            start[r + 1] += start[r];
        }
        let mut fill = start[..n].to_vec();
        let mut item = vec![0u32; start[n]];
        pairs(&mut |r, x| {
            let at = &mut fill[r as usize];
            item[*at] = x;
            *at += 1;
        });
        Rows { start, item }
    }

    /// The items of row `r`.
    pub fn of(&self, r: usize) -> &[u32] {
        &self.item[self.start[r]..self.start[r + 1]]
    }

    /// The lists as they are stored: row `r`'s items are `item[start[r]..start[r + 1]]`.
    pub fn into_parts(self) -> (Vec<usize>, Vec<u32>) {
        (self.start, self.item)
    }
}

/// The states reachable from `start` in breadth-first order, over `n` states whose
/// successors `succ` appends (in the order they are visited).
pub fn breadth_first(
    n: usize,
    start: usize,
    succ: &mut dyn FnMut(usize, &mut Vec<usize>),
) -> Vec<usize> {
    let mut seen = vec![false; n];
    seen[start] = true;
    let mut order = vec![start];
    let mut buf = Vec::new();
    let mut i = 0;
    while i < order.len() {
        buf.clear();
        succ(order[i], &mut buf);
        for &t in &buf {
            if !seen[t] {
                seen[t] = true;
                order.push(t);
            }
        }
        i += 1;
    }
    order
}

/// Strongly connected components of the graph on the `alive` states with the successors
/// `succ` gives (iterative Tarjan). Components come sinks first: every component a state
/// of component `i` reaches is listed before `i` (the order in which to solve them).
pub fn sccs(
    n: usize,
    alive: &dyn Fn(usize) -> bool,
    succ: &dyn Fn(usize, &mut Vec<u32>),
) -> Vec<Vec<u32>> {
    let mut index = vec![u32::MAX; n];
    let mut low = vec![0u32; n];
    let mut on = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut out = Vec::new();
    let mut counter = 0u32;
    // The frames of the depth-first search share one stack of successors: a frame's are
    // `edges[start..end]`, pushed when it is entered and dropped when it returns.
    let mut edges: Vec<u32> = Vec::new();
    let enter = |s: usize, edges: &mut Vec<u32>| -> (usize, usize) {
        let start = edges.len();
        succ(s, edges);
        let mut k = start;
        for i in start..edges.len() {
            if alive(edges[i] as usize) {
                edges[k] = edges[i];
                k += 1;
            }
        }
        edges.truncate(k);
        (start, k)
    };
    for root in 0..n {
        if !alive(root) || index[root] != u32::MAX {
            continue;
        }
        let (a, b) = enter(root, &mut edges);
        // (state, next successor, end of its successors)
        let mut call: Vec<(u32, usize, usize)> = vec![(root as u32, a, b)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root as u32);
        on[root] = true;
        while let Some(&mut (v, ref mut i, end)) = call.last_mut() {
            if *i < end {
                let w = edges[*i] as usize;
                *i += 1;
                if index[w] == u32::MAX {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w as u32);
                    on[w] = true;
                    let (a, b) = enter(w, &mut edges);
                    call.push((w as u32, a, b));
                } else if on[w] {
                    let v = v as usize;
                    low[v] = low[v].min(index[w]);
                }
            } else {
                let v = v as usize;
                call.pop();
                if let Some(&(p, _, pend)) = call.last() {
                    let p = p as usize;
                    low[p] = low[p].min(low[v]);
                    edges.truncate(pend);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    loop {
                        let w = stack.pop().expect("Tarjan stack holds the component");
                        on[w as usize] = false;
                        comp.push(w);
                        if w as usize == v {
                            break;
                        }
                    }
                    out.push(comp);
                }
            }
        }
        edges.clear();
    }
    out
}

/// A maximal end component: its states and the choices that leave it.
#[derive(Clone, Debug, PartialEq)]
pub struct EndComponent {
    /// States, sorted.
    pub states: Vec<u32>,
    /// (state, choice) of the choices of its states that leave it with positive
    /// probability.
    pub exits: Vec<(u32, u32)>,
}

/// The end component of each of `n` states (its index in `ecs`; `u32::MAX` outside
/// every one).
pub fn component_of(n: usize, ecs: &[EndComponent]) -> Vec<u32> {
    let mut of = vec![u32::MAX; n];
    for (i, ec) in ecs.iter().enumerate() {
        for &s in &ec.states {
            of[s as usize] = i as u32;
        }
    }
    of
}

/// The graph of a system of [`System`]'s form as the end-component search reads it: the
/// choices of each state, a state's shared successors and each choice's own, and whether
/// either part also leaves the graph (moves to a decided state).
pub trait ChoiceGraph {
    /// Number of states.
    fn num_states(&self) -> usize;
    /// Number of choices.
    fn num_choices(&self) -> usize;
    /// The choices of state `s`.
    fn choices(&self, s: usize) -> std::ops::Range<usize>;
    /// The successors of state `s`'s shared part.
    fn shared_succ(&self, s: usize) -> &[u32];
    /// The successors of choice `c`'s own part.
    fn own_succ(&self, c: usize) -> &[u32];
    /// Whether state `s`'s shared part leaves the graph with positive probability.
    fn shared_leaves(&self, s: usize) -> bool;
    /// Whether choice `c`'s own part leaves the graph with positive probability.
    fn own_leaves(&self, c: usize) -> bool;
}

impl ChoiceGraph for System {
    fn num_states(&self) -> usize {
        System::num_states(self)
    }
    fn num_choices(&self) -> usize {
        System::num_choices(self)
    }
    fn choices(&self, s: usize) -> std::ops::Range<usize> {
        System::choices(self, s)
    }
    fn shared_succ(&self, s: usize) -> &[u32] {
        &self.sh_col[self.sh_start[s]..self.sh_start[s + 1]]
    }
    fn own_succ(&self, c: usize) -> &[u32] {
        &self.own.succ[self.own.col_start[c]..self.own.col_start[c + 1]]
    }
    fn shared_leaves(&self, s: usize) -> bool {
        self.sh_exits(s)
    }
    fn own_leaves(&self, c: usize) -> bool {
        self.own_exits(c)
    }
}

/// A [`ChoiceGraph`] without probabilities: what the hybrid solver reads from its streamed
/// rows to search for end components (the numeric core's search instead of BDD fixpoints).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skeleton {
    /// The choices of state `s` are `first[s]..first[s + 1]`.
    first: Vec<usize>,
    shared: Rows,
    own: Rows,
    sh_leaves: Vec<bool>,
    own_leaves: Vec<bool>,
}

impl Skeleton {
    /// The graph on `sh_leaves.len()` states whose choices are numbered state by state
    /// (state `s`'s are `first[s]..first[s + 1]`), with the successors the
    /// `(state, successor)` pairs of `shared` and the `(choice, successor)` pairs of `own`
    /// give (each called twice, giving the same pairs: [`Rows::from_pairs`]). The two
    /// parts are read on two threads.
    pub fn new(
        first: Vec<usize>,
        sh_leaves: Vec<bool>,
        own_leaves: Vec<bool>,
        shared: &(dyn Fn(Push<'_>) + Sync),
        own: &(dyn Fn(Push<'_>) + Sync),
    ) -> Skeleton {
        let (n, k) = (sh_leaves.len(), own_leaves.len());
        let (shared, own) = std::thread::scope(|sc| {
            let h = sc.spawn(|| Rows::from_pairs(n, shared));
            let own = Rows::from_pairs(k, own);
            (
                h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
                own,
            )
        });
        Skeleton {
            first,
            shared,
            own,
            sh_leaves,
            own_leaves,
        }
    }
}

impl ChoiceGraph for Skeleton {
    fn num_states(&self) -> usize {
        self.sh_leaves.len()
    }
    fn num_choices(&self) -> usize {
        self.own_leaves.len()
    }
    fn choices(&self, s: usize) -> std::ops::Range<usize> {
        self.first[s]..self.first[s + 1]
    }
    fn shared_succ(&self, s: usize) -> &[u32] {
        self.shared.of(s)
    }
    fn own_succ(&self, c: usize) -> &[u32] {
        self.own.of(c)
    }
    fn shared_leaves(&self, s: usize) -> bool {
        self.sh_leaves[s]
    }
    fn own_leaves(&self, c: usize) -> bool {
        self.own_leaves[c]
    }
}

/// The maximal end components among the states in `region` (de Alfaro's refinement: keep
/// the choices that stay inside the current candidate set, split it into strongly
/// connected components, repeat until nothing changes). An end component may stay inside
/// forever, so upper bounds do not converge there without deflation.
pub fn maximal_end_components<G: ChoiceGraph>(g: &G, region: &[bool]) -> Vec<EndComponent> {
    maximal_end_components_among(g, region, &|_| true)
}

/// The maximal end components among the states in `region` using only the choices
/// `usable` admits (the others count as leaving, so they are among the exits): the
/// stochastic game's solver asks for the end components in which the adversary's
/// optimal answer keeps play going ([`super::game`]).
pub fn maximal_end_components_among<G: ChoiceGraph>(
    g: &G,
    region: &[bool],
    usable: &dyn Fn(usize) -> bool,
) -> Vec<EndComponent> {
    let n = g.num_states();
    let mut comp: Vec<u32> = (0..n)
        .map(|s| if region[s] { 0 } else { u32::MAX })
        .collect();
    let mut allowed = vec![false; g.num_choices()];
    loop {
        let mut changed = false;
        for s in 0..n {
            let own = comp[s];
            if own == u32::MAX {
                continue;
            }
            let inside = |succ: &[u32]| succ.iter().all(|&t| comp[t as usize] == own);
            // The shared part is every choice's: when it leaves, no choice stays.
            let shared_stays = !g.shared_leaves(s) && inside(g.shared_succ(s));
            let mut any = false;
            for c in g.choices(s) {
                let stay = shared_stays && usable(c) && !g.own_leaves(c) && inside(g.own_succ(c));
                allowed[c] = stay;
                any |= stay;
            }
            if !any {
                comp[s] = u32::MAX;
                changed = true;
            }
        }
        let parts = sccs(n, &|s| comp[s] != u32::MAX, &|s, out| {
            let mut shared = false;
            for c in g.choices(s) {
                if allowed[c] {
                    if !shared {
                        out.extend_from_slice(g.shared_succ(s));
                        shared = true;
                    }
                    out.extend_from_slice(g.own_succ(c));
                }
            }
        });
        // A candidate set that splits changes the partition.
        let mut first_of = rustc_hash::FxHashMap::<u32, u32>::default();
        for p in &parts {
            let old = comp[p[0] as usize];
            if first_of.insert(old, 0).is_some() {
                changed = true;
            }
        }
        for (i, p) in parts.iter().enumerate() {
            for &s in p {
                comp[s as usize] = i as u32;
            }
        }
        if !changed {
            break;
        }
    }
    let mut by: rustc_hash::FxHashMap<u32, Vec<u32>> = rustc_hash::FxHashMap::default();
    for (s, &c) in comp.iter().enumerate() {
        if c != u32::MAX {
            by.entry(c).or_default().push(s as u32);
        }
    }
    let mut out: Vec<EndComponent> = by
        .into_values()
        .filter(|states| {
            states
                .iter()
                .any(|&s| g.choices(s as usize).any(|c| allowed[c]))
        })
        .map(|mut states| {
            states.sort_unstable();
            let exits = states
                .iter()
                .flat_map(|&s| {
                    g.choices(s as usize)
                        .filter(|&c| !allowed[c])
                        .map(move |c| (s, c as u32))
                })
                .collect();
            EndComponent { states, exits }
        })
        .collect();
    out.sort_by_key(|e| e.states[0]);
    out
}
