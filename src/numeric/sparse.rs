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

    /// For each state, the choices that have it as a successor (with repetitions removed).
    pub fn predecessor_choices(&self) -> Vec<Vec<u32>> {
        let mut pred: Vec<Vec<u32>> = vec![Vec::new(); self.num_states()];
        for c in 0..self.num_choices() {
            for (t, _) in self.entries(c) {
                if pred[t].last() != Some(&(c as u32)) {
                    pred[t].push(c as u32);
                }
            }
        }
        pred
    }
}
