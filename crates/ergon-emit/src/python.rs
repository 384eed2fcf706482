//! The Python spelling of a generated program: one Python 3 script using the standard
//! library only.

use crate::names::quoted;
use crate::syntax::{codes, reals, strings, Const, Routine, Syntax, Value};
use crate::Lang;

/// Python 3.
pub(crate) struct Python;

fn boolean(b: bool) -> &'static str {
    if b {
        "True"
    } else {
        "False"
    }
}

impl Python {
    fn value(&self, v: &Value) -> String {
        match v {
            Value::Int(i, _) => i.to_string(),
            Value::Real(x) => self.lit(*x),
            Value::Bool(b) => boolean(*b).to_string(),
            Value::Char(ch) => format!("\"{ch}\""),
            Value::Str(t) => format!("\"{}\"", quoted(t, false)),
            Value::Reals(xs, _) => format!("[{}]", reals(self, xs).join(", ")),
            Value::Matrix(xs, n, _) => {
                let rows: String = xs
                    .chunks(*n)
                    .map(|row| format!("    [{}],\n", reals(self, row).join(", ")))
                    .collect();
                format!("[\n{rows}]")
            }
            Value::Strs(xs, _) => format!("[{}]", strings(xs)),
            Value::Codes(ks, _) => format!("[{}]", codes(ks, false)),
            // Lists know their length: the bounds are left out (`Const::bound`).
            Value::Derived(_) => unreachable!("bounds are not written in Python"),
        }
    }
}

impl Syntax for Python {
    fn lang(&self) -> Lang {
        Lang::Python
    }

    fn opening(&self, header: &[String]) -> String {
        let mut s = String::from("#!/usr/bin/env python3\n");
        for l in header {
            s.push_str(format!("# {l}").trim_end());
            s.push('\n');
        }
        s.push_str("\nimport math\nimport sys\n\n");
        s
    }

    fn section(&self, title: &str) -> String {
        format!("# ---- {title} ----\n")
    }

    fn note(&self, text: &str) -> String {
        format!("# {text}\n")
    }

    fn trailing(&self, code: &str, gap: usize, text: &str) -> String {
        format!("{code}{:gap$}# {text}\n", "")
    }

    fn gap(&self, _name: &str) -> usize {
        2
    }

    fn fixed_arrays(&self) -> bool {
        false
    }

    fn join_key(&self, c: &Const) -> Option<&'static str> {
        // One tuple assignment per run of flags or of numbers.
        Some(match c.value {
            Value::Bool(_) => "flag",
            _ => "value",
        })
    }

    fn declare(&self, c: &Const) -> String {
        format!("{} = {}", c.name(), self.value(&c.value))
    }

    fn declare_joined(&self, cs: &[&Const]) -> String {
        let names: Vec<&str> = cs.iter().map(|c| c.name()).collect();
        let values: Vec<String> = cs.iter().map(|c| self.value(&c.value)).collect();
        format!("{} = {}", names.join(", "), values.join(", "))
    }

    fn helpers(&self) -> String {
        format!("\n{}\n\n", include_str!("runtime/semantics.py"))
    }

    fn routine_open(&self, r: &Routine) -> String {
        let mut s = String::new();
        if let Some(h) = r.heading {
            s.push_str(&self.section(h));
        }
        s.push_str(&format!("def {}(t, y, {}):\n", r.name, r.extra));
        // A docstring says what the function returns; wrapped again for its indentation.
        let doc = r.doc.join(" ").replace("; outputs M", "; returns M");
        let lines = wrap(&doc, 90 - 4, 3);
        s.push_str(&format!("    \"\"\"{}\"\"\"\n", lines.join("\n    ")));
        s
    }

    fn index(&self, array: &str, i: usize) -> String {
        format!("{array}[{i}]")
    }

    fn assign(&self, reg: &str, rhs: &str) -> String {
        format!("    {reg} = {rhs}")
    }

    fn store(&self, _k: usize, reg: &str) -> String {
        format!("        {reg},")
    }

    fn stores_open(&self) -> &'static str {
        "    return [\n"
    }

    fn routine_close(&self, _r: &Routine) -> String {
        "    ]\n\n\n".to_string()
    }

    fn runtime(&self) -> [&'static str; 3] {
        [
            include_str!("runtime/driver.py"),
            include_str!("runtime/switch.py"),
            include_str!("runtime/table.py"),
        ]
    }
}

/// Greedy word wrap to `width` characters, the first line `first` characters shorter.
fn wrap(text: &str, width: usize, first: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![String::new()];
    for word in text.split(' ') {
        let room = if lines.len() == 1 {
            width - first
        } else {
            width
        };
        let line = lines.last_mut().expect("one line at least");
        if !line.is_empty() && line.len() + 1 + word.len() > room {
            lines.push(word.to_string());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}
