//! The Fortran spelling of a generated program: one free-form Fortran 2008 file,
//! `gfortran -O2 prog.f90 -o prog`.

use std::borrow::Cow;

use ergon_tape::Program;

use crate::syntax::{codes, reals, Const, Derived, Ident, Int, Routine, Syntax, Value};
use crate::Lang;

/// Fortran 2008, free form; the constants and routines make `module model`.
pub(crate) struct Fortran;

/// A Fortran string literal, split into concatenated pieces so no line gets long.
fn string(text: &str) -> String {
    let esc: Vec<char> = text.chars().collect();
    let pieces: Vec<String> = esc
        .chunks(60)
        .map(|c| format!("\"{}\"", c.iter().collect::<String>().replace('"', "\"\"")))
        .collect();
    if pieces.is_empty() {
        "\"\"".to_string()
    } else {
        pieces.join(" // &\n      ")
    }
}

/// `[a, b, …]` with a continuation every few items.
fn array(items: &[String]) -> String {
    let lines: Vec<String> = items.chunks(4).map(|c| c.join(", ")).collect();
    format!("[ &\n      {}]", lines.join(", &\n      "))
}

/// Splits a comment into lines of at most 110 characters.
fn comment(s: &mut String, indent: &str, text: &str) {
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + word.chars().count() > 108 {
            s.push_str(format!("{indent}! {line}").trim_end());
            s.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    s.push_str(format!("{indent}! {line}").trim_end());
    s.push('\n');
}

/// The declared type of a scalar constant (`None`: an array or a string, never joined).
fn scalar_type(v: &Value) -> Option<&'static str> {
    match v {
        Value::Int(_, Int::U64) => Some("integer(8)"),
        Value::Int(..) | Value::Derived(_) => Some("integer"),
        Value::Real(_) => Some("real(dp)"),
        Value::Bool(_) => Some("logical"),
        Value::Char(_) => Some("character"),
        _ => None,
    }
}

impl Fortran {
    /// The constant's Fortran name: ours in lower case (`print` is taken by the language).
    fn name(c: &Const) -> String {
        match &c.ident {
            Ident::Std("PRINT") => "print_dt".to_string(),
            Ident::Std(s) => s.to_ascii_lowercase(),
            Ident::Param(s) => s.clone(),
        }
    }

    fn scalar(&self, v: &Value) -> String {
        match v {
            Value::Int(i, Int::U64) => format!("{i}_8"),
            Value::Int(i, _) => i.to_string(),
            Value::Real(x) => self.lit(*x),
            Value::Bool(b) => format!(".{b}."),
            Value::Char(ch) => format!("'{ch}'"),
            Value::Derived(Derived::AtLeastOneGuard) => "max(ng, 1)".to_string(),
            Value::Derived(Derived::DynamicsOutputs) => "nm + n + ng".to_string(),
            _ => unreachable!("only scalars have a scalar type"),
        }
    }
}

impl Syntax for Fortran {
    fn lang(&self) -> Lang {
        Lang::Fortran
    }

    fn opening(&self, header: &[String]) -> String {
        let mut s = String::new();
        for l in header {
            comment(&mut s, "", l);
        }
        s.push_str("\nmodule model\n  use, intrinsic :: ieee_arithmetic\n  implicit none\n");
        s.push_str("  integer, parameter :: dp = kind(1.0d0)\n\n");
        s
    }

    fn section(&self, title: &str) -> String {
        format!("  ! ---- {title} ----\n")
    }

    fn note(&self, text: &str) -> String {
        format!("  ! {text}\n")
    }

    fn trailing(&self, code: &str, gap: usize, text: &str) -> String {
        format!("{code}{:gap$}! {text}\n", "")
    }

    fn gap(&self, name: &str) -> usize {
        // The integer constants' comments stand in one column (for one-digit values).
        match name {
            "N" => 7,
            "NY" | "NM" | "NG" | "NORM" => 6,
            "NOUT" => 4,
            _ => 3,
        }
    }

    fn wording<'t>(&self, text: &'t str) -> Cow<'t, str> {
        // Fortran names are lower case; the long one is cut to keep the line short.
        match text {
            "the fixed step (CONTROL 0)" => "the fixed step (control 0)".into(),
            "halve/double: double when every error is below this share" => {
                "halve/double: double below this share".into()
            }
            "no LEANS step below PRINT/NMAX; 0: no floor" => {
                "no LEANS step below print/nmax; 0: no floor".into()
            }
            "Fortran Ew.d (FMT_W.FMT_P) rather than printf" => {
                "Fortran Ew.d (fmt_w.fmt_p) rather than printf".into()
            }
            t => t.into(),
        }
    }

    fn join_key(&self, c: &Const) -> Option<&'static str> {
        scalar_type(&c.value)
    }

    fn declare(&self, c: &Const) -> String {
        let name = Fortran::name(c);
        if let Some(ty) = scalar_type(&c.value) {
            return format!("  {ty}, parameter :: {name} = {}", self.scalar(&c.value));
        }
        match &c.value {
            Value::Str(t) => format!("  character(len=*), parameter :: {name} = {}", string(t)),
            Value::Reals(xs, dim) => format!(
                "  real(dp), parameter :: {name}({}) = {}",
                dim.to_ascii_lowercase(),
                array(&reals(self, xs))
            ),
            Value::Matrix(xs, _, dim) => {
                let d = dim.to_ascii_lowercase();
                format!(
                    "  real(dp), parameter :: {name}({d}, {d}) = reshape({}, [{d}, {d}], order=[2, 1])",
                    array(&reals(self, xs))
                )
            }
            Value::Strs(xs, dim) => {
                let l = xs.iter().map(|x| x.len()).max().unwrap_or(1).max(1);
                let items: Vec<String> = xs.iter().map(|x| string(x)).collect();
                let body = array(&items).replacen("[ &", &format!("[character(len={l}) :: &"), 1);
                format!(
                    "  character(len={l}), parameter :: {name}({}) = {body}",
                    dim.to_ascii_lowercase()
                )
            }
            Value::Codes(ks, dim) => {
                let items: Vec<String> = codes(ks, true).split(", ").map(str::to_string).collect();
                format!(
                    "  integer, parameter :: {name}({}) = {}",
                    dim.to_ascii_lowercase(),
                    array(&items)
                )
            }
            _ => unreachable!("scalars are declared above"),
        }
    }

    fn declare_joined(&self, cs: &[&Const]) -> String {
        let ty = scalar_type(&cs[0].value).unwrap_or("integer");
        let items: Vec<String> = cs
            .iter()
            .map(|c| format!("{} = {}", Fortran::name(c), self.scalar(&c.value)))
            .collect();
        let lines: Vec<String> = items.chunks(3).map(|c| c.join(", ")).collect();
        format!("  {ty}, parameter :: {}", lines.join(", &\n      "))
    }

    fn commented(&self, c: &Const, code: &str, text: &str) -> String {
        // An array's declaration continues over lines: its comment goes above it.
        match scalar_type(&c.value) {
            Some(_) => self.trailing(code, self.gap(c.name()), text),
            None => format!("{}{code}\n", self.note(text)),
        }
    }

    fn helpers(&self) -> String {
        format!("contains\n\n{}\n", include_str!("runtime/semantics.f90"))
    }

    fn routine_open(&self, r: &Routine) -> String {
        let mut s = String::new();
        if let Some(h) = r.heading {
            s.push_str(&self.section(h));
        }
        for l in r.doc {
            s.push_str(&self.note(l));
        }
        let (name, x) = (r.name, r.extra);
        s.push_str(&format!("  subroutine {name}(t, y, {x}, out)\n"));
        s.push_str(&format!(
            "    real(dp), intent(in) :: t, y(*), {x}(*)\n    real(dp), intent(out) :: out(*)\n"
        ));
        s
    }

    fn locals(&self, prog: &Program) -> String {
        let regs: Vec<String> = (0..prog.insts.len()).map(|i| format!("r{i}")).collect();
        // (An output routine with no outputs has no registers.)
        regs.chunks(12)
            .map(|chunk| format!("    real(dp) :: {}\n", chunk.join(", ")))
            .collect()
    }

    fn index(&self, array: &str, i: usize) -> String {
        format!("{array}({})", i + 1)
    }

    fn assign(&self, reg: &str, rhs: &str) -> String {
        format!("    {reg} = {rhs}")
    }

    fn store(&self, k: usize, reg: &str) -> String {
        format!("    out({}) = {reg}", k + 1)
    }

    fn routine_close(&self, r: &Routine) -> String {
        format!("  end subroutine {}\n\n", r.name)
    }

    fn closing(&self) -> &'static str {
        "end module model\n\n"
    }

    fn runtime(&self) -> [&'static str; 3] {
        [
            include_str!("runtime/driver.f90"),
            include_str!("runtime/switch.f90"),
            include_str!("runtime/table.f90"),
        ]
    }
}
