//! Compressed sparse rows for MDPs: rows are states, each with a range of choices, each
//! choice with a range of (successor, probability) entries.

/// An MDP's transition structure. State `s` has choices `row_start[s]..row_start[s+1]`;
/// choice `c` has entries `col_start[c]..col_start[c+1]` of `succ` and `prob`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sparse {
    /// Start of each state's choices (one more entry than states).
    pub row_start: Vec<usize>,
    /// Start of each choice's entries (one more entry than choices).
    pub col_start: Vec<usize>,
    /// Successor of each entry.
    pub succ: Vec<u32>,
    /// Probability of each entry.
    pub prob: Vec<f64>,
}

impl Sparse {
    /// An empty matrix ready for `push_entry` / `end_choice` / `end_state`.
    pub fn new() -> Self {
        Sparse {
            row_start: vec![0],
            col_start: vec![0],
            succ: Vec::new(),
            prob: Vec::new(),
        }
    }

    /// Adds an entry to the choice being built.
    pub fn push_entry(&mut self, t: u32, p: f64) {
        self.succ.push(t);
        self.prob.push(p);
    }

    /// Closes the choice being built.
    pub fn end_choice(&mut self) {
        self.col_start.push(self.succ.len());
    }

    /// Closes the state being built.
    pub fn end_state(&mut self) {
        self.row_start.push(self.col_start.len() - 1);
    }

    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.row_start.len() - 1
    }

    /// Number of choices.
    pub fn num_choices(&self) -> usize {
        self.col_start.len() - 1
    }

    /// Number of entries.
    pub fn num_entries(&self) -> usize {
        self.succ.len()
    }

    /// The choices of state `s`.
    pub fn choices(&self, s: usize) -> std::ops::Range<usize> {
        self.row_start[s]..self.row_start[s + 1]
    }

    /// The entries of choice `c`, as (successor, probability).
    pub fn entries(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.col_start[c]..self.col_start[c + 1];
        self.succ[r.clone()]
            .iter()
            .map(|&t| t as usize)
            .zip(self.prob[r].iter().copied())
    }

    /// `sum_t P(c, t) x[t]`.
    pub fn choice_value(&self, c: usize, x: &[f64]) -> f64 {
        let r = self.col_start[c]..self.col_start[c + 1];
        self.succ[r.clone()]
            .iter()
            .zip(&self.prob[r])
            .map(|(&t, &p)| p * x[t as usize])
            .sum()
    }

    /// The state owning each choice.
    pub fn choice_owner(&self) -> Vec<u32> {
        let mut owner = vec![0u32; self.num_choices()];
        for s in 0..self.num_states() {
            for c in self.choices(s) {
                owner[c] = s as u32;
            }
        }
        owner
    }

    /// For each state, the choices that have it as a successor, as one flat index
    /// ([`Predecessors`]): two passes over the entries (count, then place), no vector per
    /// state.
    pub fn predecessors(&self) -> Predecessors {
        let n = self.num_states();
        // A choice listing a successor twice counts it once: `last[t]` is the last choice
        // counted for `t` (entries of one choice come together).
        let mut last = vec![u32::MAX; n];
        let mut start = vec![0u32; n + 1];
        for c in 0..self.num_choices() {
            for &t in &self.succ[self.col_start[c]..self.col_start[c + 1]] {
                if last[t as usize] != c as u32 {
                    last[t as usize] = c as u32;
                    start[t as usize + 1] += 1;
                }
            }
        }
        for s in 0..n {
            start[s + 1] += start[s];
        }
        let mut fill: Vec<u32> = start[..n].to_vec();
        let mut choice = vec![0u32; start[n] as usize];
        last.fill(u32::MAX);
        for c in 0..self.num_choices() {
            for &t in &self.succ[self.col_start[c]..self.col_start[c + 1]] {
                let t = t as usize;
                if last[t] != c as u32 {
                    last[t] = c as u32;
                    choice[fill[t] as usize] = c as u32;
                    fill[t] += 1;
                }
            }
        }
        Predecessors {
            start,
            choice,
            owner: self.choice_owner(),
        }
    }
}

/// The predecessor choices of every state of a [`Sparse`] matrix, in compressed rows:
/// state `t`'s are `choice[start[t]..start[t+1]]`, each choice once, in increasing order;
/// `owner[c]` is the state of choice `c`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Predecessors {
    start: Vec<u32>,
    choice: Vec<u32>,
    /// The state of each choice.
    pub owner: Vec<u32>,
}

impl Predecessors {
    /// The choices with `t` among their successors.
    pub fn of(&self, t: usize) -> &[u32] {
        &self.choice[self.start[t] as usize..self.start[t + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::Sparse;

    #[test]
    fn predecessors_list_each_choice_once_in_order() {
        // State 0: choices 0 (to 1, 1 again, 2) and 1 (to 0); state 1: choice 2 (to 2);
        // state 2: no choice.
        let mut m = Sparse::new();
        for t in [1, 1, 2] {
            m.push_entry(t, 0.25);
        }
        m.end_choice();
        m.push_entry(0, 1.0);
        m.end_choice();
        m.end_state();
        m.push_entry(2, 1.0);
        m.end_choice();
        m.end_state();
        m.end_state();
        let p = m.predecessors();
        assert_eq!(p.of(0), &[1]);
        assert_eq!(p.of(1), &[0]);
        assert_eq!(p.of(2), &[0, 2]);
        assert_eq!(p.owner, vec![0, 0, 1]);
    }
}
