//! Printing expressions: source form (re-parsable) and a prefix S-expression form
//! for tests and debugging.

use std::fmt::{self, Display, Formatter, Write};

use crate::ast::{Expr, ExprKind};

impl Expr {
    /// A fully parenthesized prefix form: `-x^2` is `(- (^ x 2))`, `f(a, b)` is
    /// `(f a b)`, `if c then a else b` is `(if c a b)`, `x[i]` is `(index x i)` and
    /// `[a, b]` is `(vec a b)`. Spans are left out, so two parses of differently spaced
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
        ExprKind::Vector(items) => {
            out.push_str("(vec");
            write_args(items, out)?;
        }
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
            ExprKind::Vector(items) => {
                f.write_char('[')?;
                comma_list(f, items)?;
                f.write_char(']')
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
