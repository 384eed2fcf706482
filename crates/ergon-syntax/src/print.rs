//! Printing expressions: source form (re-parsable) and a prefix S-expression form
//! for tests and debugging.

use std::fmt::{self, Display, Formatter, Write};

use crate::ast::{Expr, ExprKind, IndexRange};

impl Expr {
    /// A fully parenthesized prefix form: `-x^2` is `(- (^ x 2))`, `f(a, b)` is
    /// `(f a b)`, `if c then a else b` is `(if c a b)`, `x[i]` is `(index x i)`,
    /// `x[i]'` is `(' (index x i))`, `[a, b]` is `(vec a b)` and `e for i in 1..n` is
    /// `(for e (in i 1 n))`. Spans are left out, so two parses of differently spaced
    /// text compare equal.
    pub fn sexpr(&self) -> String {
        let mut out = String::new();
        // Writing to a String cannot fail.
        let _ = write_sexpr(self, &mut out);
        out
    }
}

fn write_sexpr(e: &Expr, out: &mut String) -> fmt::Result {
    match &e.kind {
        ExprKind::Number { text, .. } => out.push_str(text),
        ExprKind::Name { ident, primes } => {
            out.push_str(&ident.name);
            for _ in 0..*primes {
                out.push('\'');
            }
        }
        ExprKind::Index { ident, indices } => {
            write!(out, "(index {}", ident.name)?;
            write_args(indices, out)?;
        }
        ExprKind::Element { base, indices } => {
            out.push_str("(element ");
            write_sexpr(base, out)?;
            write_args(indices, out)?;
        }
        ExprKind::Vector(items) => {
            out.push_str("(vec");
            write_args(items, out)?;
        }
        ExprKind::Deriv { arg, primes } => {
            out.push('(');
            for _ in 0..*primes {
                out.push('\'');
            }
            out.push(' ');
            write_sexpr(arg, out)?;
            out.push(')');
        }
        ExprKind::For { body, loops } => {
            out.push_str("(for ");
            write_sexpr(body, out)?;
            for r in loops {
                write_range(r, out)?;
            }
            out.push(')');
        }
        ExprKind::Str(text) => write!(out, "{text:?}")?,
        ExprKind::Unary { op, arg } => {
            write!(out, "({} ", op.symbol())?;
            write_sexpr(arg, out)?;
            out.push(')');
        }
        ExprKind::Binary { op, lhs, rhs } => {
            write!(out, "({} ", op.symbol())?;
            write_sexpr(lhs, out)?;
            out.push(' ');
            write_sexpr(rhs, out)?;
            out.push(')');
        }
        ExprKind::Call { func, args } => {
            write!(out, "({}", func.name)?;
            write_args(args, out)?;
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            out.push_str("(if ");
            write_sexpr(cond, out)?;
            out.push(' ');
            write_sexpr(then, out)?;
            out.push(' ');
            write_sexpr(otherwise, out)?;
            out.push(')');
        }
    }
    Ok(())
}

/// ` (in i a b)` for `i in a..b`, ` (.. a b)` for `a..b`.
fn write_range(r: &IndexRange, out: &mut String) -> fmt::Result {
    match &r.var {
        Some(v) => write!(out, " (in {} ", v.name)?,
        None => out.push_str(" (.. "),
    }
    write_sexpr(&r.start, out)?;
    out.push(' ');
    write_sexpr(&r.end, out)?;
    out.push(')');
    Ok(())
}

impl IndexRange {
    /// The prefix form used by [`Expr::sexpr`]: `(in i 1 n)` or `(.. 1 n)`.
    pub fn sexpr(&self) -> String {
        let mut out = String::new();
        let _ = write_range(self, &mut out);
        out.trim_start().to_string()
    }
}

fn write_args(args: &[Expr], out: &mut String) -> fmt::Result {
    for a in args {
        out.push(' ');
        write_sexpr(a, out)?;
    }
    out.push(')');
    Ok(())
}

/// Source form with every compound subexpression in parentheses, so that parsing the
/// printed text gives back the same tree.
impl Display for Expr {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match &self.kind {
            ExprKind::Number { text, .. } => f.write_str(text),
            ExprKind::Name { ident, primes } => {
                f.write_str(&ident.name)?;
                for _ in 0..*primes {
                    f.write_char('\'')?;
                }
                Ok(())
            }
            ExprKind::Index { ident, indices } => {
                write!(f, "{}[", ident.name)?;
                comma_list(f, indices)?;
                f.write_char(']')
            }
            ExprKind::Element { base, indices } => {
                // The base is a call, printed without parentheses, so the `[` stays adjacent.
                write!(f, "{base}[")?;
                comma_list(f, indices)?;
                f.write_char(']')
            }
            ExprKind::Vector(items) => {
                f.write_char('[')?;
                comma_list(f, items)?;
                f.write_char(']')
            }
            ExprKind::Deriv { arg, primes } => {
                write!(f, "{arg}")?;
                for _ in 0..*primes {
                    f.write_char('\'')?;
                }
                Ok(())
            }
            ExprKind::For { body, loops } => {
                write!(f, "{body}")?;
                for (i, r) in loops.iter().enumerate() {
                    f.write_str(if i == 0 { " for " } else { ", " })?;
                    if let Some(v) = &r.var {
                        write!(f, "{} in ", v.name)?;
                    }
                    write!(f, "{}..{}", r.start, r.end)?;
                }
                Ok(())
            }
            ExprKind::Str(text) => {
                f.write_char('"')?;
                for c in text.chars() {
                    if c == '"' || c == '\\' {
                        f.write_char('\\')?;
                    }
                    f.write_char(c)?;
                }
                f.write_char('"')
            }
            ExprKind::Unary { op, arg } => match op {
                crate::ast::UnaryOp::Not => write!(f, "(not {arg})"),
                _ => write!(f, "({}{arg})", op.symbol()),
            },
            ExprKind::Binary { op, lhs, rhs } => write!(f, "({lhs} {} {rhs})", op.symbol()),
            ExprKind::Call { func, args } => {
                write!(f, "{}(", func.name)?;
                comma_list(f, args)?;
                f.write_char(')')
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => write!(f, "(if {cond} then {then} else {otherwise})"),
        }
    }
}

fn comma_list(f: &mut Formatter<'_>, items: &[Expr]) -> fmt::Result {
    for (i, e) in items.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{e}")?;
    }
    Ok(())
}
