//! Fuzzes the scenario reader: any bytes give a scenario or an error, never a panic; a
//! scenario that reads must build its DFA (within a small state limit) without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(sc) = probsynth::scenario::parse_str(text, "fuzz", "fuzz") {
            let _ = probsynth::dfa::Dfa::from_formula(&sc.task.formula, &probsynth::dfa::DfaLimits { max_states: 2000, deadline: None });
        }
    }
});
