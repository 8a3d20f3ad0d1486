//! # LTLf: the task language
//!
//! Owns the syntax tree ([`Formula`], [`Atom`]), the parser and printer of the SPEC 4
//! grammar, `task.define` macro expansion, and the finite-trace semantics used as the test
//! oracle. It knows nothing about manipulation domains: atoms are names with arguments, and
//! resolving them against a domain is the domain's job. The translation to automata lives
//! in [`crate::dfa`].

mod parser;
mod semantics;
mod syntax;

use std::collections::BTreeMap;

pub use parser::{column_of, parse, parse_formula, Parsed, RESERVED};
pub use semantics::{holds_at, satisfies, Letter};
pub use syntax::{Atom, Formula};

/// What can be wrong with a formula or its macros.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum LtlfError {
    /// The text does not parse.
    #[error("LTLf syntax error at column {column}: {message}\n{snippet}")]
    Syntax {
        /// What is wrong.
        message: String,
        /// 1-based character column of the offending spot.
        column: usize,
        /// Byte range of the offending token.
        span: std::ops::Range<usize>,
        /// The formula with a caret line under the spot.
        snippet: String,
    },
    /// A macro refers to itself, directly or through other macros.
    #[error("macro `{name}` refers to itself: {cycle}")]
    MacroCycle {
        /// The macro where the cycle was found.
        name: String,
        /// The chain of references, `a -> b -> a`.
        cycle: String,
    },
    /// A macro name that cannot be used.
    #[error("macro name `{name}`: {reason}")]
    BadMacroName {
        /// The name.
        name: String,
        /// Why it cannot be used.
        reason: String,
    },
}

impl LtlfError {
    /// A syntax error at `span` of `src`, with the column and the caret picture filled in.
    pub fn syntax(src: &str, span: std::ops::Range<usize>, message: impl Into<String>) -> Self {
        let column = column_of(src, span.start);
        let width = src
            .get(span.clone())
            .map(|s| s.chars().count())
            .unwrap_or(1)
            .max(1);
        // A long formula is shown as a window around the spot (the column stays exact).
        let chars: Vec<char> = src.chars().collect();
        let (from, to) = if chars.len() <= 100 {
            (0, chars.len())
        } else {
            let from = (column - 1).saturating_sub(40);
            (from, (column - 1 + width.min(40) + 40).min(chars.len()))
        };
        let (pre, post) = (
            if from > 0 { "..." } else { "" },
            if to < chars.len() { "..." } else { "" },
        );
        let shown: String = chars[from..to].iter().collect();
        let snippet = format!(
            "  {pre}{shown}{post}\n  {}{}",
            " ".repeat(pre.len() + column - 1 - from),
            "^".repeat(width.min(to.saturating_sub(column - 1)).max(1))
        );
        LtlfError::Syntax {
            message: message.into(),
            column,
            span,
            snippet,
        }
    }
}

/// Expands `task.define` macros: every bare atom whose name is a macro is replaced by the
/// macro's (recursively expanded) formula.
///
/// # Errors
/// [`LtlfError::MacroCycle`] when a macro refers to itself through any chain of macros.
pub fn expand_macros(f: &Formula, defs: &BTreeMap<String, Formula>) -> Result<Formula, LtlfError> {
    // Order the macros so that each is expanded after the ones it uses; a cycle is an error.
    let mut done: BTreeMap<String, Formula> = BTreeMap::new();
    for name in defs.keys() {
        let mut stack = Vec::new();
        expand_one(name, defs, &mut done, &mut stack)?;
    }
    Ok(substitute(f, &done))
}

fn macro_refs(f: &Formula, defs: &BTreeMap<String, Formula>) -> Vec<String> {
    let mut out = Vec::new();
    f.visit_atoms(&mut |a| {
        if a.args.is_empty() && defs.contains_key(&a.name) && !out.contains(&a.name) {
            out.push(a.name.clone());
        }
    });
    out
}

fn substitute(f: &Formula, done: &BTreeMap<String, Formula>) -> Formula {
    f.map_atoms(&|a: &Atom| {
        if a.args.is_empty() {
            done.get(&a.name).cloned()
        } else {
            None
        }
    })
}

fn expand_one(
    name: &str,
    defs: &BTreeMap<String, Formula>,
    done: &mut BTreeMap<String, Formula>,
    stack: &mut Vec<String>,
) -> Result<(), LtlfError> {
    if done.contains_key(name) {
        return Ok(());
    }
    if let Some(pos) = stack.iter().position(|s| s == name) {
        let mut chain: Vec<&str> = stack[pos..].iter().map(String::as_str).collect();
        chain.push(name);
        return Err(LtlfError::MacroCycle {
            name: name.to_string(),
            cycle: chain.join(" -> "),
        });
    }
    stack.push(name.to_string());
    let body = &defs[name];
    for r in macro_refs(body, defs) {
        expand_one(&r, defs, done, stack)?;
    }
    stack.pop();
    let expanded = substitute(body, done);
    done.insert(name.to_string(), expanded);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Formula {
        parse_formula(s).unwrap()
    }

    #[test]
    fn precedence_and_associativity() {
        let f = p("a & b | c -> d <-> e");
        assert_eq!(f.to_string(), "a & b | c -> d <-> e");
        assert!(matches!(f, Formula::Iff(..)));
        // U binds tighter than &, and is right-associative.
        let g = p("a U b U c & d");
        match &g {
            Formula::And(l, _) => match &**l {
                Formula::Until(_, r) => assert!(matches!(**r, Formula::Until(..))),
                other => panic!("{other:?}"),
            },
            other => panic!("{other:?}"),
        }
        // -> is right-associative.
        assert_eq!(p("a -> b -> c"), p("a -> (b -> c)"));
        assert_ne!(p("a -> b -> c"), p("(a -> b) -> c"));
        // unary binds tightest: F a U b is (F a) U b.
        assert_eq!(p("F a U b"), p("(F a) U b"));
        assert_eq!(p("N a"), p("WX a"));
        assert_eq!(p("!X a"), !Formula::Next(Box::new(p("a"))));
    }

    #[test]
    fn atoms_with_arguments() {
        let f = p("at(red, top) & holding(blue)");
        assert_eq!(
            f.atoms(),
            vec![
                Atom::pred("at", &["red", "top"]),
                Atom::pred("holding", &["blue"])
            ]
        );
        assert_eq!(f.to_string(), "at(red,top) & holding(blue)");
    }

    #[test]
    fn syntax_errors_in_long_formulas_show_a_window() {
        let long = format!("{} & & b", vec!["a"; 100].join(" & "));
        match parse(&long).unwrap_err() {
            LtlfError::Syntax {
                column, snippet, ..
            } => {
                assert_eq!(column, 401);
                let lines: Vec<&str> = snippet.lines().collect();
                assert!(lines[0].len() < 100, "{snippet}");
                // The caret sits under the second `&`.
                let at = lines[1].find('^').unwrap();
                assert_eq!(&lines[0][at..at + 1], "&", "{snippet}");
                assert_eq!(&lines[0][at - 2..at - 1], "&", "{snippet}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn syntax_errors_point_at_the_column() {
        let e = parse("F a & & b").unwrap_err();
        match e {
            LtlfError::Syntax {
                column, snippet, ..
            } => {
                assert_eq!(column, 7);
                assert!(snippet.ends_with("      ^"), "{snippet}");
            }
            other => panic!("{other:?}"),
        }
        for bad in [
            "", "(a", "a)", "a b", "X", "at(red", "at(red,)", "a U", "U a", "a # b", "F (X)",
        ] {
            assert!(parse(bad).is_err(), "{bad:?} should not parse");
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let s = format!("{}a{}", "(".repeat(5000), ")".repeat(5000));
        assert!(parse(&s).is_err());
        let s = "!".repeat(100_000) + "a";
        assert!(parse(&s).is_err());
        // Long chains of one associative operator are balanced trees, so they are not
        // deep: a chain of 200,000 conjuncts parses, and its tree is shallow.
        let chain = vec!["a"; 200_000].join(" & ");
        let f = parse(&chain).unwrap().formula;
        fn depth(f: &Formula) -> usize {
            match f {
                Formula::And(a, b) => 1 + depth(a).max(depth(b)),
                _ => 0,
            }
        }
        assert!(depth(&f) <= 300, "{}", depth(&f));
        let ok = vec!["a"; 500].join(" & ");
        assert!(parse(&ok).is_ok());
        // But a long chain inside deep nesting still counts its first links.
        let deep = format!(
            "{}{}{}",
            "(".repeat(900),
            vec!["a"; 200].join(" & "),
            ")".repeat(900)
        );
        assert!(parse(&deep).is_err());
    }

    #[test]
    fn macros_expand_and_cycles_are_errors() {
        let mut defs = BTreeMap::new();
        defs.insert("arch".to_string(), p("left & right & top"));
        defs.insert("done".to_string(), p("arch & X arch"));
        let f = expand_macros(&p("F done"), &defs).unwrap();
        assert_eq!(f, p("F ((left & right & top) & X (left & right & top))"));
        defs.insert("left".to_string(), p("done | b"));
        let e = expand_macros(&p("F done"), &defs).unwrap_err();
        assert!(matches!(e, LtlfError::MacroCycle { .. }), "{e}");
        let mut selfref = BTreeMap::new();
        selfref.insert("m".to_string(), p("a & m"));
        assert!(expand_macros(&p("m"), &selfref)
            .unwrap_err()
            .to_string()
            .contains("m -> m"));
    }

    #[test]
    fn semantics_of_next_and_last() {
        let al = [Atom::prop("a")];
        // X a is false at the last position; WX a is true there.
        assert!(!satisfies(&p("X a"), &[1], &al));
        assert!(satisfies(&p("WX a"), &[1], &al));
        assert!(satisfies(&p("last"), &[0], &al));
        assert!(!satisfies(&p("last"), &[0, 0], &al));
        assert!(satisfies(&p("X a"), &[0, 1], &al));
        assert!(satisfies(&p("F a"), &[0, 0, 1], &al));
        assert!(!satisfies(&p("G a"), &[1, 0, 1], &al));
        assert!(satisfies(&p("a W false"), &[1, 1], &al));
        assert!(!satisfies(&p("a U false"), &[1, 1], &al));
    }
}
