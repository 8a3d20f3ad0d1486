//! The `integer` encoding: reachable states enumerated breadth-first (its definition),
//! state i encoded as the binary number i, the transition ADD assembled from the
//! enumerated distributions in one pass over sorted keys.

use super::model::{Dd, SymAction, SymbolicMdp};
use crate::dd::DdError;
use crate::domain::{Domain, DomainAtom};
use crate::encoding::{Copy, Layout};
use crate::explicit::ExplicitMdp;

/// Builds the integer-encoded MDP from an explored MDP.
pub(crate) fn build_integer(
    dd: Dd,
    d: &Domain,
    layout: Layout,
    mdp: &ExplicitMdp,
    atoms: &[DomainAtom],
) -> Result<SymbolicMdp, DdError> {
    let s = layout.state[0];
    let a = layout.action;
    let msb =
        |m: usize, c: Copy| -> Vec<u32> { layout.metas[m].vars(c).iter().rev().copied().collect() };
    let (ab, sb) = (layout.metas[a].bits() as u32, layout.metas[s].bits() as u32);
    let mut key_vars = msb(a, Copy::Cur);
    key_vars.extend(msb(s, Copy::Cur));
    key_vars.extend(msb(s, Copy::Next));
    let _ = ab;
    let mut entries: Vec<(u128, f64)> = Vec::with_capacity(mdp.num_transitions());
    for i in 0..mdp.num_states() {
        for c in mdp.choices(i) {
            let act = d.action_id(mdp.choice_action[c]) as u128;
            for (j, p) in mdp.transitions(c) {
                entries.push(((act << (2 * sb)) | ((i as u128) << sb) | j as u128, p));
            }
        }
    }
    let trans = dd.am.from_entries(&key_vars, &mut entries)?;
    // The enumerated distributions are not split into robot and human parts: all of T is
    // the "robot" part and the human part is 0.
    let enabled = trans
        .to_bdd(&dd.bm, |x| x > 0.0)?
        .exists(&dd.bm.cube(&layout.vars(&[s], Copy::Next))?)?;
    let human = dd.am.zero()?;
    let initial = layout.cube(&dd.bm, s, Copy::Cur, 0)?;
    let svars = msb(s, Copy::Cur);
    let mut labels = Vec::with_capacity(atoms.len());
    for at in atoms {
        let mut ones: Vec<(u128, f64)> = (0..mdp.num_states())
            .filter(|&i| at.holds(&mdp.states[i], &d.counts(&mdp.states[i])))
            .map(|i| (i as u128, 1.0))
            .collect();
        labels.push(
            dd.am
                .from_entries(&svars, &mut ones)?
                .to_bdd(&dd.bm, |x| x > 0.0)?,
        );
    }
    let actions = (0..d.num_action_ids())
        .map(|i| SymAction::Robot(d.action_of(i)))
        .collect();
    // The game's relations, from the same enumeration (a state the game reaches that the
    // MDP does not is impossible: both follow the same rules).
    let (mut succ, mut fail, mut hum) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..mdp.num_states() {
        let st = &mdp.states[i];
        for c in mdp.choices(i) {
            let a = mdp.choice_action[c];
            let act = d.action_id(a) as u128;
            if let Some(&j) = mdp.index.get(&d.robot_effect(st, a)) {
                succ.push(((act << (2 * sb)) | ((i as u128) << sb) | u128::from(j), 1.0));
            }
            if let Some(f) = d.robot_failure(st, a) {
                if let Some(&j) = mdp.index.get(&f) {
                    fail.push(((act << (2 * sb)) | ((i as u128) << sb) | u128::from(j), 1.0));
                }
            }
        }
        for (e, _) in d.human_actions(st) {
            if let Some(&j) = mdp.index.get(&d.human_effect(st, e)) {
                hum.push((((i as u128) << sb) | u128::from(j), 1.0));
            }
        }
    }
    let mut hvars = msb(s, Copy::Cur);
    hvars.extend(msb(s, Copy::Next));
    let rel = |vars: &[u32], e: &mut Vec<(u128, f64)>| -> Result<crate::dd::Bdd, DdError> {
        dd.am.from_entries(vars, e)?.to_bdd(&dd.bm, |x| x > 0.0)
    };
    let legal_human = rel(&hvars, &mut hum)?;
    let (succ, fail) = (rel(&key_vars, &mut succ)?, rel(&key_vars, &mut fail)?);
    SymbolicMdp::from_eq1(
        dd,
        layout,
        actions,
        (
            super::rules::Eq1 {
                robot: trans,
                human,
            },
            enabled,
            super::model::GameRelations {
                succ,
                fail,
                human: legal_human,
            },
        ),
        super::model::Parts {
            initial,
            labels,
            classes: None,
        },
        mdp.states.clone(),
    )
}
