//! The sparse solver of the symbolic engine (the architecture of PRISM's and Storm's
//! hybrid engines): model, reachability, product and the qualitative precomputation stay
//! on decision diagrams; the undecided states are then numbered by an offset-labelled BDD
//! (ODD), the product's matrix is read into sparse rows with the human's part of each row
//! stored once per state (the ADDs keep it apart already), and the numeric core, the same
//! code the explicit engine runs, solves them. The lower bounds go back into an ADD for the
//! policy and for queries.

use super::model::Dd;
use super::{Checkpoint, Inputs, SymbolicError};
use crate::dd::{Add, Bdd, DdError, Dim, Odd, IN_NEITHER, IN_OTHER};
use crate::encoding::{Copy, Layout};
use crate::limits::Limits;
use crate::numeric::{self, System};

/// What the sparse solver computed.
pub(crate) struct SparseOutcome {
    /// Lower bounds of every product state (1 on `one`, 0 elsewhere outside the
    /// undecided states), over current variables.
    pub values: Add,
    /// Bounds at the initial product state (`None` under the plain rule).
    pub initial_bounds: Option<(f64, f64)>,
    /// The numeric core's report.
    pub solution: numeric::Solution,
    /// The system, kept for policy improvement.
    sys: crate::numeric::System,
    /// The numbering of the undecided states.
    odd: Odd,
    /// The system's number of each ODD index (`None`: the same).
    rank: Option<Vec<u32>>,
    /// `(state, action bits)` of every choice of the system, in its order.
    choices: Vec<(u32, u32)>,
    /// The action variables, bit `i` of a choice's bits is variable `i`.
    action_vars: Vec<u32>,
}

impl SparseOutcome {
    /// The policy of the undecided states, the one the sound solve read off its bounds
    /// ([`numeric::policy::optimal`]; greedy and policy iteration only after the plain
    /// rule), written back as a BDD over action and current variables beside `decided`,
    /// the choices of the other states.
    pub(crate) fn policy(
        &self,
        dd: &Dd,
        decided: &Bdd,
        tol: f64,
        limits: &Limits,
    ) -> Result<Bdd, SymbolicError> {
        let e = |x| SymbolicError::from_dd("policy", x);
        if self.sys.num_states() == 0 {
            return Ok(decided.clone());
        }
        let local = numeric::policy::optimal(&self.sys, &self.solution, tol, &limits.stop());
        // Back into a BDD: the chosen action bits (plus one) of every state as an ADD, one
        // threshold per action value.
        let code: Vec<f64> = local
            .iter()
            .map(|&c| f64::from(self.choices[c].1) + 1.0)
            .collect();
        let code = match &self.rank {
            Some(r) => r.iter().map(|&j| code[j as usize]).collect(),
            None => code,
        };
        let chosen = dd.am.from_odd(&self.odd, &code).map_err(e)?;
        let mut actions: Vec<u32> = local.iter().map(|&c| self.choices[c].1).collect();
        actions.sort_unstable();
        actions.dedup();
        let mut out = decided.clone();
        for a in actions {
            let states = chosen
                .to_bdd(&dd.bm, |v| v == f64::from(a) + 1.0)
                .map_err(e)?;
            let mut cube = dd.bm.t();
            for (i, &v) in self.action_vars.iter().enumerate() {
                let lit = if a >> i & 1 == 1 {
                    dd.bm.var(v)
                } else {
                    dd.bm.not_var(v)
                };
                cube = cube.and(&lit.map_err(e)?).map_err(e)?;
            }
            out = out.or(&states.and(&cube).map_err(e)?).map_err(e)?;
        }
        Ok(out)
    }
}

/// Bytes the sparse system would take with `counts` ([`entry_counts`]) entries.
pub(crate) fn memory_estimate((human, robot): (u128, u128)) -> u64 {
    // 12 bytes an entry in the system, 16 while it is sorted into rows.
    u64::try_from(human.saturating_add(robot))
        .unwrap_or(u64::MAX)
        .saturating_mul(28)
}

/// The non-zero entries of the human's and the robot's matrices in the rows of `maybe`.
pub(crate) fn entry_counts(
    mx: &super::product::Matrices,
    lay: &Layout,
    am: &crate::dd::AddManager,
    maybe: &Bdd,
) -> Result<(u128, u128), DdError> {
    if maybe.is_false() {
        return Ok((0, 0));
    }
    let m01 = am.from_bdd(maybe)?;
    let mut rows = lay.vars(&lay.product_state(), Copy::Cur);
    rows.extend(lay.vars(&lay.product_state(), Copy::Next));
    let human = mx.human.count_nonzero_within(&m01, &rows)?;
    rows.extend(lay.vars(&[lay.action], Copy::Cur));
    let robot = mx.robot.count_nonzero_within(&m01, &rows)?;
    Ok((human, robot))
}

/// Reads `f`'s entries in the rows numbered by `rows` through hybrid decision diagrams,
/// one per column set `cols` (the undecided, the value-1 and the value-0 next states):
/// `push(row, column, value)` with the undecided successor's index, [`IN_OTHER`] or
/// [`IN_NEITHER`] as the column. An HDD is built once with the ODD offsets on its edges
/// and then walked at a few nanoseconds an entry, where the ODD walk of the ADD
/// ([`Add::for_each_entry`]) took hundreds (temporal4 under `location`, docs/RESULTS.md).
/// `false`, with nothing pushed, unless the three hold all `expected` entries (a
/// successor outside the three sets, or a set too large to number).
fn read_by_hdds(
    f: &Add,
    rows: &Odd,
    cols: [&Odd; 3],
    expected: u128,
    push: &mut dyn FnMut(u32, u64, f64),
) -> Result<bool, DdError> {
    let mut hdds = Vec::with_capacity(3);
    for c in cols {
        match f.to_hdd(rows, c) {
            Err(DdError::Support) => return Ok(false),
            h => hdds.push(h?),
        }
    }
    if hdds
        .iter()
        .map(|h| u128::from(h.num_entries()))
        .sum::<u128>()
        != expected
    {
        return Ok(false);
    }
    hdds[0].for_each(&mut |r, c, v| push(r, u64::from(c), v));
    hdds[1].for_each(&mut |r, _, v| push(r, IN_OTHER, v));
    hdds[2].for_each(&mut |r, _, v| push(r, IN_NEITHER, v));
    Ok(true)
}

/// The undecided states `reach \ (zero | one)` numbered by an ODD (over current and, for
/// columns, next variables), with the ADDs that read a row's mass into the value-1
/// states and out of the numbered states.
///
/// Canonical (the sparse solver): the system's states are the ODD's renumbered by
/// [`Odd::canonical_ranks`] and the masses into the value-0 and value-1 states summed in
/// the order of their values, so the system, and every number the numeric core computes
/// from it, is the same whatever the variable order (`--reorder` changes no bit). The
/// hybrid solver walks its diagrams in level order and keeps the ODD's numbering.
pub(super) struct Numbering {
    pub maybe: Bdd,
    pub odd: Odd,
    pub odd_next: Odd,
    pub next: Vec<u32>,
    pub action_vars: Vec<u32>,
    one_next: Add,
    /// Current to next variables of the product state.
    to_next: Vec<(u32, u32)>,
    /// The system's number of each ODD index (`None`: the same).
    rank: Option<Vec<u32>>,
}

impl Numbering {
    pub(super) fn new(inp: &Inputs<'_>, canonical: bool) -> Result<Numbering, DdError> {
        let lay = inp.lay;
        let ps = lay.product_state();
        let cur = lay.vars(&ps, Copy::Cur);
        let next = lay.vars(&ps, Copy::Next);
        let to_next = lay.cur_to_next(&ps);
        let maybe = inp.p.reach.and_not(inp.zero)?.and_not(inp.one)?;
        let odd = Odd::new(&maybe, &cur)?;
        let odd_next = Odd::new(&maybe.relabel(&to_next)?, &next)?;
        let am = &inp.dd.am;
        let one_next = am.from_bdd(&inp.one.relabel(&to_next)?)?;
        let rank = if canonical {
            odd.canonical_ranks()
        } else {
            None
        };
        Ok(Numbering {
            rank,
            maybe,
            odd,
            odd_next,
            next,
            action_vars: lay.vars(&[lay.action], Copy::Cur),
            one_next,
            to_next,
        })
    }

    pub(super) fn len(&self) -> usize {
        self.odd.len() as usize
    }

    /// The system's number of the ODD's index `i`.
    pub(super) fn at(&self, i: u64) -> u32 {
        match &self.rank {
            Some(r) => r[i as usize],
            None => i as u32,
        }
    }

    /// A vector over the system's numbers, put in the ODD's order.
    pub(super) fn to_odd_order(&self, v: &[f64]) -> Vec<f64> {
        match &self.rank {
            Some(r) => r.iter().map(|&j| v[j as usize]).collect(),
            None => v.to_vec(),
        }
    }

    /// Per row of `dims` (`len` rows): the probability `f` moves to a value-1 state,
    /// summed on the diagram in level order (the hybrid solver's rows).
    pub(super) fn to_one(
        &self,
        f: &Add,
        dims: &[Dim<'_>],
        index: &dyn Fn(&[u64]) -> usize,
        len: usize,
    ) -> Result<Vec<f64>, DdError> {
        let mut mass = vec![0.0; len];
        f.times(&self.one_next)?
            .sum_abstract(&self.next)?
            .for_each_entry(dims, &mut |k, v| mass[index(k)] = v)?;
        Ok(mass)
    }

    /// The choices (enabled actions of the numbered states) numbered by an ODD over the
    /// current and action variables, in level order.
    pub(super) fn choice_odd(&self, inp: &Inputs<'_>) -> Result<Odd, DdError> {
        let mut cv = inp.lay.vars(&inp.lay.product_state(), Copy::Cur);
        cv.extend(&self.action_vars);
        Odd::new(&inp.p.enabled.and(&self.maybe)?, &cv)
    }

    /// The value-1 and the reached value-0 states over the next-state variables: with the
    /// numbered ones, every successor of a numbered state (successors are reachable).
    fn decided_next(&self, inp: &Inputs<'_>) -> Result<[Odd; 2], DdError> {
        let one = inp.one.relabel(&self.to_next)?;
        let zero = inp.p.reach.and_not(&self.maybe)?.and_not(inp.one)?;
        Ok([
            Odd::new(&one, &self.next)?,
            Odd::new(&zero.relabel(&self.to_next)?, &self.next)?,
        ])
    }

    /// The next state's dimension of a canonical read: numbered when undecided, else
    /// keyed [`IN_OTHER`] for a value-1 state (`one`, of [`Numbering::decided_next`]) and
    /// [`IN_NEITHER`] for a value-0 one.
    fn next_split<'a>(&'a self, one: &'a Odd) -> Dim<'a> {
        Dim::Split {
            numbered: &self.odd_next,
            other: one,
        }
    }

    /// The lower bounds back as an ADD over all product states (1 on `one`), and the
    /// bounds at the initial state (`None` when the solution has no upper bounds).
    pub(super) fn finish(
        &self,
        inp: &Inputs<'_>,
        solution: &numeric::Solution,
    ) -> Result<(Add, Option<(f64, f64)>), DdError> {
        let am = &inp.dd.am;
        let values = am
            .from_odd(&self.odd, &self.to_odd_order(&solution.lower))?
            .plus(&am.from_bdd(inp.one)?)?;
        // The initial state's bounds: from the vectors when it is undecided.
        let init = inp.initial.pick_path().unwrap_or_default();
        let at = self
            .odd
            .index(&|v| init.iter().any(|&(x, b)| x == v && b))
            .map(|i| self.at(i));
        let initial_bounds = match (&solution.upper, at) {
            (None, _) => None,
            (Some(u), Some(i)) => Some((solution.lower[i as usize], u[i as usize])),
            (Some(_), None) => {
                let v = if inp.initial.and(inp.one)?.is_false() {
                    0.0
                } else {
                    1.0
                };
                Some((v, v))
            }
        };
        Ok((values, initial_bounds))
    }
}

/// Per row (`len` rows), the masses `parts` of that row summed from the smallest up: the
/// same sum whatever order a walk met them in (the variable order does not change it).
fn sums_by_value(mut parts: Vec<(u32, f64)>, len: usize) -> Vec<f64> {
    parts.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut mass = vec![0.0; len];
    for (r, v) in parts {
        mass[r as usize] += v;
    }
    mass
}

/// `items` in the order of `(row(x), key(x))` for `rows` rows, where no pair repeats, and
/// where each row starts (`rows + 1` offsets): grouped by row with a counting sort (two
/// linear passes), then each row's few items sorted by key. On temporal4 under `location`
/// this replaced three sorts of about a million entries each (docs/RESULTS.md).
fn by_row<T: std::marker::Copy>(
    items: &[T],
    rows: usize,
    row: impl Fn(&T) -> u32,
    key: impl Fn(&T) -> u32,
) -> (Vec<T>, Vec<usize>) {
    let mut start = vec![0usize; rows + 1];
    for x in items {
        start[row(x) as usize + 1] += 1;
    }
    for r in 0..rows {
        start[r + 1] += start[r];
    }
    let mut next = start.clone();
    let mut out: Vec<T> = items.to_vec();
    for x in items {
        let at = &mut next[row(x) as usize];
        out[*at] = *x;
        *at += 1;
    }
    for r in 0..rows {
        out[start[r]..start[r + 1]].sort_unstable_by_key(&key);
    }
    (out, start)
}

/// Solves the undecided states `reach \ (zero | one)`: interval iteration, the plain rule,
/// or the bounded horizon, as `cfg` says.
pub(crate) fn solve(inp: &Inputs<'_>, ck: &mut Checkpoint) -> Result<SparseOutcome, SymbolicError> {
    let e = |x| SymbolicError::from_dd("solve (numbering)", x);
    let Inputs {
        cfg,
        limits,
        progress,
        lay,
        ..
    } = *inp;
    ck.phase("solve (numbering)", progress);
    let mx = inp.mx().map_err(e)?;
    let num = Numbering::new(inp, true).map_err(e)?;
    let odd = &num.odd;
    let action_vars = num.action_vars.clone();
    let n = num.len();
    let err = e;
    let choice_dims = [Dim::Numbered(odd), Dim::Bits(&action_vars)];
    let [one_next, zero_next] = num.decided_next(inp).map_err(e)?;
    let cols = [&num.odd_next, &one_next, &zero_next];
    let choice_odd = num.choice_odd(inp).map_err(e)?;
    let (human_entries, robot_entries) = match &inp.counted {
        Some((maybe, counts)) if *maybe == num.maybe => *counts,
        _ => entry_counts(mx, lay, &inp.dd.am, &num.maybe).map_err(e)?,
    };
    // The human's part (once per state) and the robot's (per choice) are read from their
    // ADDs on two threads: the reads only look at the diagrams.
    let human = || -> Result<_, DdError> {
        let mut shared: Vec<(u32, u32, f64)> = Vec::new();
        let (mut one, mut zero) = (Vec::new(), Vec::new());
        let mut push = |r: u64, t: u64, v: f64| {
            let s = num.at(r);
            match t {
                IN_OTHER => one.push((s, v)),
                IN_NEITHER => zero.push((s, v)),
                t => shared.push((s, num.at(t), v)),
            }
        };
        if !read_by_hdds(&mx.human, odd, cols, human_entries, &mut |r, t, v| {
            push(u64::from(r), t, v)
        })? {
            mx.human.for_each_entry(
                &[Dim::Numbered(odd), num.next_split(&one_next)],
                &mut |k, v| push(k[0], k[1], v),
            )?;
        }
        let sh_const = sums_by_value(one, n);
        let sh_zero = sums_by_value(zero, n);
        let (shared, sh_start) = by_row(&shared, n, |x| x.0, |x| x.1);
        Ok((shared, sh_start, sh_const, sh_zero))
    };
    // The choices (enabled actions) and their own parts.
    let robot = || -> Result<_, DdError> {
        // In level order, which is the choice ODD's.
        let mut walked: Vec<(u32, u32)> = Vec::new();
        mx.enabled01.for_each_entry(&choice_dims, &mut |k, _| {
            walked.push((num.at(k[0]), k[1] as u32))
        })?;
        // The choices of state `s` are `first[s]..first[s + 1]`, a few actions each.
        let (choices, first) = by_row(&walked, n, |c| c.0, |c| c.1);
        let index_of = |s: u32, a: u32| -> u32 {
            let s = s as usize;
            (first[s]
                + choices[first[s]..first[s + 1]]
                    .iter()
                    .position(|c| c.1 == a)
                    .expect("every robot entry belongs to an enabled action")) as u32
        };
        let mut own: Vec<(u32, u32, f64)> = Vec::new();
        let (mut one, mut zero) = (Vec::new(), Vec::new());
        let mut push = |c: u32, t: u64, v: f64| match t {
            IN_OTHER => one.push((c, v)),
            IN_NEITHER => zero.push((c, v)),
            t => own.push((c, num.at(t), v)),
        };
        let by_hdds = walked.len() as u64 == choice_odd.len() && {
            let index: Vec<u32> = walked.iter().map(|&(s, a)| index_of(s, a)).collect();
            read_by_hdds(
                &mx.robot,
                &choice_odd,
                cols,
                robot_entries,
                &mut |j, t, v| push(index[j as usize], t, v),
            )?
        };
        if !by_hdds {
            mx.robot.for_each_entry(
                &[
                    Dim::Numbered(odd),
                    Dim::Bits(&action_vars),
                    num.next_split(&one_next),
                ],
                &mut |k, v| push(index_of(num.at(k[0]), k[1] as u32), k[2], v),
            )?;
        }
        let own_const = sums_by_value(one, choices.len());
        let own_zero = sums_by_value(zero, choices.len());
        let (own, own_start) = by_row(&own, choices.len(), |x| x.0, |x| x.1);
        Ok((choices, first, own, own_start, own_const, own_zero))
    };
    let (h, r) = std::thread::scope(|sc| {
        let h = sc.spawn(human);
        let r = robot();
        (h.join().expect("the human part's walk does not panic"), r)
    });
    let (shared, sh_start, sh_const, sh_zero) = h.map_err(err)?;
    let (choices, first, own, own_start, own_const, own_zero) = r.map_err(err)?;
    ck.check()?;
    // The rows as they are: entries sorted by state (shared) and by choice (own), the
    // choices by state, with where each starts.
    let sys = System {
        sh_start,
        sh_col: shared.iter().map(|x| x.1).collect(),
        sh_prob: shared.iter().map(|x| x.2).collect(),
        sh_const,
        sh_zero,
        own: numeric::Sparse {
            row_start: first,
            col_start: own_start,
            succ: own.iter().map(|x| x.1).collect(),
            prob: own.iter().map(|x| x.2).collect(),
        },
        own_const,
        own_zero,
    };
    drop((shared, own));
    ck.phase("solve", progress);
    let solution = numeric::solve(&sys, cfg, limits, progress)?;
    let (values, initial_bounds) = num
        .finish(inp, &solution)
        .map_err(|x| SymbolicError::from_dd("solve", x))?;
    ck.check()?;
    Ok(SparseOutcome {
        values,
        initial_bounds,
        solution,
        sys,
        rank: num.rank,
        odd: num.odd,
        choices,
        action_vars,
    })
}
