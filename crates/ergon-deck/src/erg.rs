//! Printing a deck as a `.erg` model (`ergon convert`).
//!
//! The syntax crate prints expressions fully parenthesized; a converted model is meant to
//! be read and edited, so this printer writes the fewest parentheses that make the
//! `.erg` parser build the same tree again (its binding powers are mirrored here), and
//! breaks long sums after a `+` or `-`, where a statement continues on the next line.

use ergon_syntax::{line_col, BinOp, Expr, ExprKind, Setting, Stmt, StmtKind, UnaryOp};

use crate::deck::{Deck, DeckKind, DeckNorm};

/// Lines longer than this are broken at the top-level `+` and `-`.
const WIDTH: usize = 96;

/// The model a deck stands for, as `.erg` text: a header saying where it came from,
/// the statements of [`Deck::module`] in order, and comments quoting the deck's energy
/// and force cards. Parsing the text gives back `deck.module` up to spans.
/// `deck_text` is the deck the `Deck` was read from (for the quoted cards).
pub fn to_erg(deck: &Deck, deck_text: &str) -> String {
    let mut out = String::new();
    let system = match deck.kind {
        DeckKind::Dissipative => "DISSIPATIVE SYSTEM",
        DeckKind::Conservative => "CONSERVATIVE SYSTEM",
    };
    out.push_str("# Converted by `ergon convert` from a LEANS III card deck (Augenblick, 1973),\n");
    out.push_str(&format!(
        "# a {system}. Names as on the cards: `t` is the deck's T, `Q1'` its DQ1DT.\n"
    ));
    for (from, to) in &deck.renamed {
        out.push_str(&format!(
            "# The deck's constant `{from}` is `{to}` here (`{from}` names an energy statement).\n"
        ));
    }
    let mut last: Option<&'static str> = None;
    for stmt in &deck.module.stmts {
        let group = group(stmt);
        if last != Some(group) {
            out.push('\n');
            match group {
                "param" => out.push_str("# Constants\n"),
                "coord" => out.push_str("# Coordinates and initial conditions\n"),
                "force" => out.push_str("# Forces\n"),
                "sim" => out.push_str(&sim_comment(deck)),
                _ => {}
            }
        }
        last = Some(group);
        if let StmtKind::Energy { kind, value } = &stmt.kind {
            let what = match kind.letter() {
                "T" => "Kinetic energy",
                "V" => "Potential energy",
                "D" => "Dissipation function",
                "L" => "Lagrangian",
                _ => "Power",
            };
            out.push_str(&format!("# {what}, as on the cards:\n"));
            for line in quoted_cards(deck_text, value.span) {
                out.push_str(&format!("#   {line}\n"));
            }
        }
        let mut line = stmt_to_erg(stmt);
        if let StmtKind::Coord(items) = &stmt.kind {
            let name = items.first().map(|i| i.name.name.as_str()).unwrap_or("");
            let missing: Vec<String> = deck
                .defaulted
                .iter()
                .filter(|(c, _)| c == name)
                .map(|(c, p)| format!("{c}{}", if *p == 1 { "'" } else { "" }))
                .collect();
            if !missing.is_empty() {
                line.push_str(&format!(
                    "   # no card for {}: 0 by default",
                    missing.join(", ")
                ));
            }
        }
        out.push_str(&line);
        out.push('\n');
    }
    if deck.kind == DeckKind::Dissipative {
        let forced: Vec<&str> = deck
            .module
            .stmts
            .iter()
            .filter_map(|s| match &s.kind {
                StmtKind::Force { coord, .. } => Some(coord.name.as_str()),
                _ => None,
            })
            .collect();
        for s in &deck.module.stmts {
            if let StmtKind::Coord(items) = &s.kind {
                if let Some(c) = items
                    .first()
                    .filter(|c| !forced.contains(&c.name.name.as_str()))
                {
                    out.push_str(&format!(
                        "# No force card for {}: its generalized force is 0.\n",
                        c.name.name
                    ));
                }
            }
        }
    }
    out
}

fn group(stmt: &Stmt) -> &'static str {
    match stmt.kind {
        StmtKind::Title(_) => "title",
        StmtKind::Param(_) => "param",
        StmtKind::Coord(_) => "coord",
        StmtKind::Let { .. } => "let",
        StmtKind::Energy { .. } => "energy",
        StmtKind::Force { .. } => "force",
        StmtKind::Sim(_) => "sim",
        StmtKind::Output(_) => "sim",
        _ => "other",
    }
}

fn sim_comment(deck: &Deck) -> String {
    let names = [
        "Runge-Kutta Euler",
        "Runge-Kutta Niesse",
        "Runge-Kutta Merson",
        "Runge-Kutta Tanaka-4",
        "Runge-Kutta Tanaka-5",
        "Runge-Kutta Chai",
        "Runge-Kutta England",
    ];
    let alg = names
        .get(usize::from(deck.algorithm).wrapping_sub(1))
        .copied()
        .unwrap_or("?");
    let norm = match deck.norm {
        DeckNorm::Rel => "REL",
        DeckNorm::Abs => "ABS",
    };
    let mut s = format!(
        "# The deck's run: LEANS III algorithm {} ({alg}), {norm} error {}, NMAX {}.\n",
        deck.algorithm, deck.emax, deck.nmax
    );
    if deck.error_printout != 0 {
        s.push_str(&format!(
            "# Its error print-out control {} has no equivalent here.\n",
            deck.error_printout
        ));
    }
    s
}

/// The deck lines a span covers, trimmed at the end.
fn quoted_cards(text: &str, span: ergon_syntax::Span) -> Vec<String> {
    let (first, _) = line_col(text, span.start);
    let (last, _) = line_col(text, span.end);
    text.lines()
        .skip(first.saturating_sub(1))
        .take(last + 1 - first.min(last))
        .map(|l| l.trim_end().to_string())
        .filter(|l| !l.trim().is_empty())
        .collect()
}

/// A module as `.erg` text, one statement per line, without comments.
#[cfg(test)]
pub(crate) fn print_module(module: &ergon_syntax::Module) -> String {
    let mut out = String::new();
    for s in &module.stmts {
        out.push_str(&stmt_to_erg(s));
        out.push('\n');
    }
    out
}

/// One statement as `.erg` text (long sums are continued on indented lines).
pub(crate) fn stmt_to_erg(stmt: &Stmt) -> String {
    match &stmt.kind {
        StmtKind::Title(t) => format!("title \"{}\"", t.replace('\\', "\\\\").replace('"', "\\\"")),
        StmtKind::Param(items) => {
            let items: Vec<String> = items
                .iter()
                .map(|p| {
                    let unit = p
                        .unit
                        .as_ref()
                        .map_or(String::new(), |(u, _)| format!(" [{u}]"));
                    format!("{} = {}{unit}", p.name.name, expr_to_erg(&p.value))
                })
                .collect();
            format!("param {}", items.join(", "))
        }
        StmtKind::Coord(items) => {
            let items: Vec<String> = items
                .iter()
                .map(|c| {
                    let name = format!("{}{}", c.name.name, "'".repeat(usize::from(c.primes)));
                    match &c.value {
                        Some(v) => format!("{name} = {}", expr_to_erg(v)),
                        None => name,
                    }
                })
                .collect();
            format!("coord {}", items.join(", "))
        }
        StmtKind::Let { name, value } => wrapped(&format!("let {} = ", name.name), value),
        StmtKind::Energy { kind, value } => wrapped(&format!("{} = ", kind.letter()), value),
        StmtKind::Force { coord, value } => wrapped(&format!("F({}) = ", coord.name), value),
        StmtKind::Sim(settings) => {
            let items: Vec<String> = settings.iter().map(setting).collect();
            format!("sim {}", items.join(", "))
        }
        StmtKind::Output(items) => {
            let items: Vec<String> = items
                .iter()
                .map(|o| {
                    let value = expr_to_erg(&o.expr);
                    if value == o.name {
                        value
                    } else {
                        format!("{} = {value}", o.name)
                    }
                })
                .collect();
            format!("output {}", items.join(", "))
        }
        // Decks produce only the statements above; the family and input statements of
        // the language have no card form.
        _ => "# (a statement that card decks do not produce)".to_string(),
    }
}

fn setting(s: &Setting) -> String {
    format!("{} = {}", s.key.name, expr_to_erg(&s.value))
}

/// `head` then `value`; a long top-level sum is broken after its `+` and `-`.
fn wrapped(head: &str, value: &Expr) -> String {
    let flat = format!("{head}{}", expr_to_erg(value));
    if flat.len() <= WIDTH {
        return flat;
    }
    // The terms of a left-deep chain of `+` and `-`, with the operator before each.
    let mut terms: Vec<(Option<BinOp>, &Expr)> = Vec::new();
    let mut e = value;
    while let ExprKind::Binary { op, lhs, rhs } = &e.kind {
        if !matches!(op, BinOp::Add | BinOp::Sub) {
            break;
        }
        terms.push((Some(*op), rhs));
        e = lhs;
    }
    if terms.is_empty() {
        return flat;
    }
    terms.push((None, e));
    terms.reverse();
    let indent = " ".repeat(head.len());
    let mut out = head.to_string();
    let mut line_len = head.len();
    for (i, (_, term)) in terms.iter().enumerate() {
        // The first term is a left operand (binding power 9), the others right (10).
        let text = child(term, if i == 0 { 9 } else { 10 });
        if i > 0 {
            let op = terms[i].0.map_or("+", BinOp::symbol);
            if line_len + 3 + text.len() > WIDTH {
                out.push_str(&format!(" {op}\n{indent}"));
                line_len = indent.len();
            } else {
                out.push_str(&format!(" {op} "));
                line_len += 3;
            }
        }
        line_len += text.len();
        out.push_str(&text);
    }
    out
}

/// Binding powers of the `.erg` parser: (left, right).
fn binding(op: BinOp) -> (u8, u8) {
    match op {
        BinOp::Or => (1, 2),
        BinOp::And => (3, 4),
        BinOp::Add | BinOp::Sub => (9, 10),
        BinOp::Mul | BinOp::Div => (11, 12),
        BinOp::Pow => (16, 15),
        _ => (7, 8),
    }
}

const ATOM: u8 = 100;
const UNARY: u8 = 13;
const NOT: u8 = 5;

/// How tightly the printed form of `e` holds together.
fn strength(e: &Expr) -> u8 {
    match &e.kind {
        ExprKind::Unary {
            op: UnaryOp::Not, ..
        } => NOT,
        ExprKind::Unary { .. } => UNARY,
        ExprKind::Binary { op, .. } => binding(*op).0,
        ExprKind::Number { .. } | ExprKind::Name { .. } | ExprKind::Call { .. } => ATOM,
        _ => 0,
    }
}

/// `e` as text, parenthesized unless it binds at least as tightly as `min`.
fn child(e: &Expr, min: u8) -> String {
    let text = expr_to_erg(e);
    if strength(e) < min {
        format!("({text})")
    } else {
        text
    }
}

fn is_sign(e: &Expr) -> bool {
    matches!(
        e.kind,
        ExprKind::Unary {
            op: UnaryOp::Neg | UnaryOp::Plus,
            ..
        }
    )
}

/// An expression as `.erg` source with as few parentheses as the parser needs (plus
/// parentheses around a signed right operand, `a*(-b)`, for the reader's sake).
pub(crate) fn expr_to_erg(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number { text, .. } => text.clone(),
        ExprKind::Name { ident, primes } => {
            format!("{}{}", ident.name, "'".repeat(usize::from(*primes)))
        }
        ExprKind::Call { func, args } => format!("{}({})", func.name, list(args)),
        ExprKind::Unary { op, arg } => match op {
            UnaryOp::Not => format!("not {}", child(arg, NOT)),
            _ => {
                let inner = if is_sign(arg) {
                    format!("({})", expr_to_erg(arg))
                } else {
                    child(arg, UNARY)
                };
                format!("{}{inner}", op.symbol())
            }
        },
        ExprKind::Binary { op, lhs, rhs } => {
            let (l, r) = binding(*op);
            let l_min = match op {
                // `(a^b)^c` and `(-a)^2` need their parentheses.
                BinOp::Pow => l + 1,
                // Comparisons do not chain.
                _ if op.is_comparison() => l + 1,
                _ => l,
            };
            let left = child(lhs, l_min);
            let right = if is_sign(rhs) {
                format!("({})", expr_to_erg(rhs))
            } else {
                child(rhs, r)
            };
            let sym = op.symbol();
            match op {
                BinOp::Mul | BinOp::Div | BinOp::Pow => format!("{left}{sym}{right}"),
                _ => format!("{left} {sym} {right}"),
            }
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => format!(
            "if {} then {} else {}",
            child(cond, 1),
            child(then, 1),
            expr_to_erg(otherwise)
        ),
        // Not produced from decks: the syntax crate's fully parenthesized form.
        _ => e.to_string(),
    }
}

fn list(items: &[Expr]) -> String {
    items.iter().map(expr_to_erg).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use ergon_syntax::Module;

    /// Printing and parsing back gives the same tree.
    fn round_trip(src: &str) -> String {
        let e = ergon_syntax::parse_expr(src).unwrap();
        let printed = expr_to_erg(&e);
        let back = ergon_syntax::parse_expr(&printed).unwrap();
        assert_eq!(back.sexpr(), e.sexpr(), "{src} printed as {printed}");
        printed
    }

    #[test]
    fn minimal_parentheses() {
        assert_eq!(round_trip("(a*b)*c"), "a*b*c");
        assert_eq!(round_trip("a*(b*c)"), "a*(b*c)");
        assert_eq!(round_trip("(a-b)-(c-d)"), "a - b - (c - d)");
        assert_eq!(round_trip("-(x^2)"), "-x^2");
        assert_eq!(round_trip("(-x)^2"), "(-x)^2");
        assert_eq!(round_trip("(a^b)^c"), "(a^b)^c");
        assert_eq!(round_trip("a^(b^c)"), "a^b^c");
        assert_eq!(round_trip("2^-1"), "2^(-1)");
        assert_eq!(round_trip("a*-b"), "a*(-b)");
        assert_eq!(round_trip("-(a*b)"), "-(a*b)");
        assert_eq!(round_trip("(-a)*b"), "-a*b");
        assert_eq!(round_trip("- -a"), "-(-a)");
        assert_eq!(round_trip(".5*m*(l*q')^2"), ".5*m*(l*q')^2");
        assert_eq!(round_trip("sign(1.0, q1')"), "sign(1.0, q1')");
    }

    #[test]
    fn the_rest_of_the_grammar_round_trips() {
        round_trip("(a < b) == (c < d)");
        round_trip("not (a < b and c > d) or e >= f");
        round_trip("if a < b then c + 1 else d * 2");
        round_trip("(if a < b then c else d) + 1");
        round_trip("x + (if a < b then c else d)");
    }

    #[test]
    fn long_sums_are_wrapped_and_parse_back() {
        let terms: Vec<String> = (0..30).map(|i| format!("m{i}*q{i}'^2")).collect();
        let src = format!("T = {}\n", terms.join(" + "));
        let (module, diags) = ergon_syntax::parse(&src);
        assert!(diags.is_empty());
        let printed = print_module(&module);
        assert!(printed.lines().count() > 3, "{printed}");
        assert!(printed.lines().all(|l| l.len() <= WIDTH), "{printed}");
        let (back, diags) = ergon_syntax::parse(&printed);
        assert!(diags.is_empty(), "{diags:?}");
        let sx = |m: &Module| match &m.stmts[0].kind {
            StmtKind::Energy { value, .. } => value.sexpr(),
            _ => String::new(),
        };
        assert_eq!(sx(&back), sx(&module));
    }
}
