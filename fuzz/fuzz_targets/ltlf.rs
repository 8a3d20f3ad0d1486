//! Fuzzes the LTLf parser and the DFA translation: any text gives a formula or an error;
//! a formula prints to text that parses back to it, and translates (within a small state
//! limit) without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(f) = probsynth::ltlf::parse_formula(text) {
            let back = probsynth::ltlf::parse_formula(&f.to_string()).expect("printed formulas parse");
            assert_eq!(back, f, "print and parse disagree on {text:?}");
            let _ = probsynth::dfa::Dfa::from_formula(&f, &probsynth::dfa::DfaLimits { max_states: 2000, deadline: None });
        }
    }
});
