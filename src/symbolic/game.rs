//! Reactive synthesis on decision diagrams: the game of `explicit::game` with the
//! interventions counter encoded in its own meta-variable, solved as the robot's attractor
//! of the targets (a least fixpoint on BDDs).

use super::model::SymbolicMdp;
use super::policy::pick_min;
use super::product::{dfa_relation, image, reachable};
use super::{Checkpoint, SymbolicConfig, SymbolicError};
use crate::dd::{Bdd, DdError};
use crate::dfa::{Conjuncts, Dfa};
use crate::encoding::Copy;
use crate::encoding::Layout;
use crate::explicit::game::GameConfig;
use crate::limits::Limits;
use crate::metrics::{PhaseTimes, Stopwatch};
use crate::policy::PolicyEntry;
use crate::progress::Progress;
use crate::scenario::Scenario;

/// The solved game.
pub struct SymbolicGame {
    /// The model (its layout has the counter).
    pub mdp: SymbolicMdp,
    /// Reachable game states `(x, q, k)`.
    pub reach: Bdd,
    /// The robot's winning states (reachable ones).
    pub winning: Bdd,
    /// The winning strategy `(a, x, q, k)`, one action per winning non-target state.
    pub strategy: Bdd,
    /// The initial game state.
    pub initial: Bdd,
    /// Whether the robot wins from the initial state.
    pub realizable: bool,
    /// Number of reachable game states.
    pub game_states: u128,
    /// Number of reachable winning game states.
    pub winning_states: u128,
    /// Attractor layers.
    pub iterations: u64,
    /// Largest number of live nodes seen.
    pub peak_nodes: usize,
    /// Time per phase.
    pub times: PhaseTimes,
    targets: Bdd,
}

/// Builds the model with an interventions counter and solves the game.
///
/// # Errors
/// [`SymbolicError`] as for [`super::solve`].
pub fn solve_game(
    sc: &Scenario,
    dfa: &Dfa,
    cfg: &SymbolicConfig,
    game: GameConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<SymbolicGame, SymbolicError> {
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let mut clock = Stopwatch::start();
    let mut times = PhaseTimes::default();
    // The games run the enumerated DFA (one part).
    let parts = Conjuncts::single(dfa.clone());
    let (m, mut ck) = super::build_model(
        sc,
        &parts,
        cfg,
        Some(u64::from(game.max_interventions) + 1),
        limits,
        progress,
    )?;
    let moves = m.game().map_err(|x| SymbolicError::from_dd("build", x))?;
    times.build = clock.lap();
    ck.phase("game", progress);
    let e = |x: DdError| SymbolicError::from_dd("game", x);
    let lay = &m.layout;
    let bm = &m.dd.bm;
    let c = lay.counter.expect("the game layout has a counter");
    let k_max = u64::from(game.max_interventions);
    let (delta, accepting) = dfa_relation(&m, &parts).map_err(e)?;
    let keep = lay.unchanged(bm, c).map_err(e)?;
    let dec = decrement(bm, lay, k_max).map_err(e)?;
    let live = accepting.not().map_err(e)?;
    let mut gs = lay.product_state();
    gs.push(c);
    let v = GameVars::new(bm, lay, &gs).map_err(e)?;
    let mono = cfg.relation == super::settings::Relation::Monolithic;
    let step_keep = delta.and(&keep).map_err(e)?;
    let succ = Kind::new(&moves.succ, &step_keep, &live, mono).map_err(e)?;
    let fail = if game.adversarial_failures {
        Kind::new(&moves.fail, &step_keep, &live, mono).map_err(e)?
    } else {
        Kind::new(&bm.f(), &bm.f(), &live, mono).map_err(e)?
    };
    let step_dec = delta.and(&dec).map_err(e)?;
    let human = Kind::new(&moves.human, &step_dec, &live, mono).map_err(e)?;
    let act_cube = v.act.clone();
    let enabled = succ.moves_into(&v, &bm.t()).map_err(e)?;
    let q_init = dfa.step(dfa.initial, d.label_bits(&d.initial, atoms));
    let initial = m
        .initial
        .and(&lay.cube(bm, lay.dfa, Copy::Cur, q_init as u64).map_err(e)?)
        .and_then(|x| x.and(&lay.cube(bm, c, Copy::Cur, k_max)?))
        .map_err(e)?;
    let post = |s: &Bdd| -> Result<Bdd, DdError> {
        let mut img = bm.f();
        for k in [&succ, &fail, &human] {
            img = img.or(&k.post(&v, s)?)?;
        }
        img.relabel(&v.to_cur)
    };
    let reach = reachable(&initial, &post, &mut ck, progress)?;
    let targets = reach.and(&accepting).map_err(e)?;
    // The attractor.
    let to_next = lay.cur_to_next(&gs);
    let mut y = targets.clone();
    let mut strategy = bm.f();
    let mut iterations = 0u64;
    loop {
        let not_yn = y.not().and_then(|x| x.relabel(&to_next)).map_err(e)?;
        let bad_succ = succ.moves_into(&v, &not_yn).map_err(e)?;
        let bad_fail = fail.moves_into(&v, &not_yn).map_err(e)?;
        let bad_hum = human.moves_into(&v, &not_yn).map_err(e)?;
        let good = enabled
            .and_not(&bad_succ)
            .and_then(|x| x.and_not(&bad_fail))
            .and_then(|x| x.and_not(&bad_hum))
            .and_then(|x| x.and(&reach))
            .and_then(|x| x.and_not(&y))
            .map_err(e)?;
        let new = good.exists(&act_cube).map_err(e)?;
        if new.is_false() {
            break;
        }
        strategy = strategy.or(&good).map_err(e)?;
        y = y.or(&new).map_err(e)?;
        iterations += 1;
        progress.tick(iterations, None);
        ck.check()?;
    }
    let bits: Vec<u32> = lay.metas[lay.action].cur.iter().rev().copied().collect();
    let strategy = pick_min(bm, &strategy, &bits).map_err(e)?;
    let realizable = !initial.and(&y).map_err(e)?.is_false();
    let vars = lay.vars(&gs, Copy::Cur);
    let game_states = reach.count(&vars).map_err(e)?;
    let winning_states = y.count(&vars).map_err(e)?;
    times.solve = clock.lap();
    ck.check()?;
    progress.finish();
    Ok(SymbolicGame {
        peak_nodes: ck.peak,
        mdp: m,
        reach,
        winning: y,
        strategy,
        initial,
        realizable,
        game_states,
        winning_states,
        iterations,
        times,
        targets,
    })
}

impl SymbolicGame {
    /// Per count of interventions left `k = 0..=K`: the product states of the reachable
    /// game states with `k` left and of the winning ones, with their numbers (what
    /// saturation compares, see `synth::probing`).
    ///
    /// # Errors
    /// [`SymbolicError::Dd`] when the diagrams pass their limits.
    pub fn levels(
        &self,
        k_max: u32,
    ) -> Result<Vec<crate::explicit::game::Level<Bdd>>, SymbolicError> {
        let e = |x: DdError| SymbolicError::from_dd("game", x);
        let lay = &self.mdp.layout;
        let bm = &self.mdp.dd.bm;
        let c = lay.counter.expect("the game layout has a counter");
        let ccube = bm.cube(&lay.vars(&[c], Copy::Cur)).map_err(e)?;
        let vars = lay.vars(&lay.product_state(), Copy::Cur);
        let at = |set: &Bdd, k: u32| -> Result<Bdd, DdError> {
            set.and(&lay.cube(bm, c, Copy::Cur, u64::from(k))?)?
                .exists(&ccube)
        };
        (0..=k_max)
            .map(|k| {
                let nodes = at(&self.reach, k)?;
                let winning = at(&self.winning, k)?;
                Ok(crate::explicit::game::Level {
                    size: nodes.count(&vars)?,
                    winning_size: winning.count(&vars)?,
                    nodes,
                    winning,
                })
            })
            .collect::<Result<_, DdError>>()
            .map_err(e)
    }

    /// The strategy's entry for a game state (`None` when it is not reachable), with the
    /// interventions left in the entry.
    pub fn lookup(
        &self,
        d: &crate::domain::Domain,
        s: &crate::domain::State,
        q: usize,
        left: u32,
    ) -> Option<PolicyEntry> {
        let lay = &self.mdp.layout;
        let c = lay.counter?;
        let vals = self.mdp.state_values(d, s, || {
            self.mdp
                .integer_states
                .iter()
                .position(|t| t == s)
                .map(|i| i as u64)
        })?;
        let mut asg = Vec::new();
        for (i, &m) in lay.state.iter().enumerate() {
            asg.extend(lay.assignment(m, Copy::Cur, vals[i]));
        }
        asg.extend(lay.assignment(lay.dfa, Copy::Cur, q as u64));
        asg.extend(lay.assignment(c, Copy::Cur, u64::from(left)));
        if !self.reach.eval(&asg) {
            return None;
        }
        let win = self.winning.eval(&asg);
        let target = self.targets.eval(&asg);
        let action = (0..self.mdp.actions.len()).find(|&a| {
            let mut w = asg.clone();
            w.extend(lay.assignment(lay.action, Copy::Cur, a as u64));
            self.strategy.eval(&w)
        });
        let name = action.map(|a| self.mdp.actions[a].name(d, self.mdp.classes.as_ref()));
        Some(PolicyEntry {
            state: d.state_assignment(s),
            dfa: q,
            action: name,
            value: if win { 1.0 } else { 0.0 },
            target,
            interventions: Some(left),
            adversary: None,
        })
    }
}

impl SymbolicGame {
    /// The winning strategy as a table: every state reachable from the initial one under
    /// it (empty when the game is not realizable), at most `limit` entries.
    ///
    /// # Errors
    /// [`SymbolicError`] when a decision-diagram operation fails or the table is too large.
    pub fn strategy_table(
        &self,
        scenario: &str,
        d: &crate::domain::Domain,
        dfa: &Dfa,
        limit: usize,
    ) -> Result<crate::policy::PolicyTable, SymbolicError> {
        let e = |x| SymbolicError::from_dd("game", x);
        let lay = &self.mdp.layout;
        let dd = &self.mdp.dd;
        let c = lay.counter.expect("counter");
        let mut gs = lay.product_state();
        gs.push(c);
        let vars = lay.vars(&gs, Copy::Cur);
        let mut entries = Vec::new();
        if self.realizable {
            // The game's moves under the strategy.
            let act = dd.bm.cube(&lay.vars(&[lay.action], Copy::Cur)).map_err(e)?;
            let (delta, _) = dfa_relation(&self.mdp, &Conjuncts::single(dfa.clone())).map_err(e)?;
            let keep = lay.unchanged(&dd.bm, c).map_err(e)?;
            let moves = self.mdp.game().map_err(e)?;
            let robot = moves
                .succ
                .or(&moves.fail)
                .and_then(|r| r.and(&self.strategy))
                .and_then(|r| r.exists(&act))
                .and_then(|r| r.and(&keep))
                .map_err(e)?;
            let dec = decrement(&dd.bm, lay, lay.metas[c].domain.saturating_sub(1)).map_err(e)?;
            let moving = self.strategy.exists(&act).map_err(e)?;
            let rel = robot
                .or(&moves
                    .human
                    .and(&dec)
                    .and_then(|h| h.and(&moving))
                    .map_err(e)?)
                .and_then(|r| r.and(&delta))
                .map_err(e)?;
            let mut ck = Checkpoint::side("game", dd, Limits::default());
            let post = image(dd, &rel, &vars, lay.next_to_cur(&gs)).map_err(e)?;
            let under = reachable(&self.initial, &post, &mut ck, &crate::progress::Silent)?;
            let n = under.count(&vars).map_err(e)?;
            if n > limit as u128 {
                return Err(SymbolicError::Limit {
                    limit: "strategy table size",
                    phase: "game",
                    detail: format!("{n} states > {limit}"),
                });
            }
            let init_bits = self.initial.pick_path().unwrap_or_default();
            let iv = |v: u32| {
                init_bits
                    .iter()
                    .find(|(x, _)| *x == v)
                    .is_some_and(|(_, b)| *b)
            };
            let first = (
                super::decode_state(&self.mdp, d, &iv),
                lay.decode(lay.dfa, Copy::Cur, &iv) as usize,
                lay.decode(c, Copy::Cur, &iv) as u32,
            );
            for bits in under.assignments(&vars, limit) {
                let value_of = |v: u32| vars.iter().position(|&x| x == v).is_some_and(|i| bits[i]);
                let s = super::decode_state(&self.mdp, d, &value_of);
                let q = lay.decode(lay.dfa, Copy::Cur, &value_of) as usize;
                let k = lay.decode(c, Copy::Cur, &value_of) as u32;
                if let Some(en) = self.lookup(d, &s, q, k) {
                    if (s.clone(), q, k) == first {
                        entries.insert(0, en);
                    } else {
                        entries.push(en);
                    }
                }
            }
        }
        let mut t = crate::policy::PolicyTable::new(
            scenario,
            "symbolic-game",
            if self.realizable { 1.0 } else { 0.0 },
            dfa.atom_names(),
            entries,
        );
        self.mdp.mark_quotient(d, &mut t);
        Ok(t)
    }
}

/// `(k, k')` with `k' = k - 1` for `k = 1..=k_max`: the interventions counter's step when
/// the adversary spends one.
pub(super) fn decrement(
    bm: &crate::dd::BddManager,
    lay: &Layout,
    k_max: u64,
) -> Result<Bdd, DdError> {
    let c = lay.counter.expect("a game layout has a counter");
    let mut dec = bm.f();
    for j in 1..=k_max {
        let step = lay
            .cube(bm, c, Copy::Cur, j)?
            .and(&lay.cube(bm, c, Copy::Next, j - 1)?)?;
        dec = dec.or(&step)?;
    }
    Ok(dec)
}

/// The cubes and renamings of the game's relational products.
struct GameVars {
    act: Bdd,
    act_x: Bdd,
    xn: Bdd,
    qk: Bdd,
    qkn: Bdd,
    next: Bdd,
    cur_act: Bdd,
    to_cur: Vec<(u32, u32)>,
}

impl GameVars {
    fn new(bm: &crate::dd::BddManager, lay: &Layout, gs: &[usize]) -> Result<Self, DdError> {
        let act = bm.cube(&lay.vars(&[lay.action], Copy::Cur))?;
        let qk: Vec<usize> = gs
            .iter()
            .copied()
            .filter(|m| !lay.state.contains(m))
            .collect();
        Ok(GameVars {
            act_x: bm.cube(&lay.vars(&lay.state, Copy::Cur))?.and(&act)?,
            cur_act: bm.cube(&lay.vars(gs, Copy::Cur))?.and(&act)?,
            act,
            xn: bm.cube(&lay.vars(&lay.state, Copy::Next))?,
            qk: bm.cube(&lay.vars(&qk, Copy::Cur))?,
            qkn: bm.cube(&lay.vars(&qk, Copy::Next))?,
            next: bm.cube(&lay.vars(gs, Copy::Next))?,
            to_cur: lay.next_to_cur(gs),
        })
    }
}

/// One kind of move of the game (the robot's success, its failure, the human's move): its
/// relation over MDP states `(a?, x, x')`, the step of the DFA and the counter it takes
/// `(q, x', q', k, k')`, and the live states `q` it moves from; conjoined into one BDD
/// (`--relation monolithic`) or kept apart and quantified early.
struct Kind {
    piece: Bdd,
    step: Bdd,
    live: Bdd,
    whole: Option<Bdd>,
}

impl Kind {
    fn new(piece: &Bdd, step: &Bdd, live: &Bdd, monolithic: bool) -> Result<Self, DdError> {
        Ok(Kind {
            whole: if monolithic {
                Some(piece.and(step)?.and(live)?)
            } else {
                None
            },
            piece: piece.clone(),
            step: step.clone(),
            live: live.clone(),
        })
    }

    /// `(a?, x, q, k)` with a move of this kind into `yn` (a set over next variables).
    fn moves_into(&self, v: &GameVars, yn: &Bdd) -> Result<Bdd, DdError> {
        match &self.whole {
            Some(w) => w.and_exists(yn, &v.next),
            None => {
                let z = self.step.and_exists(yn, &v.qkn)?;
                self.piece.and_exists(&z, &v.xn)?.and(&self.live)
            }
        }
    }

    /// The successors of `s` by this kind of move, over next variables.
    fn post(&self, v: &GameVars, s: &Bdd) -> Result<Bdd, DdError> {
        match &self.whole {
            Some(w) => w.and_exists(s, &v.cur_act),
            None => {
                let r = self.piece.and_exists(&s.and(&self.live)?, &v.act_x)?;
                self.step.and_exists(&r, &v.qk)
            }
        }
    }
}
