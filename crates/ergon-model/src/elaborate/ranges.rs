//! Ranges, loops and subscripts: integer constants evaluated at elaboration (their
//! parameters become structural), loop variables bound in the scope, element names.

use ergon_sym::ExprId;
use ergon_syntax::{Expr, Ident, IndexRange, Span};

use super::{label, Binding, Ctx, Elaborator};
use crate::value::range_len;

/// Every index tuple of `dims`, in row-major order.
pub(super) fn index_tuples(dims: &[(i64, i64)]) -> Vec<Vec<i64>> {
    let mut out = vec![Vec::new()];
    for &(lo, hi) in dims {
        let mut next = Vec::with_capacity(out.len() * range_len((lo, hi)));
        for prefix in &out {
            for i in lo..=hi {
                let mut t = prefix.clone();
                t.push(i);
                next.push(t);
            }
        }
        out = next;
    }
    out
}

/// `x[1]`, `K[1,2]`: the scalar name of an element (and how printed equations spell it,
/// so that they parse back).
pub(super) fn element_name(base: &str, idx: &[i64]) -> String {
    if idx.is_empty() {
        return base.to_string();
    }
    let parts: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
    format!("{base}[{}]", parts.join(","))
}

pub(super) fn primes_text(primes: u8) -> String {
    "'".repeat(primes as usize)
}

/// Longest range accepted.
const MAX_RANGE: i64 = 1_000_000;
/// Most loop iterations and family elements one model may expand to, so that a wrong bound
/// is an error rather than a machine that runs out of memory.
const MAX_EXPANSION: u64 = 5_000_000;

impl Elaborator<'_> {
    /// Counts `n` more iterations or elements; false (after one error) beyond the budget.
    pub(super) fn spend(&mut self, n: u64, span: Span) -> bool {
        self.expansion = self.expansion.saturating_add(n);
        if self.expansion <= MAX_EXPANSION {
            return true;
        }
        if self.expansion.saturating_sub(n) <= MAX_EXPANSION {
            self.error(
                span,
                format!("the model expands to more than {MAX_EXPANSION} elements and loop steps"),
                "stopped here",
            )
            .help = Some("check the ranges; split very large models".into());
        }
        false
    }

    /// An integer constant: a range bound or a subscript, in numbers, parameters and loop
    /// variables. The parameters it uses become structural.
    pub(super) fn int_const(&mut self, e: &Expr, what: &str) -> Option<i64> {
        let id = self.expr(e, Ctx::Constant)?;
        self.mark_structural(id);
        let env = |s: ExprId| self.param_values.get(&s).copied();
        let v = self.pool.eval(id, &env).unwrap_or(f64::NAN);
        let text = &self.source.get(e.span.range()).unwrap_or("").to_string();
        if !v.is_finite() {
            self.error(
                e.span,
                format!("{what} `{text}` is not a finite number"),
                "not a number",
            );
            return None;
        }
        if v.abs() > 1e9 {
            // Not `{v}`: past 2^53 the number read is not the one written.
            self.error(
                e.span,
                format!("{what} must be a whole number from -1e9 to 1e9, but `{text}` is beyond"),
                "too large",
            )
            .help = Some("ranges and subscripts are integers, such as `1..n` or `x[i+1]`".into());
            return None;
        }
        if v.fract() != 0.0 {
            self.error(
                e.span,
                format!(
                    "{what} must be a whole number, but `{text}` is {}",
                    crate::number_text(v)
                ),
                "not a whole number",
            )
            .help = Some("ranges and subscripts are integers, such as `1..n` or `x[i+1]`".into());
            return None;
        }
        Some(v as i64)
    }

    pub(super) fn mark_structural(&mut self, e: ExprId) {
        let mut stack = self.pool.free_symbols(e);
        while let Some(s) = stack.pop() {
            if let Some(i) = self.params.iter().position(|p| p.symbol == s) {
                if self.structural.insert(i) {
                    stack.extend(self.pool.free_symbols(self.params[i].value));
                }
            }
        }
    }

    /// A range `a..b`; an empty one is an error unless `allow_empty` (sums over `1..0`).
    pub(super) fn range(&mut self, r: &IndexRange, allow_empty: bool) -> Option<(i64, i64)> {
        let lo = self.int_const(&r.start, "a range bound");
        let hi = self.int_const(&r.end, "a range bound");
        let (lo, hi) = (lo?, hi?);
        if hi - lo >= MAX_RANGE {
            self.error(
                r.span,
                format!("the range {lo}..{hi} is too long"),
                format!("more than {MAX_RANGE} values"),
            )
            .help = Some(
                "families and loops expand to one expression per value; is the bound right?".into(),
            );
            return None;
        }
        if hi < lo && !allow_empty {
            self.error(
                r.span,
                format!("the range {lo}..{hi} is empty"),
                format!("no integers from {lo} up to {hi}"),
            )
            .help = Some("a range `a..b` counts up from `a` to `b`, both included".into());
            return None;
        }
        Some((lo, hi))
    }

    /// Bind a loop variable; returns what it shadowed, or `None` after an error.
    pub(super) fn bind_var(&mut self, var: &Ident, v: i64) -> Option<Option<(Binding, Span)>> {
        if let Some(&(b, first)) = self.scope.get(&var.name) {
            if !matches!(b, Binding::Index(_)) || first != var.span {
                self.error(
                    var.span,
                    format!("the loop variable `{}` is already defined", var.name),
                    "choose another name",
                )
                .secondary
                .push(label(first, "defined here"));
                return None;
            }
        }
        Some(
            self.scope
                .insert(var.name.clone(), (Binding::Index(v), var.span)),
        )
    }

    pub(super) fn unbind_var(&mut self, var: &Ident, old: Option<(Binding, Span)>) {
        match old {
            Some(b) => self.scope.insert(var.name.clone(), b),
            None => self.scope.remove(&var.name),
        };
    }

    /// Runs `body` for every value of the loops (inner ranges may use outer variables).
    /// False after an error.
    pub(super) fn iterate(
        &mut self,
        loops: &[IndexRange],
        allow_empty: bool,
        body: &mut dyn FnMut(&mut Self) -> bool,
    ) -> bool {
        let Some((first, rest)) = loops.split_first() else {
            return body(self);
        };
        let Some((lo, hi)) = self.range(first, allow_empty) else {
            return false;
        };
        let Some(var) = &first.var else {
            return false;
        };
        for i in lo..=hi {
            if !self.spend(1, first.span) {
                return false;
            }
            let Some(old) = self.bind_var(var, i) else {
                return false;
            };
            let ok = self.iterate(rest, allow_empty, body);
            self.unbind_var(var, old);
            if !ok {
                return false;
            }
        }
        true
    }
}
