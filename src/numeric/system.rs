//! The equation system of maximal reachability on the undecided states, with each row's
//! shared part stored once.

use super::Sparse;

/// `x(s) = shared(s) . x + b(s) + max_c (own(c) . x + b(c))` over the undecided states
/// `0..n`: the shared part of a row is what every choice of the state has in common
/// (Eq. 1's human part: the same for every robot action), the own part what is left of
/// each choice (the robot's outcomes). `b` collects the probability of moving to a state
/// whose value is 1, `z` the probability of moving to a state whose value is 0 (kept, so
/// that a row's mass leaving the system is a sum of stored probabilities, never `1 -` the
/// mass staying: [`super::linear`] and the certificates of [`super::sound`] need it without
/// cancellation); a part with either positive leaves the system ([`System::sh_exits`],
/// [`System::own_exits`]), which end components need to know.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct System {
    /// State `s`'s shared entries are `sh_start[s]..sh_start[s+1]` of `sh_col`/`sh_prob`.
    pub sh_start: Vec<usize>,
    /// Shared entries: successor.
    pub sh_col: Vec<u32>,
    /// Shared entries: probability.
    pub sh_prob: Vec<f64>,
    /// Shared probability of moving to a value-1 state.
    pub sh_const: Vec<f64>,
    /// Shared probability of moving to a value-0 state.
    pub sh_zero: Vec<f64>,
    /// The choices of each state and their own entries.
    pub own: Sparse,
    /// Own probability of each choice of moving to a value-1 state.
    pub own_const: Vec<f64>,
    /// Own probability of each choice of moving to a value-0 state.
    pub own_zero: Vec<f64>,
}

impl System {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.sh_const.len()
    }

    /// Number of choices.
    pub fn num_choices(&self) -> usize {
        self.own_const.len()
    }

    /// Stored entries (shared and own), the measure of a sweep's work.
    pub fn num_entries(&self) -> usize {
        self.sh_col.len() + self.own.num_entries()
    }

    /// The choices of state `s`.
    pub fn choices(&self, s: usize) -> std::ops::Range<usize> {
        self.own.choices(s)
    }

    /// The shared entries of state `s`.
    pub fn shared(&self, s: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.sh_start[s]..self.sh_start[s + 1];
        self.sh_col[r.clone()]
            .iter()
            .map(|&t| t as usize)
            .zip(self.sh_prob[r].iter().copied())
    }

    /// `shared(s) . x + b(s)`.
    pub fn shared_value(&self, s: usize, x: &[f64]) -> f64 {
        let r = self.sh_start[s]..self.sh_start[s + 1];
        self.sh_const[s]
            + self.sh_col[r.clone()]
                .iter()
                .zip(&self.sh_prob[r])
                .map(|(&t, &p)| p * x[t as usize])
                .sum::<f64>()
    }

    /// `own(c) . x + b(c)`.
    pub fn own_value(&self, c: usize, x: &[f64]) -> f64 {
        self.own_const[c] + self.own.choice_value(c, x)
    }

    /// The value of choice `c` of state `s` under `x`.
    pub fn choice_value(&self, s: usize, c: usize, x: &[f64]) -> f64 {
        self.shared_value(s, x) + self.own_value(c, x)
    }

    /// The choice of `s` of the largest value under `x` (ties to the first; the first
    /// choice's number when `s` has none).
    pub fn best_choice(&self, s: usize, x: &[f64]) -> usize {
        self.choices(s)
            .max_by(|&a, &b| {
                self.own_value(a, x)
                    .total_cmp(&self.own_value(b, x))
                    .then(b.cmp(&a))
            })
            .unwrap_or(self.choices(s).start)
    }

    /// [`System::bellman`] under two vectors at once, in one pass over the row (each
    /// result the same to the bit as its own call): the verification sweeps of optimistic
    /// value iteration update both bounds, and the row's entries are read once.
    pub fn bellman_pair(&self, s: usize, x: &[f64], y: &[f64]) -> (f64, f64) {
        let (a, b, _) = self.bellman_pair_terms(s, x, y);
        (a, b)
    }

    /// [`System::bellman_pair`] rounded outward ([`outward`]): a lower bound on the exact
    /// update under `x` and an upper bound on the one under `y`, the row's terms counted
    /// in the same pass.
    pub fn bellman_out(&self, s: usize, x: &[f64], y: &[f64]) -> (f64, f64) {
        let (a, b, k) = self.bellman_pair_terms(s, x, y);
        (outward(a, k).0, outward(b, k).1)
    }

    /// [`System::bellman_pair`] and the terms of the update at most ([`System::terms`]).
    fn bellman_pair_terms(&self, s: usize, x: &[f64], y: &[f64]) -> (f64, f64, usize) {
        let dot2 = |cols: &[u32], probs: &[f64]| {
            cols.iter()
                .zip(probs)
                .fold((-0.0, -0.0), |(a, b), (&t, &p)| {
                    (a + p * x[t as usize], b + p * y[t as usize])
                })
        };
        let r = self.sh_start[s]..self.sh_start[s + 1];
        let (mut bx, mut by) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut longest = 0;
        for c in self.choices(s) {
            let e = self.own.col_start[c]..self.own.col_start[c + 1];
            longest = longest.max(e.len());
            let (vx, vy) = dot2(&self.own.succ[e.clone()], &self.own.prob[e]);
            bx = bx.max(self.own_const[c] + vx);
            by = by.max(self.own_const[c] + vy);
        }
        if bx == f64::NEG_INFINITY {
            return (0.0, 0.0, 0);
        }
        let k = self.terms_with(s, longest);
        let (sx, sy) = dot2(&self.sh_col[r.clone()], &self.sh_prob[r]);
        (self.sh_const[s] + sx + bx, self.sh_const[s] + sy + by, k)
    }

    /// The terms of state `s`'s Bellman update at most (its shared entries, its longest
    /// choice's own entries and the two constants), for [`outward`].
    pub fn terms(&self, s: usize) -> usize {
        let longest = self
            .choices(s)
            .map(|c| self.own.col_start[c + 1] - self.own.col_start[c])
            .max()
            .unwrap_or(0);
        self.terms_with(s, longest)
    }

    /// [`System::terms`] of `s` given its longest choice's own entries.
    fn terms_with(&self, s: usize, longest: usize) -> usize {
        self.sh_start[s + 1] - self.sh_start[s] + longest + 2
    }

    /// The Bellman update of state `s`: its best choice's value under `x` (0 without
    /// choices).
    pub fn bellman(&self, s: usize, x: &[f64]) -> f64 {
        let best = self
            .choices(s)
            .map(|c| self.own_value(c, x))
            .fold(f64::NEG_INFINITY, f64::max);
        if best == f64::NEG_INFINITY {
            0.0
        } else {
            self.shared_value(s, x) + best
        }
    }

    /// A lower bound on the exact [`System::bellman`] update of `s` under `x` (rounded
    /// down by [`outward`], its terms counted in the same pass over the choices).
    pub fn bellman_below(&self, s: usize, x: &[f64]) -> f64 {
        let (mut best, mut longest) = (f64::NEG_INFINITY, 0);
        for c in self.choices(s) {
            longest = longest.max(self.own.col_start[c + 1] - self.own.col_start[c]);
            best = best.max(self.own_value(c, x));
        }
        if best == f64::NEG_INFINITY {
            return 0.0;
        }
        outward(self.shared_value(s, x) + best, self.terms_with(s, longest)).0
    }

    /// The quotient by end components ([`Collapsed`]). The value of a component's states
    /// is the value of its state in the quotient (the robot reaches any state of an end
    /// component almost surely, so they share it), and the quotient has no end components
    /// left (Haddad and Monmege; de Alfaro).
    ///
    /// A component's state keeps the rows of its members with exits as they are, each
    /// with its shared part once and only its choices that leave (mass back into the
    /// component becomes a self-loop): with one such member, the component's state is that
    /// row; with several, it has one choice per member, moving with probability 1 to a
    /// state of the quotient that is the member's row (added after the others). Folding
    /// each exit's shared part into its own part instead copied the shared part once per
    /// exit: temporal4's quotient under `location` held 5.2 M entries against the
    /// system's 2.2 M.
    pub fn collapse(&self, ecs: &[super::graph::EndComponent]) -> Collapsed<'_> {
        let n = self.num_states();
        if ecs.is_empty() {
            return Collapsed {
                sys: std::borrow::Cow::Borrowed(self),
                map: (0..n as u32).collect(),
                rows: Vec::new(),
            };
        }
        let mut map = vec![u32::MAX; n];
        let mut next = 0u32;
        let of_ec = super::graph::component_of(n, ecs);
        // Quotient states in order of their first member.
        let mut members: Vec<Option<usize>> = Vec::new();
        for s in 0..n {
            match of_ec[s] {
                u32::MAX => {
                    map[s] = next;
                    members.push(None);
                    next += 1;
                }
                e if map[ecs[e as usize].states[0] as usize] == u32::MAX => {
                    for &t in &ecs[e as usize].states {
                        map[t as usize] = next;
                    }
                    members.push(Some(e as usize));
                    next += 1;
                }
                _ => {}
            }
        }
        // The members with exits of each component (`exits` lists them state by state).
        let mut rows: Vec<Vec<ExitRow>> = ecs
            .iter()
            .map(|ec| {
                let mut rows: Vec<ExitRow> = Vec::new();
                for (k, &(s, _)) in ec.exits.iter().enumerate() {
                    if rows.last().is_none_or(|r| r.member != s) {
                        rows.push(ExitRow {
                            member: s,
                            state: map[s as usize],
                            first: k as u32,
                        });
                    }
                }
                rows
            })
            .collect();
        let exit_row = |b: &mut SystemBuilder, ec: &super::graph::EndComponent, r: &ExitRow| {
            let s = r.member as usize;
            for (t, p) in self.shared(s) {
                b.shared(map[t], p);
            }
            for &(_, c) in ec.exits[r.first as usize..]
                .iter()
                .take_while(|&&(t, _)| t == r.member)
            {
                let c = c as usize;
                for (t, p) in self.own.entries(c) {
                    b.own(map[t], p);
                }
                b.end_choice(self.own_const[c], self.own_zero[c]);
            }
            b.end_state(self.sh_const[s], self.sh_zero[s]);
        };
        let mut b = SystemBuilder::sized_for(self);
        let mut first = 0usize;
        let mut extra = next;
        for m in members {
            match m {
                None => {
                    while of_ec[first] != u32::MAX {
                        first += 1;
                    }
                    b.copy_state(self, first, &map);
                    first += 1;
                }
                Some(e) => match rows[e].as_mut_slice() {
                    [] => b.end_state(0.0, 0.0),
                    [only] => exit_row(&mut b, &ecs[e], only),
                    several => {
                        for r in several {
                            r.state = extra;
                            extra += 1;
                            b.own(r.state, 1.0);
                            b.end_choice(0.0, 0.0);
                        }
                        b.end_state(0.0, 0.0);
                    }
                },
            }
        }
        for (ec, rs) in ecs.iter().zip(&rows) {
            if rs.len() > 1 {
                for r in rs {
                    exit_row(&mut b, ec, r);
                }
            }
        }
        Collapsed {
            sys: std::borrow::Cow::Owned(b.finish()),
            map,
            rows,
        }
    }

    /// Choices of this system from the choices `q` of its quotient `quo` by `ecs`
    /// ([`System::collapse`]): a state outside every end component takes the choice at
    /// the same position among its own. In an end component, the member whose row the
    /// quotient chose takes the exit chosen there, as does every member with an exit that
    /// `also(quotient choice, quotient state)` admits (its first), together with the
    /// choice into the member's row when the component has several; every other state a
    /// choice that stays inside and reaches, with positive probability, a state nearer to
    /// one of those (breadth-first backwards over such choices). The component is then
    /// left almost surely, through exits each as good as `also` asks, instead of waiting
    /// for one chosen state (which took temporal3's simulated successes 5,926 steps on
    /// average instead of 28).
    pub fn lift_choices(
        &self,
        ecs: &[super::graph::EndComponent],
        quo: &Collapsed<'_>,
        q: &[usize],
        also: &dyn Fn(usize, usize) -> bool,
    ) -> Vec<usize> {
        let (map, quotient) = (&quo.map, &*quo.sys);
        let n = self.num_states();
        let mut out: Vec<usize> = (0..n).map(|s| self.choices(s).start).collect();
        let of_ec = super::graph::component_of(n, ecs);
        // The position of the quotient's choice of quotient state `x`.
        let position = |x: u32| q[x as usize] - quotient.choices(x as usize).start;
        for (s, o) in out.iter_mut().enumerate() {
            if of_ec[s] == u32::MAX && !self.choices(s).is_empty() {
                *o = self.choices(s).start + position(map[s]);
            }
        }
        // Predecessors through the choices that stay inside their component, all
        // components at once: the choices `c` of `t` with `u` among their successors.
        let owner = self.own.choice_owner();
        let pred = super::graph::Rows::from_pairs(n, &|push| {
            for ec in ecs {
                for &t in &ec.states {
                    let t = t as usize;
                    let inside = |u: usize| of_ec[u] == of_ec[t];
                    for c in self.choices(t) {
                        if self.stays(t, c, &inside) {
                            for (u, _) in self.shared(t).chain(self.own.entries(c)) {
                                push(u as u32, c as u32);
                            }
                        }
                    }
                }
            }
        });
        let mut set = vec![false; n];
        let mut queue = std::collections::VecDeque::new();
        for (i, ec) in ecs.iter().enumerate() {
            let rows = &quo.rows[i];
            // A component without exits never reaches value 1 (no choice matters).
            let qs = map[ec.states[0] as usize];
            let chosen = match rows.len() {
                0 => continue,
                1 => &rows[0],
                _ => &rows[position(qs)],
            };
            let (s0, c0) = ec.exits[(chosen.first as usize) + position(chosen.state)];
            queue.push_back(s0 as usize);
            set[s0 as usize] = true;
            out[s0 as usize] = c0 as usize;
            for (k, r) in rows.iter().enumerate() {
                let m = r.member as usize;
                if set[m]
                    || rows.len() > 1 && !also(quotient.choices(qs as usize).start + k, qs as usize)
                {
                    continue;
                }
                let choices = quotient.choices(r.state as usize);
                if let Some(x) = choices.clone().find(|&x| also(x, r.state as usize)) {
                    set[m] = true;
                    out[m] = ec.exits[r.first as usize + (x - choices.start)].1 as usize;
                    queue.push_back(m);
                }
            }
            while let Some(u) = queue.pop_front() {
                for &c in pred.of(u) {
                    let t = owner[c as usize] as usize;
                    if !set[t] {
                        set[t] = true;
                        out[t] = c as usize;
                        queue.push_back(t);
                    }
                }
            }
            debug_assert!(
                ec.states.iter().all(|&s| set[s as usize]),
                "an end component is strongly connected"
            );
        }
        out
    }

    /// The same system with its states renumbered: new state `j` is old state `order[j]`
    /// (`order` a permutation). Rows, choices and entries keep their order, so every sum a
    /// sweep takes is the same sum; the new choice `c` of `j` is the old choice
    /// `choices(order[j]).start + (c - new.choices(j).start)`. The numeric core sweeps
    /// the blocks in [`super::sound::Blocks`]'s order: numbered so, each block's rows lie
    /// one after the other in the flat arrays, and a sweep streams through them.
    ///
    /// From [`PARALLEL_RENUMBER`] states on, the two halves of `order` are copied on two
    /// threads, each into its own range of the arrays (the copy reads its rows in a random
    /// order and waits on memory: 5.4 s of temporal5's 43.7 s under `location`).
    pub fn renumbered(&self, order: &[u32]) -> System {
        let parts = if order.len() >= PARALLEL_RENUMBER {
            2
        } else {
            1
        };
        self.renumbered_in(order, parts)
    }

    /// [`System::renumbered`] copied in `parts` ranges of `order`, one thread each.
    fn renumbered_in(&self, order: &[u32], parts: usize) -> System {
        let n = self.num_states();
        debug_assert_eq!(order.len(), n);
        let mut inv = vec![0u32; n];
        for (j, &s) in order.iter().enumerate() {
            inv[s as usize] = j as u32;
        }
        // Where each part starts in every array: (state, shared entry, choice, own entry).
        let cut: Vec<usize> = (0..=parts).map(|i| i * n / parts.max(1)).collect();
        let mut base = vec![(0usize, 0usize, 0usize, 0usize); parts + 1];
        for i in 0..parts {
            let (mut e, mut k, mut f) = (base[i].1, base[i].2, base[i].3);
            for &s in &order[cut[i]..cut[i + 1]] {
                let (s, cs) = (s as usize, self.choices(s as usize));
                e += self.sh_start[s + 1] - self.sh_start[s];
                f += self.own.col_start[cs.end] - self.own.col_start[cs.start];
                k += cs.len();
            }
            base[i + 1] = (cut[i + 1], e, k, f);
        }
        let (_, ne, nk, nf) = base[parts];
        let mut out = System {
            sh_start: vec![0; n + 1],
            sh_col: vec![0; ne],
            sh_prob: vec![0.0; ne],
            sh_const: vec![0.0; n],
            sh_zero: vec![0.0; n],
            own: Sparse {
                row_start: vec![0; n + 1],
                col_start: vec![0; nk + 1],
                succ: vec![0; nf],
                prob: vec![0.0; nf],
            },
            own_const: vec![0.0; nk],
            own_zero: vec![0.0; nk],
        };
        // Each part's ranges of the arrays (a start array's part is its entries after
        // the first: entry `j + 1` ends state or choice `j`).
        let mut slices: Vec<RenumberPart<'_>> = Vec::with_capacity(parts);
        {
            let System {
                sh_start,
                sh_col,
                sh_prob,
                sh_const,
                sh_zero,
                own,
                own_const,
                own_zero,
            } = &mut out;
            let (mut sh_start, mut sh_col, mut sh_prob) =
                (&mut sh_start[1..], &mut sh_col[..], &mut sh_prob[..]);
            let (mut sh_const, mut sh_zero) = (&mut sh_const[..], &mut sh_zero[..]);
            let (mut row_start, mut col_start) = (&mut own.row_start[1..], &mut own.col_start[1..]);
            let (mut succ, mut prob) = (&mut own.succ[..], &mut own.prob[..]);
            let (mut own_const, mut own_zero) = (&mut own_const[..], &mut own_zero[..]);
            for i in 0..parts {
                let (b0, b1) = (base[i], base[i + 1]);
                let (states, shared, choices, entries) =
                    (b1.0 - b0.0, b1.1 - b0.1, b1.2 - b0.2, b1.3 - b0.3);
                slices.push(RenumberPart {
                    order: &order[b0.0..b1.0],
                    base: b0,
                    sh_start: front(&mut sh_start, states),
                    sh_col: front(&mut sh_col, shared),
                    sh_prob: front(&mut sh_prob, shared),
                    sh_const: front(&mut sh_const, states),
                    sh_zero: front(&mut sh_zero, states),
                    row_start: front(&mut row_start, states),
                    col_start: front(&mut col_start, choices),
                    succ: front(&mut succ, entries),
                    prob: front(&mut prob, entries),
                    own_const: front(&mut own_const, choices),
                    own_zero: front(&mut own_zero, choices),
                });
            }
        }
        let inv = &inv;
        std::thread::scope(|sc| {
            let mut it = slices.into_iter();
            let first = it.next();
            for p in it {
                sc.spawn(move || p.fill(self, inv));
            }
            if let Some(p) = first {
                p.fill(self, inv);
            }
        });
        out
    }

    /// Every successor of `s` inside the system, through any choice (with repetitions).
    pub fn successors(&self, s: usize, out: &mut Vec<u32>) {
        out.extend_from_slice(&self.sh_col[self.sh_start[s]..self.sh_start[s + 1]]);
        for c in self.choices(s) {
            out.extend_from_slice(&self.own.succ[self.own.col_start[c]..self.own.col_start[c + 1]]);
        }
    }

    /// The mass of a row leaving a set of states: to value 1, to value 0 and to the
    /// states outside the set (`inside` says which), summed from stored probabilities.
    pub fn exit_mass(&self, s: usize, c: usize, inside: &dyn Fn(usize) -> bool) -> f64 {
        self.sh_const[s]
            + self.own_const[c]
            + self.sh_zero[s]
            + self.own_zero[c]
            + self
                .shared(s)
                .chain(self.own.entries(c))
                .filter(|&(t, _)| !inside(t))
                .map(|(_, p)| p)
                .sum::<f64>()
    }

    /// Whether the shared part of `s` moves outside the system with positive probability.
    pub fn sh_exits(&self, s: usize) -> bool {
        self.sh_const[s] > 0.0 || self.sh_zero[s] > 0.0
    }

    /// Whether choice `c`'s own part moves outside the system with positive probability.
    pub fn own_exits(&self, c: usize) -> bool {
        self.own_const[c] > 0.0 || self.own_zero[c] > 0.0
    }

    /// Whether choice `c` of `s` stays, with probability 1, among the states `inside` says.
    pub fn stays(&self, s: usize, c: usize, inside: &dyn Fn(usize) -> bool) -> bool {
        !self.sh_exits(s)
            && !self.own_exits(c)
            && self.shared(s).all(|(t, _)| inside(t))
            && self.own.entries(c).all(|(t, _)| inside(t))
    }
}

/// The first `len` items of `rest`, which keeps the others.
fn front<'a, T>(rest: &mut &'a mut [T], len: usize) -> &'a mut [T] {
    let (a, b) = std::mem::take(rest).split_at_mut(len);
    *rest = b;
    a
}

/// States from which [`System::renumbered`] copies on two threads.
pub const PARALLEL_RENUMBER: usize = 1 << 16;

/// One thread's share of [`System::renumbered`]: its states of the new order and its
/// ranges of the new arrays, which start at `base` (state, shared entry, choice, own
/// entry).
struct RenumberPart<'a> {
    order: &'a [u32],
    base: (usize, usize, usize, usize),
    sh_start: &'a mut [usize],
    sh_col: &'a mut [u32],
    sh_prob: &'a mut [f64],
    sh_const: &'a mut [f64],
    sh_zero: &'a mut [f64],
    row_start: &'a mut [usize],
    col_start: &'a mut [usize],
    succ: &'a mut [u32],
    prob: &'a mut [f64],
    own_const: &'a mut [f64],
    own_zero: &'a mut [f64],
}

impl RenumberPart<'_> {
    /// Copies its states' rows from `from`, every successor `t` renamed `map[t]`.
    fn fill(self, from: &System, map: &[u32]) {
        let (_, e0, k0, f0) = self.base;
        let (mut e, mut k, mut f) = (0usize, 0usize, 0usize);
        for (j, &s) in self.order.iter().enumerate() {
            let s = s as usize;
            let r = from.sh_start[s]..from.sh_start[s + 1];
            let len = r.len();
            for (d, &t) in self.sh_col[e..e + len]
                .iter_mut()
                .zip(&from.sh_col[r.clone()])
            {
                *d = map[t as usize];
            }
            self.sh_prob[e..e + len].copy_from_slice(&from.sh_prob[r]);
            e += len;
            self.sh_start[j] = e0 + e;
            self.sh_const[j] = from.sh_const[s];
            self.sh_zero[j] = from.sh_zero[s];
            let cs = from.choices(s);
            let (a, b) = (from.own.col_start[cs.start], from.own.col_start[cs.end]);
            for (d, &t) in self.succ[f..f + b - a].iter_mut().zip(&from.own.succ[a..b]) {
                *d = map[t as usize];
            }
            self.prob[f..f + b - a].copy_from_slice(&from.own.prob[a..b]);
            for (i, c) in cs.clone().enumerate() {
                self.col_start[k + i] = f0 + f + (from.own.col_start[c + 1] - a);
            }
            self.own_const[k..k + cs.len()].copy_from_slice(&from.own_const[cs.clone()]);
            self.own_zero[k..k + cs.len()].copy_from_slice(&from.own_zero[cs.clone()]);
            f += b - a;
            k += cs.len();
            self.row_start[j] = k0 + k;
        }
    }
}

/// A system with its maximal end components collapsed ([`System::collapse`]).
#[derive(Clone, Debug)]
pub struct Collapsed<'a> {
    /// The quotient (the system itself when it has no end components).
    pub sys: std::borrow::Cow<'a, System>,
    /// The quotient state of each state of the system.
    pub map: Vec<u32>,
    /// Per end component, the rows of its members with exits, in the order of its
    /// `exits`.
    pub rows: Vec<Vec<ExitRow>>,
}

/// A member of an end component with exits, and its row in the quotient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExitRow {
    /// The member.
    pub member: u32,
    /// The quotient state whose choices are the member's exits, in order.
    pub state: u32,
    /// The position of the member's first exit in the component's `exits`.
    pub first: u32,
}

/// Builds a [`System`] state by state: a state's shared part, then its choices.
#[derive(Debug)]
pub struct SystemBuilder {
    sys: System,
}

impl Default for SystemBuilder {
    fn default() -> Self {
        SystemBuilder {
            sys: System {
                sh_start: vec![0],
                own: Sparse::new(),
                ..System::default()
            },
        }
    }
}

impl SystemBuilder {
    /// An empty system.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty system with room for as many states, choices and entries as `like` has.
    pub fn sized_for(like: &System) -> Self {
        let mut b = Self::new();
        let (n, k) = (like.num_states() + 1, like.num_choices() + 1);
        let sys = &mut b.sys;
        sys.sh_col.reserve(like.sh_col.len());
        sys.sh_prob.reserve(like.sh_prob.len());
        sys.own.succ.reserve(like.own.num_entries());
        sys.own.prob.reserve(like.own.num_entries());
        sys.own.col_start.reserve(k);
        for v in [&mut sys.sh_start, &mut sys.own.row_start] {
            v.reserve(n);
        }
        for v in [&mut sys.sh_const, &mut sys.sh_zero] {
            v.reserve(n);
        }
        for v in [&mut sys.own_const, &mut sys.own_zero] {
            v.reserve(k);
        }
        b
    }

    /// State `s` of `from`, whole (its shared part, then each choice), with every
    /// successor `t` renamed `map[t]`: its entries copied a range at a time (the shared
    /// part's, then all its choices' at once), not entry by entry.
    pub fn copy_state(&mut self, from: &System, s: usize, map: &[u32]) {
        let sys = &mut self.sys;
        let r = from.sh_start[s]..from.sh_start[s + 1];
        sys.sh_col
            .extend(from.sh_col[r.clone()].iter().map(|&t| map[t as usize]));
        sys.sh_prob.extend_from_slice(&from.sh_prob[r]);
        let cs = from.choices(s);
        let (a, b) = (from.own.col_start[cs.start], from.own.col_start[cs.end]);
        let shift = sys.own.succ.len() as isize - a as isize;
        sys.own
            .succ
            .extend(from.own.succ[a..b].iter().map(|&t| map[t as usize]));
        sys.own.prob.extend_from_slice(&from.own.prob[a..b]);
        sys.own.col_start.extend(
            from.own.col_start[cs.start + 1..=cs.end]
                .iter()
                .map(|&x| (x as isize + shift) as usize),
        );
        sys.own_const.extend_from_slice(&from.own_const[cs.clone()]);
        sys.own_zero.extend_from_slice(&from.own_zero[cs]);
        self.end_state(from.sh_const[s], from.sh_zero[s]);
    }

    /// A shared entry of the state being built (to a state of the system).
    pub fn shared(&mut self, t: u32, p: f64) {
        self.sys.sh_col.push(t);
        self.sys.sh_prob.push(p);
    }

    /// An own entry of the choice being built.
    pub fn own(&mut self, t: u32, p: f64) {
        self.sys.own.push_entry(t, p);
    }

    /// Closes the choice being built, with its probabilities `to_one` and `to_zero` of
    /// reaching a value-1 and a value-0 state (it leaves the system when either is
    /// positive).
    pub fn end_choice(&mut self, to_one: f64, to_zero: f64) {
        self.sys.own.end_choice();
        self.sys.own_const.push(to_one);
        self.sys.own_zero.push(to_zero);
    }

    /// Closes the state being built, with its shared probabilities `to_one` and `to_zero`
    /// of reaching a value-1 and a value-0 state.
    pub fn end_state(&mut self, to_one: f64, to_zero: f64) {
        self.sys.sh_start.push(self.sys.sh_col.len());
        self.sys.sh_const.push(to_one);
        self.sys.sh_zero.push(to_zero);
        self.sys.own.end_state();
    }

    /// The system.
    pub fn finish(self) -> System {
        self.sys
    }
}

/// Bounds `(below, above)` on the exact value of a sum of `k` non-negative products of
/// non-negative `f64` that floating point gave as `v` (a Bellman update of probabilities
/// and values in `[0, 1]`): each product and sum rounds by at most half an ulp, so the
/// exact sum is within `k` ulps of `v` (Higham's `gamma_k`; products below the
/// smallest normal double aside). Sound bounds round every update outward by it: without,
/// a block whose values barely move (an exit of 2^-96, or a lower bound whose progress per
/// sweep is below an ulp) has a floating-point fixpoint far from its value, and a
/// stalled iteration would pass for converged.
#[inline]
pub fn outward(v: f64, k: usize) -> (f64, f64) {
    if v == 0.0 {
        return (0.0, 0.0);
    }
    let g = (k + 2) as f64 * f64::EPSILON;
    (
        (v * (1.0 - g)).next_down().max(0.0),
        (v * (1.0 + g)).next_up(),
    )
}

/// Where each state of a full model goes in a [`System`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// An undecided state: its number in the system.
    Maybe(u32),
    /// Value 1.
    One,
    /// Value 0.
    Zero,
}

impl Class {
    /// The class of each of `n` states: value 1 where `one`, else value 0 where `zero`,
    /// else undecided, numbered in state order.
    pub fn of_states(
        n: usize,
        one: impl Fn(usize) -> bool,
        zero: impl Fn(usize) -> bool,
    ) -> Vec<Class> {
        let mut next = 0u32;
        (0..n)
            .map(|s| {
                if one(s) {
                    Class::One
                } else if zero(s) {
                    Class::Zero
                } else {
                    next += 1;
                    Class::Maybe(next - 1)
                }
            })
            .collect()
    }
}

impl System {
    /// The system of the undecided states of a model given in full rows, one distribution
    /// per choice: for each state, whatever every choice moves to with at least some
    /// probability `p` becomes the shared part (with the least such `p`), the rest each
    /// choice's own part. For Eq. 1 this recovers the human's part exactly, without
    /// knowing the domain.
    pub fn from_rows(m: &Sparse, class: &[Class]) -> System {
        let mut b = SystemBuilder::new();
        // Scratch per full state: (count of choices moving there, least probability).
        let mut slot = vec![u32::MAX; m.num_states()];
        let mut seen: Vec<(u32, u32, f64)> = Vec::new();
        let add = |b: &mut SystemBuilder,
                   t: usize,
                   p: f64,
                   shared: bool,
                   one: &mut f64,
                   zero: &mut f64| match class[t] {
            Class::Maybe(j) => {
                if shared {
                    b.shared(j, p)
                } else {
                    b.own(j, p)
                }
            }
            Class::One => *one += p,
            Class::Zero => *zero += p,
        };
        for (s, cl) in class.iter().enumerate() {
            if !matches!(cl, Class::Maybe(_)) {
                continue;
            }
            let cs = m.choices(s);
            let k = cs.len() as u32;
            seen.clear();
            for c in cs.clone() {
                for (t, p) in m.entries(c) {
                    match slot[t] {
                        u32::MAX => {
                            slot[t] = seen.len() as u32;
                            seen.push((t as u32, 1, p));
                        }
                        i => {
                            let e = &mut seen[i as usize];
                            e.1 += 1;
                            e.2 = e.2.min(p);
                        }
                    }
                }
            }
            let (mut one, mut zero) = (0.0, 0.0);
            for &(t, n, p) in &seen {
                if n == k && p > 0.0 {
                    add(&mut b, t as usize, p, true, &mut one, &mut zero);
                }
            }
            let (sh_one, sh_zero) = (one, zero);
            for c in cs {
                let (mut one, mut zero) = (0.0, 0.0);
                for (t, p) in m.entries(c) {
                    let (_, n, least) = seen[slot[t] as usize];
                    let rest = if n == k { p - least } else { p };
                    if rest > 0.0 {
                        add(&mut b, t, rest, false, &mut one, &mut zero);
                    }
                }
                b.end_choice(one, zero);
            }
            b.end_state(sh_one, sh_zero);
            for &(t, _, _) in &seen {
                slot[t as usize] = u32::MAX;
            }
        }
        b.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three states, the first with two choices; renumbered by the permutation [2, 0, 1],
    /// every Bellman update (and both of a pair) is the same to the bit at the renamed
    /// state, and a choice keeps its position among its state's choices.
    #[test]
    fn renumbering_changes_no_bellman_update() {
        let mut b = SystemBuilder::new();
        b.shared(1, 0.125);
        b.own(2, 0.3);
        b.own(0, 0.1);
        b.end_choice(0.2, 0.05);
        b.own(1, 0.6);
        b.end_choice(0.1, 0.0);
        b.end_state(0.05, 0.05);
        b.shared(0, 0.5);
        b.own(2, 0.25);
        b.end_choice(0.25, 0.0);
        b.end_state(0.0, 0.0);
        b.own(1, 0.7);
        b.end_choice(0.0, 0.3);
        b.end_state(0.0, 0.0);
        let sys = b.finish();
        let order = [2u32, 0, 1];
        let r = sys.renumbered(&order);
        assert_eq!(r.num_entries(), sys.num_entries());
        let x = [0.3, 0.7, 0.11];
        let y = [0.9, 0.8, 0.6];
        let perm = |v: &[f64]| -> Vec<f64> { order.iter().map(|&s| v[s as usize]).collect() };
        let (px, py) = (perm(&x), perm(&y));
        for (j, &s) in order.iter().enumerate() {
            let s = s as usize;
            assert_eq!(r.bellman(j, &px).to_bits(), sys.bellman(s, &x).to_bits());
            let (a, b) = r.bellman_pair(j, &px, &py);
            assert_eq!(a.to_bits(), sys.bellman(s, &x).to_bits());
            assert_eq!(b.to_bits(), sys.bellman(s, &y).to_bits());
            assert_eq!(r.choices(j).len(), sys.choices(s).len());
            for (c, d) in r.choices(j).zip(sys.choices(s)) {
                assert_eq!(
                    r.own_value(c, &px).to_bits(),
                    sys.own_value(d, &x).to_bits()
                );
            }
        }
    }

    /// Copied on several threads, each into its own range of the arrays, the renumbered
    /// system is the one made state by state (`SystemBuilder::copy_state`), to the bit:
    /// on a pseudo-random system of 500 states with 0 to 3 choices, empty rows and parts
    /// among them, under a pseudo-random order.
    #[test]
    fn renumbering_in_parts_is_renumbering_in_one() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |m: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x % m
        };
        let n = 500u64;
        let mut b = SystemBuilder::new();
        for _ in 0..n {
            for _ in 0..next(4) {
                b.shared(next(n) as u32, 0.01 * (1 + next(9)) as f64);
            }
            for _ in 0..next(4) {
                for _ in 0..next(5) {
                    b.own(next(n) as u32, 0.02 * (1 + next(7)) as f64);
                }
                b.end_choice(0.001 * next(3) as f64, 0.002 * next(2) as f64);
            }
            b.end_state(0.003 * next(2) as f64, 0.004 * next(3) as f64);
        }
        let sys = b.finish();
        let mut order: Vec<u32> = (0..n as u32).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, next(i as u64 + 1) as usize);
        }
        let mut inv = vec![0u32; order.len()];
        for (j, &s) in order.iter().enumerate() {
            inv[s as usize] = j as u32;
        }
        let mut one = SystemBuilder::sized_for(&sys);
        for &s in &order {
            one.copy_state(&sys, s as usize, &inv);
        }
        let one = one.finish();
        for parts in [1, 2, 3, 7] {
            assert_eq!(sys.renumbered_in(&order, parts), one, "{parts} parts");
        }
    }

    /// States 0 and 1 form an end component (each has a choice moving to the other);
    /// both have exits, and 1's keeps a shared part back into it. State 2 moves into the
    /// component or leaves. By hand: the component's exits are worth 0.3 (from 0) and
    /// `0.5 v + 0.25` (from 1, half of it back inside), so `v = max(0.3, 0.5 v + 0.25)
    /// = 0.5`; state 2 is worth `max(v, 0.4) = 0.5`. The quotient keeps 1's shared part
    /// once, with the component's state choosing between the members' rows; every sound
    /// method brackets the values, and the policy lifted back leaves through 1's exit,
    /// 0 moving towards it.
    #[test]
    fn collapsing_an_end_component_keeps_each_member_row_once() {
        let mut b = SystemBuilder::new();
        b.own(1, 1.0); // 0: stay (to 1)
        b.end_choice(0.0, 0.0);
        b.end_choice(0.3, 0.7); // 0: exit
        b.end_state(0.0, 0.0);
        b.shared(0, 0.5); // 1: half back to 0 whatever it does
        b.own(0, 0.5); // 1: stay
        b.end_choice(0.0, 0.0);
        b.end_choice(0.25, 0.25); // 1: exit
        b.end_state(0.0, 0.0);
        b.own(0, 1.0); // 2: into the component
        b.end_choice(0.0, 0.0);
        b.end_choice(0.4, 0.6); // 2: leave
        b.end_state(0.0, 0.0);
        let sys = b.finish();
        let ecs = super::super::graph::maximal_end_components(&sys, &[true; 3]);
        assert_eq!(ecs.len(), 1);
        assert_eq!(ecs[0].states, vec![0, 1]);
        assert_eq!(ecs[0].exits, vec![(0, 1), (1, 3)]);
        let q = sys.collapse(&ecs);
        // Component state 0 (two choices into the rows 2 and 3), state 2 as 1, the rows.
        assert_eq!(q.map, vec![0, 0, 1]);
        assert_eq!(q.sys.num_states(), 4);
        assert_eq!(q.sys.sh_col.len(), 1, "1's shared part kept once");
        assert_eq!(
            q.rows[0].iter().map(|r| r.state).collect::<Vec<_>>(),
            vec![2, 3]
        );
        for method in [
            crate::numeric::SoundMethod::Auto,
            crate::numeric::SoundMethod::Interval,
            crate::numeric::SoundMethod::Optimistic,
            crate::numeric::SoundMethod::Policy,
        ] {
            let sol = solved_to_half(&sys, method, &format!("{method:?}"));
            assert_eq!(sol.choice.unwrap(), vec![0, 3, 4], "{method:?}");
        }
    }

    /// `--sound-method policy` (and the check of a reported policy, which solves its chain
    /// so) eliminates a block while its rows stay within their own size, else iterates
    /// first. Both chains below are worth 0.5 everywhere (`v = 0.9 v + 0.05`): a cycle,
    /// whose elimination adds one entry a pivot, is answered by policy iteration's one
    /// certificate sweep; a complete graph of 64 states, whose elimination costs about
    /// `n^3 / 3` row updates, goes to value iteration (at least one sweep per 0.9's
    /// contraction) and, past 64 sweeps, to elimination with more room.
    #[test]
    fn the_policy_method_iterates_first_where_elimination_fills_in() {
        let n = 64u32;
        let solve = |dense: bool| {
            let mut b = SystemBuilder::new();
            for s in 0..n {
                if dense {
                    for t in (0..n).filter(|&t| t != s) {
                        b.shared(t, 0.9 / f64::from(n - 1));
                    }
                } else {
                    b.shared((s + 1) % n, 0.9);
                }
                b.end_choice(0.0, 0.0);
                b.end_state(0.05, 0.05);
            }
            let what = format!("dense {dense}");
            solved_to_half(&b.finish(), crate::numeric::SoundMethod::Policy, &what).iterations
        };
        assert!(solve(false) <= 2, "the cycle: {} sweeps", solve(false));
        assert!(
            solve(true) >= 16,
            "the complete graph: {} sweeps",
            solve(true)
        );
    }

    /// `sys` solved by `method`, every state's bounds checked around 0.5 (the value of
    /// every state in the tests above).
    fn solved_to_half(
        sys: &System,
        method: crate::numeric::SoundMethod,
        what: &str,
    ) -> crate::numeric::Solution {
        let cfg = crate::numeric::SolveConfig {
            sound_method: method,
            ..Default::default()
        };
        let sol = crate::numeric::solve(
            sys,
            &cfg,
            &crate::limits::Limits::default(),
            &crate::progress::Silent,
        )
        .unwrap();
        let hi = sol.upper.as_ref().unwrap();
        for (s, (&lo, &hi)) in sol.lower.iter().zip(hi).enumerate() {
            assert!(
                lo <= 0.5 && 0.5 <= hi && hi - lo <= 2e-6,
                "{what}, state {s}: [{lo}, {hi}]"
            );
        }
        sol
    }
}
