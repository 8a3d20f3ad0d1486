//! # Scenario generator
//!
//! Writes scenario files (SPEC 2 text) of the scalable families used for scale studies:
//! `tower`, `arches`, `pyramid` and `grid`. Generation is a pure function from parameters
//! to TOML text; writing the file is the command line's job. Every generated file is read
//! back by the scenario reader in the tests.

use std::fmt::Write;

/// A family of scalable scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Family {
    /// N locations stacked on each other; the task is to fill the top one.
    Tower,
    /// A row of arches (supports and tops resting on two adjacent supports), with a cap on
    /// the last top when N is even; the task is to fill every location. N = 3, 4, 5 are
    /// the paper's blocks3, blocks4 and blocks5.
    Arches,
    /// A pyramid built row by row (each cell resting on the two below it), filled until N
    /// locations; N = 6 is the 3-2-1 pyramid of blocks6.
    Pyramid,
    /// An R x C grid of cells with N blocks in `else`; the goal is N cells of the diagonal
    /// (or of the first row) occupied, in any permutation.
    Grid,
    /// Quantitative (Pmax = 0.375^N): the spots `r0c0 .. r0c(N-1)` of a 3 x N grid each
    /// occupied while the human is away, in this order, never holding a block while the
    /// human is near; N = 3 is the bundled `temporal3`.
    Temporal,
    /// Quantitative (Pmax < 1): a tower of N whose bottom block `b1` must stay at the
    /// bottom once placed and whose top must be `b2`, while the human may take blocks off.
    GuardedTower,
    /// Quantitative (Pmax < 1): a pyramid of N cells whose apex must be `b1` and whose
    /// first corner, once filled, stays filled (a safety clause the human can break).
    GuardedPyramid,
    /// A tower of N whose bottom block must be `b1` and top block `b2`, the other blocks
    /// alike (Pmax = 1): a few named blocks among many interchangeable ones, the case of
    /// the `class` encoding.
    NamedTower,
    /// Many subgoals (issue 15): N cells `c1 .. cN` of a row, each to be occupied at some
    /// step while the human is away, in any order, by the one block the robot carries,
    /// never holding it while the human is near. The minimal DFA has `2^N` (+1) states;
    /// the symbolic DFA (`--dfa-form symbolic`) has N two-state parts and one safety part.
    Subgoals,
}

impl Family {
    /// The family's name as `gen` and `scale` spell it.
    pub fn name(self) -> &'static str {
        match self {
            Family::Tower => "tower",
            Family::Arches => "arches",
            Family::Pyramid => "pyramid",
            Family::Grid => "grid",
            Family::Temporal => "temporal",
            Family::GuardedTower => "guarded-tower",
            Family::GuardedPyramid => "guarded-pyramid",
            Family::NamedTower => "named-tower",
            Family::Subgoals => "subgoals",
        }
    }
}

/// Goal of the `grid` family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GridGoal {
    /// Cells `r0c0`, `r1c1`, ... occupied.
    Diagonal,
    /// Cells `r0c0`, `r0c1`, ... occupied.
    Row,
}

/// Parameters of a generated scenario.
#[derive(Clone, Debug)]
pub struct GenParams {
    /// Which family.
    pub family: Family,
    /// Number of blocks.
    pub blocks: usize,
    /// Grid rows (grid family; default: the number of blocks).
    pub rows: Option<usize>,
    /// Grid columns (grid family; default: the number of blocks).
    pub cols: Option<usize>,
    /// Grid goal.
    pub goal: GridGoal,
    /// `robot.success`.
    pub success: f64,
    /// `human.noop`.
    pub noop: f64,
}

impl Default for GenParams {
    fn default() -> Self {
        GenParams {
            family: Family::Arches,
            blocks: 3,
            rows: None,
            cols: None,
            goal: GridGoal::Diagonal,
            success: 0.9,
            noop: 0.4,
        }
    }
}

/// A location with what it rests on.
struct Loc {
    name: String,
    rests_on: Vec<String>,
}

/// A generated table: its locations, the locations of the goal, the grid (rows, columns)
/// if any, and a sentence on what the instance is.
type Layout = (Vec<Loc>, Vec<String>, Option<(usize, usize)>, String);

fn loc(name: impl Into<String>, rests_on: &[&str]) -> Loc {
    Loc {
        name: name.into(),
        rests_on: rests_on.iter().map(|s| s.to_string()).collect(),
    }
}

/// The locations of the `arches` family for `n >= 3` blocks.
fn arches(n: usize) -> Vec<Loc> {
    let k = (n - 1) / 2; // number of arches
    let mut out: Vec<Loc> = (1..=k + 1).map(|i| loc(format!("s{i}"), &[])).collect();
    for i in 1..=k {
        out.push(loc(
            format!("a{i}"),
            &[&format!("s{i}"), &format!("s{}", i + 1)],
        ));
    }
    if n.is_multiple_of(2) {
        out.push(loc("cap", &[&format!("a{k}")]));
    }
    out
}

/// The locations of the `pyramid` family: rows from the bottom, filled until `n` cells.
fn pyramid(n: usize) -> Vec<Loc> {
    let mut w = 1;
    while w * (w + 1) / 2 < n {
        w += 1;
    }
    let mut out = Vec::new();
    'rows: for r in 0..w {
        for i in 0..w - r {
            if out.len() == n {
                break 'rows;
            }
            if r == 0 {
                out.push(loc(format!("p{r}_{i}"), &[]));
            } else {
                out.push(loc(
                    format!("p{r}_{i}"),
                    &[&format!("p{}_{i}", r - 1), &format!("p{}_{}", r - 1, i + 1)],
                ));
            }
        }
    }
    out
}

/// Writes the scenario file of a family member.
///
/// # Errors
/// A sentence when the parameters do not make a scenario (too few blocks for the family, a
/// grid goal that does not fit the grid).
pub fn generate(p: &GenParams) -> Result<String, String> {
    let n = p.blocks;
    match p.family {
        Family::Temporal => return temporal(n),
        Family::Subgoals => return subgoals(n),
        Family::GuardedTower | Family::GuardedPyramid | Family::NamedTower => return guarded(p),
        _ => {}
    }
    let mut s = String::new();
    let name = format!("{}{n}", p.family.name());
    let (locs, goal, grid, what): Layout = match p.family {
        Family::Tower => {
            if n < 1 {
                return Err("tower needs at least 1 block".into());
            }
            let locs: Vec<Loc> = (1..=n)
                .map(|i| {
                    if i == 1 {
                        loc("t1", &[])
                    } else {
                        loc(format!("t{i}"), &[&format!("t{}", i - 1)])
                    }
                })
                .collect();
            (
                locs,
                vec![format!("t{n}")],
                None,
                format!("a tower of {n} blocks"),
            )
        }
        Family::Arches => {
            if n < 3 {
                return Err("arches needs at least 3 blocks".into());
            }
            let locs = arches(n);
            let goal = locs.iter().map(|l| l.name.clone()).collect();
            (
                locs,
                goal,
                None,
                format!(
                    "a row of {} arch(es){}",
                    (n - 1) / 2,
                    if n.is_multiple_of(2) {
                        " with a cap"
                    } else {
                        ""
                    }
                ),
            )
        }
        Family::Pyramid => {
            if n < 1 {
                return Err("pyramid needs at least 1 block".into());
            }
            let locs = pyramid(n);
            let goal = locs.iter().map(|l| l.name.clone()).collect();
            (locs, goal, None, format!("a pyramid of {n} blocks"))
        }
        Family::Grid => {
            let rows = p.rows.unwrap_or(n);
            let cols = p.cols.unwrap_or(n);
            if n < 1 || rows < 1 || cols < 1 {
                return Err("grid needs at least 1 block, row and column".into());
            }
            let goal: Vec<String> = match p.goal {
                GridGoal::Diagonal => {
                    if n > rows.min(cols) {
                        return Err(format!(
                            "a diagonal of {n} cells does not fit a {rows} x {cols} grid"
                        ));
                    }
                    (0..n).map(|i| format!("r{i}c{i}")).collect()
                }
                GridGoal::Row => {
                    if n > cols {
                        return Err(format!("a row of {n} cells does not fit {cols} columns"));
                    }
                    (0..n).map(|i| format!("r0c{i}")).collect()
                }
            };
            let g = match p.goal {
                GridGoal::Diagonal => "diagonal",
                GridGoal::Row => "first row",
            };
            (
                Vec::new(),
                goal,
                Some((rows, cols)),
                format!("{n} blocks on the {g} of a {rows} x {cols} grid"),
            )
        }
        Family::Temporal
        | Family::GuardedTower
        | Family::GuardedPyramid
        | Family::NamedTower
        | Family::Subgoals => {
            unreachable!("written above")
        }
    };
    let _ = writeln!(s, "# Generated by `probsynth gen`: {what}.");
    let _ = writeln!(
        s,
        "# All blocks start in `else`; the robot's actions succeed with {}, the human",
        p.success
    );
    let _ = writeln!(
        s,
        "# does nothing with {} and otherwise makes one of its legal moves, uniformly.",
        p.noop
    );
    let _ = writeln!(s, "name = \"{name}\"");
    let _ = writeln!(s, "description = \"{what}\"\n");
    let _ = writeln!(s, "[domain]");
    if !locs.is_empty() {
        let names: Vec<String> = locs.iter().map(|l| format!("\"{}\"", l.name)).collect();
        let _ = writeln!(s, "locations = [{}]", names.join(", "));
        let rests: Vec<String> = locs
            .iter()
            .filter(|l| !l.rests_on.is_empty())
            .map(|l| {
                let on: Vec<String> = l.rests_on.iter().map(|r| format!("\"{r}\"")).collect();
                format!("{} = [{}]", l.name, on.join(", "))
            })
            .collect();
        if !rests.is_empty() {
            let _ = writeln!(s, "rests_on = {{ {} }}", rests.join(", "));
        }
    }
    if let Some((r, c)) = grid {
        let _ = writeln!(s, "grid = {{ rows = {r}, cols = {c} }}");
    }
    let _ = writeln!(s, "objects = [");
    for i in 1..=n {
        let _ = writeln!(s, "  {{ name = \"b{i}\", at = \"else\" }},");
    }
    let _ = writeln!(s, "]\n");
    let _ = writeln!(
        s,
        "[robot]\nsuccess = {}\non_failure = \"stay\"\n",
        p.success
    );
    let _ = writeln!(s, "[human]\nnoop = {}\n", p.noop);
    let conj: Vec<String> = goal.iter().map(|g| format!("occupied({g})")).collect();
    let _ = writeln!(
        s,
        "[task]\nltlf = \"F goal\"\ndefine = {{ goal = \"{}\" }}",
        conj.join(" & ")
    );
    Ok(s)
}

/// The `temporal` family: `temporal3` generalised to N spots on a 3 x N grid.
fn temporal(n: usize) -> Result<String, String> {
    if n < 1 {
        return Err("temporal needs at least 1 block".into());
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Generated by `probsynth gen temporal --blocks {n}`: the spots r0c0 .. r0c{} of a",
        n - 1
    );
    let _ = writeln!(
        s,
        "# 3 x {n} grid each occupied while the human is away, in this order, and the robot never"
    );
    let _ = writeln!(
        s,
        "# holds a block while the human is near (temporal3 is N = 3)."
    );
    let _ = writeln!(s, "#");
    let _ = writeln!(
        s,
        "# Exact Pmax = 0.375^{n} = {:.12}. Argument (as in temporal3): the human is `near`",
        0.375f64.powi(n as i32)
    );
    let _ = writeln!(
        s,
        "# (reaching else and rows 1-2) or `away` (reaching only else). Holding a block while the"
    );
    let _ = writeln!(
        s,
        "# human is near violates the task for good, so each block is picked and placed while"
    );
    let _ = writeln!(
        s,
        "# the human is away, and a spot only counts while the human is away. The robot waits"
    );
    let _ = writeln!(
        s,
        "# near-free (a pick while away leaves the human away or brings it back); per step while"
    );
    let _ = writeln!(
        s,
        "# away the human stays with 0.4 (noop) and returns with 0.6, and a place succeeds with"
    );
    let _ = writeln!(
        s,
        "# 0.9: one block's step succeeds before the human returns with 0.36 / (0.36 + 0.6) ="
    );
    let _ = writeln!(
        s,
        "# 0.375, independently for each of the N spots (failures before the return leave the"
    );
    let _ = writeln!(
        s,
        "# robot where it was), so Pmax = 0.375^N; checked numerically in the tests."
    );
    let _ = writeln!(s, "name = \"temporal{n}\"");
    let _ = writeln!(
        s,
        "description = \"Occupy {n} spots in order, each while the human is away\"\n"
    );
    let _ = writeln!(
        s,
        "[domain]\ngrid = {{ rows = 3, cols = {n} }}\nobjects = ["
    );
    for i in 1..=n {
        let at = if i < n {
            format!("r2c{}", i - 1)
        } else {
            "else".into()
        };
        let _ = writeln!(s, "  {{ name = \"b{i}\", at = \"{at}\" }},");
    }
    let _ = writeln!(
        s,
        "]\n\n[robot]\nsuccess = 0.9\non_failure = \"stay\"\nwait = true\n"
    );
    let reach: Vec<String> = std::iter::once("\"else\"".to_string())
        .chain((1..3).flat_map(|r| (0..n).map(move |c| format!("\"r{r}c{c}\""))))
        .collect();
    let _ = writeln!(
        s,
        "[human]\nnoop = 0.4\nweights = {{ to = {{ away = 10.0 }} }}\npositions = ["
    );
    let _ = writeln!(
        s,
        "  {{ name = \"near\", reach = [{}] }},",
        reach.join(", ")
    );
    let _ = writeln!(s, "  {{ name = \"away\", reach = [\"else\"] }},\n]\n");
    let mut f = format!("spot{n}");
    for i in (1..n).rev() {
        f = format!("spot{i} & F ({f})");
    }
    let defs: Vec<String> = (1..=n)
        .map(|i| format!("spot{i} = \"occupied(r0c{}) & human_at(away)\"", i - 1))
        .collect();
    let _ = writeln!(
        s,
        "[task]\nltlf = \"F ({f}) & G (human_at(near) -> !occupied(gripper))\""
    );
    let _ = writeln!(s, "define = {{ {} }}", defs.join(", "));
    Ok(s)
}

/// The `subgoals` family: N cells to visit in any order, each while the human is away.
fn subgoals(n: usize) -> Result<String, String> {
    if !(1..=60).contains(&n) {
        return Err("subgoals needs 1 to 60 cells (one atom per cell)".into());
    }
    let mut s = String::new();
    for line in [
        format!("# Generated by `probsynth gen subgoals --blocks {n}`: the cells c1 .. c{n} of a row each"),
        "# occupied at some step while the human is away, in any order, by the one block b1;".into(),
        "# the robot never holds the block while the human is near. The task's minimal DFA has".into(),
        format!("# 2^{n} states for the subgoals done so far, plus the failed one; as conjuncts it is"),
        format!("# {n} automata of two states and one of three (`--dfa-form symbolic`)."),
        "#".into(),
        format!("# Exact Pmax = 0.375^{n} = {:.12}, by the temporal family's argument: each cell", 0.375f64.powi(n as i32)),
        "# needs one carry of the block, picked and placed while the human is away (holding it".into(),
        "# while the human is near violates the task for good; the robot waits near-free). Per".into(),
        "# step while away the human stays with 0.4 and returns with 0.6, and a pick or place".into(),
        "# succeeds with 0.9: a carry completes before the human returns with 0.375, the same".into(),
        "# for each cell and independent of the others, and a cell counts once the block sits".into(),
        "# there while the human is away. Checked numerically in the tests.".into(),
    ] {
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(s, "name = \"subgoals{n}\"");
    let _ = writeln!(
        s,
        "description = \"Visit {n} cells in any order, each while the human is away\"\n"
    );
    let cells: Vec<String> = (1..=n).map(|i| format!("\"c{i}\"")).collect();
    let _ = writeln!(
        s,
        "[domain]\nlocations = [{}]\nobjects = [{{ name = \"b1\", at = \"else\" }}]\n",
        cells.join(", ")
    );
    let _ = writeln!(
        s,
        "[robot]\nsuccess = 0.9\non_failure = \"stay\"\nwait = true\n"
    );
    let _ = writeln!(
        s,
        "[human]\nnoop = 0.4\npositions = [\n  {{ name = \"near\", reach = [\"else\"] }},\n  {{ name = \"away\", reach = [\"else\"] }},\n]\n"
    );
    let goals: Vec<String> = (1..=n).map(|i| format!("F visit{i}")).collect();
    let defs: Vec<String> = (1..=n)
        .map(|i| format!("visit{i} = \"occupied(c{i}) & human_at(away)\""))
        .collect();
    let _ = writeln!(
        s,
        "[task]\nltlf = \"{} & G (human_at(near) -> !occupied(gripper))\"",
        goals.join(" & ")
    );
    let _ = writeln!(s, "define = {{ {} }}", defs.join(", "));
    Ok(s)
}

/// The guarded stacking families: a named block at a named place, and a safety clause the
/// human can break.
fn guarded(p: &GenParams) -> Result<String, String> {
    let n = p.blocks;
    let mut s = String::new();
    let tower = || -> Vec<Loc> {
        (1..=n)
            .map(|i| {
                if i == 1 {
                    loc("t1", &[])
                } else {
                    loc(format!("t{i}"), &[&format!("t{}", i - 1)])
                }
            })
            .collect()
    };
    let (locs, ltlf, what) = match p.family {
        Family::GuardedTower | Family::NamedTower if n < 2 => {
            return Err(format!("{} needs at least 2 blocks", p.family.name()));
        }
        Family::GuardedTower => {
            let ltlf = format!("F (at(b1, t1) & at(b2, t{n})) & G (at(b1, t1) -> G at(b1, t1))");
            (
                tower(),
                ltlf,
                format!("a tower of {n} with b1 at the bottom for good once placed and b2 on top"),
            )
        }
        Family::NamedTower => (
            tower(),
            format!("F (at(b1, t1) & at(b2, t{n}))"),
            format!("a tower of {n} with b1 at the bottom and b2 on top, the other blocks alike"),
        ),
        _ => {
            if n < 3 {
                return Err("guarded-pyramid needs at least 3 blocks".into());
            }
            let locs = pyramid(n);
            let apex = locs.last().map(|l| l.name.clone()).unwrap_or_default();
            let all: Vec<String> = locs
                .iter()
                .map(|l| format!("occupied({})", l.name))
                .collect();
            let ltlf = format!(
                "F ({} & at(b1, {apex})) & G (occupied(p0_0) -> G occupied(p0_0))",
                all.join(" & ")
            );
            (locs, ltlf, format!("a pyramid of {n} with b1 at the apex whose first corner stays filled once filled"))
        }
    };
    let _ = writeln!(
        s,
        "# Generated by `probsynth gen {} --blocks {n}`: {what}.",
        p.family.name()
    );
    let _ = writeln!(
        s,
        "# All blocks start in `else`; the robot's actions succeed with {}; the human does",
        p.success
    );
    let _ = writeln!(
        s,
        "# nothing with {} and otherwise makes one of its legal moves, uniformly, so it can",
        p.noop
    );
    if p.family == Family::NamedTower {
        let _ = writeln!(
            s,
            "# undo the robot's work; the robot can always rebuild, so Pmax = 1 (an almost-sure"
        );
        let _ = writeln!(s, "# task: the qualitative precomputation decides it).");
    } else {
        let _ = writeln!(
            s,
            "# undo the robot's work or break the safety clause: Pmax < 1 (no closed form; the tests"
        );
        let _ = writeln!(s, "# compare engines, solvers and Storm).");
    }
    let _ = writeln!(s, "name = \"{}{n}\"", p.family.name());
    let _ = writeln!(s, "description = \"{what}\"\n\n[domain]");
    let names: Vec<String> = locs.iter().map(|l| format!("\"{}\"", l.name)).collect();
    let _ = writeln!(s, "locations = [{}]", names.join(", "));
    let rests: Vec<String> = locs
        .iter()
        .filter(|l| !l.rests_on.is_empty())
        .map(|l| {
            format!(
                "{} = [{}]",
                l.name,
                l.rests_on
                    .iter()
                    .map(|r| format!("\"{r}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    if !rests.is_empty() {
        let _ = writeln!(s, "rests_on = {{ {} }}", rests.join(", "));
    }
    let _ = writeln!(s, "objects = [");
    for i in 1..=n {
        let _ = writeln!(s, "  {{ name = \"b{i}\", at = \"else\" }},");
    }
    let _ = writeln!(
        s,
        "]\n\n[robot]\nsuccess = {}\non_failure = \"stay\"\n",
        p.success
    );
    let _ = writeln!(s, "[human]\nnoop = {}\n", p.noop);
    let _ = writeln!(s, "[task]\nltlf = \"{ltlf}\"");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_have_the_documented_shapes() {
        let names = |v: Vec<Loc>| v.into_iter().map(|l| l.name).collect::<Vec<_>>().join(" ");
        assert_eq!(names(arches(3)), "s1 s2 a1");
        assert_eq!(names(arches(4)), "s1 s2 a1 cap");
        assert_eq!(names(arches(5)), "s1 s2 s3 a1 a2");
        assert_eq!(names(pyramid(6)), "p0_0 p0_1 p0_2 p1_0 p1_1 p2_0");
        assert_eq!(pyramid(6)[5].rests_on, vec!["p1_0", "p1_1"]);
        assert_eq!(names(pyramid(4)), "p0_0 p0_1 p0_2 p1_0");
    }
}
