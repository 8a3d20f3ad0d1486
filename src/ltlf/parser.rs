//! # LTLf parser
//!
//! A hand-written precedence-climbing parser for the SPEC 4 grammar (compatible with
//! LTLf2DFA and Lydia). Unary operators bind tightest, then `U`/`R`/`W` (one level,
//! right-associative), then `&`, `|`, `->` (right-associative) and `<->`
//! (right-associative). Errors carry the byte span and the 1-based character column of the
//! offending spot.

use super::syntax::{Atom, Formula};
use super::LtlfError;

/// Words that are operators or constants and can never name an atom (SPEC 10.10).
pub const RESERVED: &[&str] = &[
    "X", "WX", "N", "F", "G", "U", "R", "W", "last", "true", "false",
];

/// A parsed formula together with the places where each atom occurrence was written, so
/// that later checks (unknown object, unknown macro) can point at the spot.
#[derive(Clone, Debug)]
pub struct Parsed {
    /// The formula tree.
    pub formula: Formula,
    /// Every atom occurrence with its byte range in the source text.
    pub atom_spans: Vec<(Atom, std::ops::Range<usize>)>,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    LParen,
    RParen,
    Comma,
    Not,
    And,
    Or,
    Implies,
    Iff,
    End,
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    start: usize,
    end: usize,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Ident(s) => format!("`{s}`"),
        Tok::LParen => "`(`".into(),
        Tok::RParen => "`)`".into(),
        Tok::Comma => "`,`".into(),
        Tok::Not => "`!`".into(),
        Tok::And => "`&`".into(),
        Tok::Or => "`|`".into(),
        Tok::Implies => "`->`".into(),
        Tok::Iff => "`<->`".into(),
        Tok::End => "the end of the formula".into(),
    }
}

fn lex(src: &str) -> Result<Vec<Token>, LtlfError> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let two = |s: &str| src[i..].starts_with(s);
        let (tok, len) = if c.is_ascii_alphabetic() || c == b'_' {
            let mut j = i + 1;
            while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_') {
                j += 1;
            }
            (Tok::Ident(src[i..j].to_string()), j - i)
        } else if two("<->") || two("<=>") {
            (Tok::Iff, 3)
        } else if two("->") || two("=>") {
            (Tok::Implies, 2)
        } else if two("&&") {
            (Tok::And, 2)
        } else if two("||") {
            (Tok::Or, 2)
        } else {
            match c {
                b'(' => (Tok::LParen, 1),
                b')' => (Tok::RParen, 1),
                b',' => (Tok::Comma, 1),
                b'!' | b'~' => (Tok::Not, 1),
                b'&' => (Tok::And, 1),
                b'|' => (Tok::Or, 1),
                _ => {
                    let ch = src[i..].chars().next().unwrap_or('?');
                    return Err(LtlfError::syntax(
                        src,
                        i..i + ch.len_utf8(),
                        format!("unexpected character `{ch}`"),
                    ));
                }
            }
        };
        i += len;
        out.push(Token { tok, start, end: i });
    }
    out.push(Token {
        tok: Tok::End,
        start: src.len(),
        end: src.len(),
    });
    Ok(out)
}

struct Parser<'a> {
    src: &'a str,
    toks: Vec<Token>,
    pos: usize,
    atom_spans: Vec<(Atom, std::ops::Range<usize>)>,
    depth: usize,
}

/// Longest formula accepted, in tokens. The passes after parsing recurse over the tree,
/// whose depth `MAX_DEPTH` bounds (chains count), so this bound only keeps the token list
/// in memory (it admits the synthesis competition's longest LTLf benchmarks, about 300,000
/// tokens).
const MAX_TOKENS: usize = 4_000_000;

/// Longest chain of one binary operator built left-associated, as written; a longer chain
/// (`&` and `|` only: the associative ones) becomes a balanced tree of the same meaning,
/// so that its depth grows with the logarithm of its length.
const LINEAR_CHAIN: usize = 256;

/// A balanced tree over `ops` (at least one), left part at most as long as the right.
fn balanced(mut ops: Vec<Formula>, mk: fn(Box<Formula>, Box<Formula>) -> Formula) -> Formula {
    if ops.len() == 1 {
        return ops.pop().expect("one operand");
    }
    let right = ops.split_off(ops.len() / 2);
    mk(Box::new(balanced(ops, mk)), Box::new(balanced(right, mk)))
}

/// Deepest nesting accepted, so that a hostile input cannot overflow the stack.
const MAX_DEPTH: usize = 1000;

impl<'a> Parser<'a> {
    fn peek(&self) -> &Token {
        &self.toks[self.pos]
    }

    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn err<T>(&self, t: &Token, msg: String) -> Result<T, LtlfError> {
        let end = if t.end > t.start { t.end } else { t.start + 1 };
        Err(LtlfError::syntax(
            self.src,
            t.start..end.min(self.src.len().max(t.start + 1)),
            msg,
        ))
    }

    fn enter(&mut self) -> Result<(), LtlfError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            let t = self.peek().clone();
            return self.err(&t, format!("formula nested more than {MAX_DEPTH} levels deep (parentheses, unary operators and chains of binary operators count)"));
        }
        Ok(())
    }

    fn iff(&mut self) -> Result<Formula, LtlfError> {
        self.enter()?;
        let lhs = self.implies()?;
        let r = if self.peek().tok == Tok::Iff {
            self.bump();
            let rhs = self.iff()?;
            Formula::Iff(Box::new(lhs), Box::new(rhs))
        } else {
            lhs
        };
        self.depth -= 1;
        Ok(r)
    }

    fn implies(&mut self) -> Result<Formula, LtlfError> {
        self.enter()?;
        let lhs = self.or()?;
        let r = if self.peek().tok == Tok::Implies {
            self.bump();
            let rhs = self.implies()?;
            Formula::Implies(Box::new(lhs), Box::new(rhs))
        } else {
            lhs
        };
        self.depth -= 1;
        Ok(r)
    }

    /// A chain of one associative operator: left-associated up to `LINEAR_CHAIN` links,
    /// which count against the depth bound as nesting does; longer, a balanced tree.
    fn chain(
        &mut self,
        op: Tok,
        next: fn(&mut Self) -> Result<Formula, LtlfError>,
        mk: fn(Box<Formula>, Box<Formula>) -> Formula,
    ) -> Result<Formula, LtlfError> {
        let base = self.depth;
        let mut operands = vec![next(self)?];
        while self.peek().tok == op {
            if operands.len() <= LINEAR_CHAIN {
                self.enter()?;
            }
            self.bump();
            operands.push(next(self)?);
        }
        self.depth = base;
        if operands.len() <= LINEAR_CHAIN + 1 {
            let mut it = operands.into_iter();
            let first = it.next().expect("a chain has an operand");
            return Ok(it.fold(first, |l, r| mk(Box::new(l), Box::new(r))));
        }
        Ok(balanced(operands, mk))
    }

    fn or(&mut self) -> Result<Formula, LtlfError> {
        self.chain(Tok::Or, Self::and, Formula::Or)
    }

    fn and(&mut self) -> Result<Formula, LtlfError> {
        self.chain(Tok::And, Self::temporal, Formula::And)
    }

    fn temporal(&mut self) -> Result<Formula, LtlfError> {
        self.enter()?;
        let lhs = self.unary()?;
        let op = match &self.peek().tok {
            Tok::Ident(s) if s == "U" || s == "R" || s == "W" => Some(s.clone()),
            _ => None,
        };
        let r = match op {
            Some(op) => {
                self.bump();
                let rhs = Box::new(self.temporal()?);
                let lhs = Box::new(lhs);
                match op.as_str() {
                    "U" => Formula::Until(lhs, rhs),
                    "R" => Formula::Release(lhs, rhs),
                    _ => Formula::WeakUntil(lhs, rhs),
                }
            }
            None => lhs,
        };
        self.depth -= 1;
        Ok(r)
    }

    fn unary(&mut self) -> Result<Formula, LtlfError> {
        self.enter()?;
        let t = self.peek().clone();
        let wrap: Option<fn(Box<Formula>) -> Formula> = match &t.tok {
            Tok::Not => Some(Formula::Not),
            Tok::Ident(s) => match s.as_str() {
                "X" => Some(Formula::Next),
                "WX" | "N" => Some(Formula::WeakNext),
                "F" => Some(Formula::Eventually),
                "G" => Some(Formula::Always),
                _ => None,
            },
            _ => None,
        };
        let r = match wrap {
            Some(w) => {
                self.bump();
                w(Box::new(self.unary()?))
            }
            None => self.primary()?,
        };
        self.depth -= 1;
        Ok(r)
    }

    fn primary(&mut self) -> Result<Formula, LtlfError> {
        let t = self.bump();
        match &t.tok {
            Tok::LParen => {
                let f = self.iff()?;
                let close = self.peek().clone();
                if close.tok != Tok::RParen {
                    return self.err(
                        &close,
                        format!(
                            "expected `)` to close the `(` at column {}, found {}",
                            column_of(self.src, t.start),
                            describe(&close.tok)
                        ),
                    );
                }
                self.bump();
                Ok(f)
            }
            Tok::Ident(s) => match s.as_str() {
                "true" => Ok(Formula::True),
                "false" => Ok(Formula::False),
                "last" => Ok(Formula::Last),
                "U" | "R" | "W" => self.err(
                    &t,
                    format!("expected a formula before the binary operator `{s}`"),
                ),
                _ => self.atom(t.clone(), s.clone()),
            },
            Tok::End => self.err(
                &t,
                "expected a formula, found the end of the formula".into(),
            ),
            other => self.err(&t, format!("expected a formula, found {}", describe(other))),
        }
    }

    fn atom(&mut self, name_tok: Token, name: String) -> Result<Formula, LtlfError> {
        let mut args = Vec::new();
        let mut end = name_tok.end;
        if self.peek().tok == Tok::LParen {
            self.bump();
            loop {
                let a = self.bump();
                match &a.tok {
                    Tok::Ident(s) if !RESERVED.contains(&s.as_str()) => args.push(s.clone()),
                    Tok::Ident(s) => {
                        return self.err(
                            &a,
                            format!("`{s}` is a reserved word, not an argument name"),
                        )
                    }
                    other => {
                        return self.err(
                            &a,
                            format!(
                                "expected an argument name in `{name}(...)`, found {}",
                                describe(other)
                            ),
                        )
                    }
                }
                let sep = self.bump();
                match sep.tok {
                    Tok::Comma => continue,
                    Tok::RParen => {
                        end = sep.end;
                        break;
                    }
                    ref other => {
                        return self.err(
                            &sep,
                            format!(
                                "expected `,` or `)` in the arguments of `{name}`, found {}",
                                describe(other)
                            ),
                        )
                    }
                }
            }
        }
        let atom = Atom { name, args };
        self.atom_spans.push((atom.clone(), name_tok.start..end));
        Ok(Formula::Atom(atom))
    }
}

/// The 1-based character column of a byte offset.
pub fn column_of(src: &str, byte: usize) -> usize {
    src[..byte.min(src.len())].chars().count() + 1
}

/// Parses an LTLf formula (SPEC 4).
///
/// # Errors
/// A syntax error naming the column of the offending token, with the formula and a caret
/// under the spot in its rendering.
pub fn parse(src: &str) -> Result<Parsed, LtlfError> {
    let toks = lex(src)?;
    if toks.len() > MAX_TOKENS {
        return Err(LtlfError::syntax(
            src,
            toks[MAX_TOKENS].start..toks[MAX_TOKENS].end.max(toks[MAX_TOKENS].start + 1),
            format!("formula longer than {MAX_TOKENS} tokens"),
        ));
    }
    let mut p = Parser {
        src,
        toks,
        pos: 0,
        atom_spans: Vec::new(),
        depth: 0,
    };
    let formula = p.iff()?;
    let t = p.peek().clone();
    if t.tok != Tok::End {
        let msg = match &t.tok {
            Tok::RParen => "unmatched `)`".to_string(),
            Tok::Ident(_) | Tok::LParen | Tok::Not => format!(
                "expected a binary operator (`&`, `|`, `->`, `<->`, `U`, `R`, `W`) before {}",
                describe(&t.tok)
            ),
            other => format!("unexpected {}", describe(other)),
        };
        return p.err(&t, msg);
    }
    Ok(Parsed {
        formula,
        atom_spans: p.atom_spans,
    })
}

/// Parses a formula and returns only the tree.
///
/// # Errors
/// As [`parse`].
pub fn parse_formula(src: &str) -> Result<Formula, LtlfError> {
    parse(src).map(|p| p.formula)
}
