//! The C spelling of a generated program: one C99 file, `cc -O2 prog.c -o prog -lm`.

use crate::names::quoted;
use crate::syntax::{codes, reals, strings, Const, Derived, Int, Routine, Syntax, Value};
use crate::Lang;

/// C99.
pub(crate) struct C;

/// The C type of a non-macro constant.
fn ctype(v: &Value) -> &'static str {
    match v {
        Value::Int(_, Int::U64) => "long long",
        Value::Int(..) | Value::Bool(_) | Value::Codes(..) => "int",
        Value::Char(_) => "char",
        Value::Str(_) | Value::Strs(..) => "char *const",
        Value::Real(_) | Value::Reals(..) | Value::Matrix(..) | Value::Derived(_) => "double",
    }
}

impl C {
    /// `NAME = value` (scalar) or `NAME[dim] = {…}`.
    fn binding(&self, c: &Const) -> String {
        let name = c.name();
        match &c.value {
            Value::Reals(xs, dim) => format!("{name}[{dim}] = {{{}}}", reals(self, xs).join(", ")),
            Value::Matrix(xs, n, dim) => {
                let rows: String = xs
                    .chunks(*n)
                    .map(|row| format!("    {},\n", reals(self, row).join(", ")))
                    .collect();
                format!("{name}[{dim} * {dim}] = {{\n{rows}}}")
            }
            Value::Strs(xs, dim) => format!("{name}[{dim}] = {{{}}}", strings(xs)),
            Value::Codes(ks, dim) => format!("{name}[{dim}] = {{{}}}", codes(ks, true)),
            v => format!("{name} = {}", self.scalar(v)),
        }
    }

    fn scalar(&self, v: &Value) -> String {
        match v {
            Value::Int(i, _) => i.to_string(),
            Value::Real(x) => self.lit(*x),
            Value::Bool(b) => u8::from(*b).to_string(),
            Value::Char(ch) => format!("'{ch}'"),
            Value::Str(t) => format!("\"{}\"", quoted(t, false)),
            Value::Derived(Derived::AtLeastOneGuard) => "(NG > 0 ? NG : 1)".to_string(),
            Value::Derived(Derived::DynamicsOutputs) => "(NM + N + NG)".to_string(),
            _ => unreachable!("arrays are bound by `binding`"),
        }
    }
}

impl Syntax for C {
    fn lang(&self) -> Lang {
        Lang::C
    }

    fn opening(&self, header: &[String]) -> String {
        let mut s = String::from("/*\n");
        for l in header {
            s.push_str(&format!(" * {}\n", l.replace("*/", "* /")).replace(" * \n", " *\n"));
        }
        s.push_str(
            " */\n#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\n\n",
        );
        s
    }

    fn section(&self, title: &str) -> String {
        format!("/* ---- {title} ---- */\n")
    }

    fn note(&self, text: &str) -> String {
        format!("/* {text} */\n")
    }

    fn trailing(&self, code: &str, gap: usize, text: &str) -> String {
        format!("{code}{:gap$}/* {} */\n", "", text.replace("*/", "* /"))
    }

    fn gap(&self, name: &str) -> usize {
        // The comments of each block stand in one column (for one-digit values).
        match name {
            "N" => 10,
            "NY" | "NM" | "NG" => 9,
            "NOUT" => 7,
            "NORM" => 12,
            "CONTROL" | "NMAX" => 9,
            "H_FIXED" => 6,
            "DOUBLE_BELOW" => 1,
            "FMT_W" | "FMT_P" => 8,
            _ => 2,
        }
    }

    fn join_key(&self, c: &Const) -> Option<&'static str> {
        (!c.macro_).then(|| ctype(&c.value))
    }

    fn declare(&self, c: &Const) -> String {
        if c.macro_ {
            return format!("#define {} {}", c.name(), self.scalar(&c.value));
        }
        format!("static const {} {};", ctype(&c.value), self.binding(c))
    }

    fn declare_joined(&self, cs: &[&Const]) -> String {
        let parts: Vec<String> = cs.iter().map(|c| self.binding(c)).collect();
        format!("static const {} {};", ctype(&cs[0].value), parts.join(", "))
    }

    fn helpers(&self) -> String {
        format!("{}\n", include_str!("runtime/semantics.c"))
    }

    fn routine_open(&self, r: &Routine) -> String {
        let mut s = match r.heading {
            Some(h) => {
                let body: Vec<String> = r.doc.iter().map(|l| format!(" * {l}")).collect();
                format!("/* ---- {h} ----\n{} */\n", body.join("\n"))
            }
            None => format!("/* ---- {} */\n", r.doc.join(" ")),
        };
        let (name, x) = (r.name, r.extra);
        s.push_str(&format!(
            "static void {name}(double t, const double *y, const double *{x}, double *out) {{\n"
        ));
        s.push_str(&format!("    (void)t; (void)y; (void){x};\n"));
        s
    }

    fn index(&self, array: &str, i: usize) -> String {
        format!("{array}[{i}]")
    }

    fn assign(&self, reg: &str, rhs: &str) -> String {
        format!("    const double {reg} = {rhs};")
    }

    fn store(&self, k: usize, reg: &str) -> String {
        format!("    out[{k}] = {reg};")
    }

    fn routine_close(&self, _r: &Routine) -> String {
        "}\n\n".to_string()
    }

    fn runtime(&self) -> [&'static str; 3] {
        [
            include_str!("runtime/driver.c"),
            include_str!("runtime/switch.c"),
            include_str!("runtime/table.c"),
        ]
    }
}
