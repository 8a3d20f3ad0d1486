//! Meta-variables and their layout in the variable order.

use super::{Group, Ordering, OrderingError};
use crate::dd::{Bdd, BddManager, DdError};

/// Which copy of a meta-variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Copy {
    /// The current state.
    Cur,
    /// The successor state.
    Next,
}

/// A finite-domain variable encoded in binary.
#[derive(Clone, Debug, PartialEq)]
pub struct MetaVar {
    /// Name (an object, a location, `human`, `q`, `action`, `s`).
    pub name: String,
    /// Number of values, `0..domain`.
    pub domain: u64,
    /// Variable of each bit of the current copy, least significant first.
    pub cur: Vec<u32>,
    /// Variable of each bit of the next copy (empty for the action variable).
    pub next: Vec<u32>,
}

impl MetaVar {
    /// Number of bits.
    pub fn bits(&self) -> usize {
        self.cur.len()
    }

    /// The variables of one copy, least significant first.
    pub fn vars(&self, c: Copy) -> &[u32] {
        match c {
            Copy::Cur => &self.cur,
            Copy::Next => &self.next,
        }
    }
}

/// The meta-variables of a symbolic model and their place in the order.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// All meta-variables.
    pub metas: Vec<MetaVar>,
    /// The action meta-variable.
    pub action: usize,
    /// The DFA meta-variable.
    pub dfa: usize,
    /// The state meta-variables, in the encoding's own order (not the layout order).
    pub state: Vec<usize>,
    /// The interventions counter of the reactive game, when there is one (placed at the
    /// top of the state group).
    pub counter: Option<usize>,
    /// Number of variables.
    pub num_vars: u32,
    /// A name for each variable (`red.1'` is bit 1 of the next copy of `red`).
    pub var_names: Vec<String>,
}

fn bits_for(domain: u64) -> usize {
    if domain <= 1 {
        0
    } else {
        (64 - (domain - 1).leading_zeros()) as usize
    }
}

/// The DFA variable: its number of values and, for a symbolic DFA of several conjuncts,
/// each part's bits inside a value (first bit, width), which an ordering may place apart.
#[derive(Clone, Debug, PartialEq)]
pub struct DfaBits {
    /// Number of values of the DFA variable.
    pub domain: u64,
    /// (first bit, width) of each part; empty or one part: the variable is one piece.
    pub parts: Vec<(u32, u32)>,
}

impl DfaBits {
    /// The DFA variable of a product with the task's conjuncts: its values and each
    /// part's bits.
    pub fn of(parts: &crate::dfa::Conjuncts) -> DfaBits {
        DfaBits {
            domain: parts.domain(),
            parts: parts
                .offsets
                .iter()
                .copied()
                .zip(parts.widths.iter().copied())
                .collect(),
        }
    }

    /// An enumerated DFA of `n` states (one part).
    pub fn states(n: u64) -> DfaBits {
        DfaBits {
            domain: n,
            parts: Vec::new(),
        }
    }
}

impl Layout {
    /// The variable numbers of `names` (as [`Layout::var_names`] spells them), which must
    /// name every variable once: an ordering file's `levels`, top first.
    ///
    /// # Errors
    /// The first unknown, repeated or missing name.
    pub fn order_of_names(&self, names: &[String]) -> Result<Vec<u32>, String> {
        let index: std::collections::HashMap<&str, u32> = self
            .var_names
            .iter()
            .enumerate()
            .map(|(v, n)| (n.as_str(), v as u32))
            .collect();
        let mut seen = vec![false; self.var_names.len()];
        let mut order = Vec::with_capacity(names.len());
        for n in names {
            let Some(&v) = index.get(n.as_str()) else {
                return Err(format!(
                    "levels: no variable `{n}` in this model (its variables: {})",
                    self.var_names.join(", ")
                ));
            };
            if std::mem::replace(&mut seen[v as usize], true) {
                return Err(format!("levels: `{n}` is listed twice"));
            }
            order.push(v);
        }
        if let Some(v) = seen.iter().position(|&s| !s) {
            return Err(format!(
                "levels: `{}` is missing; list every variable of the model once ({} of {} listed)",
                self.var_names[v],
                names.len(),
                self.var_names.len()
            ));
        }
        Ok(order)
    }

    /// The blocks a reordering keeps together, each in the level order `order` (the
    /// variables from the top down) gives it: each current bit with its next copy, or with
    /// `groups` all bits of a meta-variable, both copies.
    pub fn reorder_blocks(&self, groups: bool, order: &[u32]) -> Vec<Vec<u32>> {
        let mut level = vec![0usize; self.num_vars as usize];
        for (l, &v) in order.iter().enumerate() {
            level[v as usize] = l;
        }
        let mut blocks: Vec<Vec<u32>> = Vec::new();
        for m in &self.metas {
            if groups {
                blocks.push(m.cur.iter().chain(&m.next).copied().collect());
            } else {
                for (i, &c) in m.cur.iter().enumerate() {
                    blocks.push(std::iter::once(c).chain(m.next.get(i).copied()).collect());
                }
            }
        }
        for b in &mut blocks {
            b.sort_by_key(|&v| level[v as usize]);
        }
        blocks.retain(|b| !b.is_empty());
        blocks
    }

    /// Lays out the state meta-variables `state` (name and domain, in the encoding's
    /// order), the DFA variable `dfa` and an action variable with `actions` values, as
    /// `ordering` says.
    ///
    /// # Errors
    /// An [`OrderingError`] when `ordering.state` names an unknown variable, repeats one or
    /// leaves one out, or `ordering.dfa` (or `state`) names a part the DFA does not have.
    pub fn new(
        state: &[(String, u64)],
        dfa: &DfaBits,
        actions: u64,
        ordering: &Ordering,
    ) -> Result<Layout, OrderingError> {
        Self::with_counter(state, dfa, actions, None, ordering)
    }

    /// [`Layout::new`] with an interventions counter of `counter` values (reactive games).
    ///
    /// # Errors
    /// As [`Layout::new`].
    pub fn with_counter(
        state: &[(String, u64)],
        dfa_bits: &DfaBits,
        actions: u64,
        counter: Option<u64>,
        ordering: &Ordering,
    ) -> Result<Layout, OrderingError> {
        let err = |m: String| OrderingError {
            origin: ordering.source.clone(),
            message: m,
        };
        let mut metas: Vec<MetaVar> = Vec::new();
        let mk = |name: &str, domain: u64| MetaVar {
            name: name.into(),
            domain: domain.max(1),
            cur: Vec::new(),
            next: Vec::new(),
        };
        for (n, d) in state {
            metas.push(mk(n, *d));
        }
        let state_idx: Vec<usize> = (0..state.len()).collect();
        metas.push(mk("q", dfa_bits.domain));
        let dfa = metas.len() - 1;
        metas.push(mk("action", actions));
        let action = metas.len() - 1;
        let counter_meta = counter.map(|c| {
            metas.push(mk("interventions", c));
            metas.len() - 1
        });
        for m in &mut metas {
            let b = bits_for(m.domain);
            m.cur = vec![0; b];
            m.next = vec![0; b];
        }
        metas[action].next = Vec::new();
        // The order of a run of bits `lo..hi` of one variable.
        let order = |lo: usize, hi: usize| -> Vec<usize> {
            if ordering.msb_first {
                (lo..hi).rev().collect()
            } else {
                (lo..hi).collect()
            }
        };
        // The DFA's pieces: each part's bits (named q0, q1, ...), and the rest (the sink's
        // bit above the parts') at the top of the dfa group.
        let qbits = metas[dfa].cur.len();
        let spans: Vec<(usize, usize)> = if dfa_bits.parts.len() > 1 {
            dfa_bits
                .parts
                .iter()
                .map(|&(o, w)| (o as usize, (o + w) as usize))
                .collect()
        } else {
            vec![(0, qbits)]
        };
        let part_of = |name: &str| -> Option<usize> {
            name.strip_prefix('q')
                .and_then(|k| k.parse::<usize>().ok())
                .filter(|&k| k < spans.len() && name == format!("q{k}"))
        };
        let parts_list = format!(
            "the task's DFA has {} part{}: {}",
            spans.len(),
            if spans.len() == 1 { "" } else { "s" },
            (0..spans.len())
                .map(|k| format!("q{k}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let unknown_part =
            |key: &str, n: &str| err(format!("{key}: unknown name `{n}` ({parts_list})"));
        let in_parts: usize = spans.iter().map(|&(lo, hi)| hi - lo).sum();
        let rest: Vec<usize> = (in_parts..qbits).collect();
        // Placement order inside the state group: state variables and DFA parts.
        let mut placed: Vec<(usize, Vec<usize>)> = Vec::new();
        let mut seen_state = vec![false; state.len()];
        let mut seen_part = vec![false; spans.len()];
        if let Some(c) = counter_meta {
            placed.push((c, order(0, metas[c].cur.len())));
        }
        for n in &ordering.state {
            if let Some(i) = state.iter().position(|(m, _)| m == n) {
                if std::mem::replace(&mut seen_state[i], true) {
                    return Err(err(format!("state: `{n}` given twice")));
                }
                placed.push((i, order(0, metas[i].cur.len())));
            } else if let Some(k) = part_of(n) {
                if std::mem::replace(&mut seen_part[k], true) {
                    return Err(err(format!("state: `{n}` given twice")));
                }
                placed.push((dfa, order(spans[k].0, spans[k].1)));
            } else {
                return Err(err(format!(
                    "state: unknown name `{n}` (this encoding's state variables: {}; {parts_list})",
                    state
                        .iter()
                        .map(|s| s.0.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                )));
            }
        }
        // State variables not listed follow, in the encoding's own order.
        for i in 0..state.len() {
            if !seen_state[i] {
                placed.push((i, order(0, metas[i].cur.len())));
            }
        }
        // The dfa group: the rest, the listed parts, then the others (from the last part
        // down with the most significant bit first, so that the default is one binary
        // number as for any variable).
        let mut dfa_items: Vec<(usize, Vec<usize>)> = Vec::new();
        let mut listed = vec![false; spans.len()];
        for n in &ordering.dfa {
            let k = part_of(n).ok_or_else(|| unknown_part("dfa", n))?;
            if seen_part[k] {
                return Err(err(format!("dfa: `{n}` is placed in `state` too")));
            }
            if std::mem::replace(&mut listed[k], true) {
                return Err(err(format!("dfa: `{n}` given twice")));
            }
            dfa_items.push((dfa, order(spans[k].0, spans[k].1)));
        }
        let mut others: Vec<usize> = (0..spans.len())
            .filter(|&k| !listed[k] && !seen_part[k])
            .collect();
        if ordering.msb_first {
            others.reverse();
        }
        dfa_items.extend(
            others
                .into_iter()
                .map(|k| (dfa, order(spans[k].0, spans[k].1))),
        );
        if !rest.is_empty() {
            let top = (dfa, order(rest[0], qbits));
            if ordering.msb_first {
                dfa_items.insert(0, top);
            } else {
                dfa_items.push(top);
            }
        }
        let mut next_var = 0u32;
        let mut var_names: Vec<String> = Vec::new();
        let groups: Vec<Vec<(usize, Vec<usize>)>> = ordering
            .groups
            .iter()
            .map(|&g| match g {
                Group::Action => vec![(action, order(0, metas[action].cur.len()))],
                Group::Dfa => dfa_items.clone(),
                Group::State => placed.clone(),
            })
            .collect();
        let mut assign =
            |metas: &mut Vec<MetaVar>, m: usize, k: usize, c: Copy, names: &mut Vec<String>| {
                let v = next_var;
                next_var += 1;
                match c {
                    Copy::Cur => metas[m].cur[k] = v,
                    Copy::Next => metas[m].next[k] = v,
                }
                names.push(format!(
                    "{}.{k}{}",
                    metas[m].name,
                    if c == Copy::Next { "'" } else { "" }
                ));
            };
        if ordering.interleave {
            for items in &groups {
                for (m, bits) in items {
                    for &k in bits {
                        assign(&mut metas, *m, k, Copy::Cur, &mut var_names);
                        if *m != action {
                            assign(&mut metas, *m, k, Copy::Next, &mut var_names);
                        }
                    }
                }
            }
        } else {
            // Blocked: every current bit (all groups, in group order) above every next bit
            // (the row/column layout of matrix diagrams).
            for c in [Copy::Cur, Copy::Next] {
                for items in &groups {
                    for (m, bits) in items {
                        if c == Copy::Next && *m == action {
                            continue;
                        }
                        for &k in bits {
                            assign(&mut metas, *m, k, c, &mut var_names);
                        }
                    }
                }
            }
        }
        Ok(Layout {
            metas,
            action,
            dfa,
            state: state_idx,
            counter: counter_meta,
            num_vars: next_var,
            var_names,
        })
    }

    /// The literals that say meta-variable `m` (copy `c`) has value `v`.
    pub fn assignment(&self, m: usize, c: Copy, v: u64) -> Vec<(u32, bool)> {
        self.metas[m]
            .vars(c)
            .iter()
            .enumerate()
            .map(|(k, &x)| (x, v >> k & 1 == 1))
            .collect()
    }

    /// The BDD of `m = v` (copy `c`).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn cube(&self, bm: &BddManager, m: usize, c: Copy, v: u64) -> Result<Bdd, DdError> {
        let mut f = bm.t();
        for (x, b) in self.assignment(m, c, v) {
            f = f.and(&if b { bm.var(x)? } else { bm.not_var(x)? })?;
        }
        Ok(f)
    }

    /// The BDD of `m < domain` (copy `c`): the encodings that stand for values.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn range(&self, bm: &BddManager, m: usize, c: Copy) -> Result<Bdd, DdError> {
        let meta = &self.metas[m];
        if meta.domain >= 1u64 << meta.bits() {
            return Ok(bm.t());
        }
        let mut f = bm.f();
        for v in 0..meta.domain {
            f = f.or(&self.cube(bm, m, c, v)?)?;
        }
        Ok(f)
    }

    /// The BDD of `m = m'` (the current and next copies agree).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn unchanged(&self, bm: &BddManager, m: usize) -> Result<Bdd, DdError> {
        let meta = &self.metas[m];
        let mut f = bm.t();
        for k in 0..meta.bits() {
            f = f.and(&bm.var(meta.cur[k])?.iff(&bm.var(meta.next[k])?)?)?;
        }
        Ok(f)
    }

    /// The variables of the given meta-variables, one copy.
    pub fn vars(&self, metas: &[usize], c: Copy) -> Vec<u32> {
        metas
            .iter()
            .flat_map(|&m| self.metas[m].vars(c).iter().copied())
            .collect()
    }

    /// The renaming from next to current copies of the given meta-variables.
    pub fn next_to_cur(&self, metas: &[usize]) -> Vec<(u32, u32)> {
        metas
            .iter()
            .flat_map(|&m| {
                self.metas[m]
                    .next
                    .iter()
                    .copied()
                    .zip(self.metas[m].cur.iter().copied())
            })
            .collect()
    }

    /// The renaming from current to next copies.
    pub fn cur_to_next(&self, metas: &[usize]) -> Vec<(u32, u32)> {
        self.next_to_cur(metas)
            .into_iter()
            .map(|(a, b)| (b, a))
            .collect()
    }

    /// The value of meta-variable `m` (copy `c`) under an assignment.
    pub fn decode(&self, m: usize, c: Copy, value_of: &dyn Fn(u32) -> bool) -> u64 {
        self.metas[m]
            .vars(c)
            .iter()
            .enumerate()
            .fold(0u64, |acc, (k, &x)| acc | (u64::from(value_of(x)) << k))
    }

    /// The state meta-variables followed by the DFA variable (the product's state).
    pub fn product_state(&self) -> Vec<usize> {
        let mut v = self.state.clone();
        v.push(self.dfa);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encoding::EncodingKind;

    #[test]
    fn layouts_follow_the_ordering() {
        let st = vec![("red".to_string(), 5), ("blue".to_string(), 5)];
        let o = Ordering::default_for(EncodingKind::Object);
        let l = Layout::new(&st, &DfaBits::states(3), 4, &o).unwrap();
        // action (2 bits), q (2 bits x 2), red (3 x 2), blue (3 x 2): 2 + 4 + 12.
        assert_eq!(l.num_vars, 18);
        assert_eq!(l.var_names[..4], ["action.1", "action.0", "q.1", "q.1'"]);
        assert_eq!(l.metas[0].cur, vec![10, 8, 6]);
        assert_eq!(l.metas[0].next, vec![11, 9, 7]);
        let mut o2 = Ordering::default_for(EncodingKind::Object);
        o2.groups = [Group::State, Group::Dfa, Group::Action];
        o2.state = vec!["blue".into(), "red".into()];
        o2.interleave = false;
        o2.msb_first = false;
        let l2 = Layout::new(&st, &DfaBits::states(3), 4, &o2).unwrap();
        assert_eq!(
            l2.var_names[..6],
            ["blue.0", "blue.1", "blue.2", "red.0", "red.1", "red.2"]
        );
        // Blocked: all current bits (state, q, action) above all next bits.
        assert_eq!(l2.var_names[6..10], ["q.0", "q.1", "action.0", "action.1"]);
        assert_eq!(l2.var_names[10], "blue.0'");
        assert_eq!(*l2.var_names.last().unwrap(), "q.1'");
        // A partial list puts the named variables first.
        o2.state = vec!["red".into()];
        let l3 = Layout::new(&st, &DfaBits::states(3), 4, &o2).unwrap();
        assert_eq!(l3.var_names[..2], ["red.0", "red.1"]);
        o2.state = vec!["green".into()];
        assert!(Layout::new(&st, &DfaBits::states(3), 4, &o2)
            .unwrap_err()
            .message
            .contains("unknown name `green`"));
    }

    /// A symbolic DFA of three parts (2, 1 and 2 bits, a sink bit above): by default one
    /// binary number; `dfa` orders the parts, `state` places one among the state variables.
    #[test]
    fn dfa_parts_are_placed_as_the_ordering_says() {
        let st = vec![("red".to_string(), 3u64), ("blue".to_string(), 3u64)];
        let q = DfaBits {
            domain: 1 << 6,
            parts: vec![(0, 2), (2, 1), (3, 2)],
        };
        let mut o = Ordering::default_for(EncodingKind::Object);
        o.groups = [Group::Dfa, Group::State, Group::Action];
        let cur = |l: &Layout| -> Vec<String> {
            l.var_names
                .iter()
                .filter(|n| !n.ends_with('\''))
                .cloned()
                .collect()
        };
        let l = Layout::new(&st, &q, 4, &o).unwrap();
        assert_eq!(cur(&l)[..6], ["q.5", "q.4", "q.3", "q.2", "q.1", "q.0"]);
        o.dfa = vec!["q0".into(), "q2".into()];
        o.state = vec!["blue".into(), "q1".into()];
        let l = Layout::new(&st, &q, 4, &o).unwrap();
        assert_eq!(
            cur(&l)[..11],
            [
                "q.5", "q.1", "q.0", "q.4", "q.3", "blue.1", "blue.0", "q.2", "red.1", "red.0",
                "action.1"
            ]
        );
        // Every bit of every copy has exactly one variable.
        let mut all: Vec<u32> = l
            .metas
            .iter()
            .flat_map(|m| m.cur.iter().chain(&m.next))
            .copied()
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..l.num_vars).collect::<Vec<_>>());
        let bad = |dfa: &[&str], state: &[&str]| {
            let mut o = o.clone();
            o.dfa = dfa.iter().map(|s| s.to_string()).collect();
            o.state = state.iter().map(|s| s.to_string()).collect();
            Layout::new(&st, &q, 4, &o).unwrap_err().message
        };
        assert!(bad(&["q3"], &[])
            .contains("unknown name `q3` (the task's DFA has 3 parts: q0, q1, q2)"));
        assert!(bad(&["q1", "q1"], &[]).contains("`q1` given twice"));
        assert!(bad(&["q1"], &["q1"]).contains("placed in `state` too"));
        assert!(bad(&["q01"], &[]).contains("unknown name `q01`"));
        assert!(Layout::new(&st, &DfaBits::states(3), 4, &o)
            .unwrap_err()
            .message
            .contains("1 part: q0"));
    }
}
