//! The Rust generator: one file without dependencies, `rustc -O prog.rs`.

use crate::insts::{assignments, literal, Slot, Slots};
use crate::names::quoted;
use crate::plan::Plan;
use crate::{EmitError, Lang};

/// The runtime: the system, RK engine and step rules; switch location and the step attempt;
/// the table and main.
const RUNTIME: [&str; 3] = [
    include_str!("runtime/driver.rs"),
    include_str!("runtime/switch.rs"),
    include_str!("runtime/table.rs"),
];

const HELPERS: &str = r#"// ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) ----------------------------

/// x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order.
fn e_powi(x: f64, n: i32) -> f64 {
    let mut e = n.unsigned_abs();
    let mut square = x;
    let mut product: Option<f64> = None;
    while e != 0 {
        if e & 1 == 1 {
            product = Some(match product {
                None => square,
                Some(p) => p * square,
            });
        }
        e >>= 1;
        if e != 0 {
            square = square * square;
        }
    }
    let magnitude = product.unwrap_or(1.0);
    if n < 0 { 1.0 / magnitude } else { magnitude }
}

/// Fortran SIGN(a, b): |a| when b >= 0 (also b = -0), else -|a| (so -|a| for NaN).
fn e_sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 { a.abs() } else { -a.abs() }
}

/// IEEE 754-2019 minimum: NaN if either is NaN; -0 < +0.
fn e_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a == b {
        if a.is_sign_negative() { a } else { b }
    } else if a < b {
        a
    } else {
        b
    }
}

/// IEEE 754-2019 maximum: NaN if either is NaN; +0 > -0.
fn e_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a == b {
        if a.is_sign_positive() { a } else { b }
    } else if a > b {
        a
    } else {
        b
    }
}
"#;

fn list(xs: &[f64]) -> String {
    xs.iter()
        .map(|&x| literal(x, Lang::Rust))
        .collect::<Vec<_>>()
        .join(", ")
}

fn strings(xs: &[String]) -> String {
    xs.iter()
        .map(|s| format!("\"{}\"", quoted(s, false)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Writes the Rust program.
pub(crate) fn write(p: &Plan) -> Result<String, EmitError> {
    let mut s = String::new();
    for l in p.header_lines(Lang::Rust) {
        s.push_str(format!("// {l}").trim_end());
        s.push('\n');
    }
    s.push_str("\n#![allow(unused, non_upper_case_globals, clippy::all)]\n\n");
    let n = p.n;
    s.push_str("// ---- Sizes ----\n");
    s.push_str(&format!("const N: usize = {n}; // coordinates\nconst NY: usize = {}; // states [q, q']\nconst NM: usize = {}; // entries of M's upper triangle\n", 2 * n, p.n_mass()));
    s.push_str(&format!(
        "const NG: usize = {}; // frozen discontinuities (modes and guards)\n",
        p.n_guards()
    ));
    s.push_str("const NGA: usize = if NG > 0 { NG } else { 1 };\n");
    s.push_str(&format!(
        "const NOUT: usize = {}; // printed outputs besides t\n",
        p.columns.len() - 1
    ));
    s.push_str("const NDYN: usize = NM + N + NG;\n");
    s.push_str(&format!(
        "const NEED_ACCEL: bool = {}; // whether an output uses q''\n\n",
        p.need_accel
    ));
    s.push_str("// ---- Parameters ----\n");
    for (name, id, v) in &p.params {
        s.push_str(&format!(
            "const {id}: f64 = {}; // {name}\n",
            literal(*v, Lang::Rust)
        ));
    }
    s.push_str("\n// ---- Initial state, names ----\n");
    s.push_str(&format!("const Y0: [f64; NY] = [{}];\n", list(&p.y0)));
    s.push_str(&format!(
        "const STATE_NAMES: [&str; NY] = [{}];\n",
        strings(&p.states)
    ));
    s.push_str(&format!(
        "const COLUMNS: [&str; NOUT + 1] = [{}];\n",
        strings(&p.columns)
    ));
    s.push_str(&format!(
        "const TITLE: &str = \"{}\";\n",
        quoted(&p.title, false)
    ));
    s.push_str("/// Kind of each discontinuity: 0 sign (mode +-1), 1 strict comparison, 2 comparison, 3 aint.\n");
    let kinds: Vec<String> = p.discs.iter().map(|(k, _)| k.to_string()).collect();
    s.push_str(&format!(
        "const DISC_KIND: [u8; NGA] = [{}];\n\n",
        if kinds.is_empty() {
            "0".to_string()
        } else {
            kinds.join(", ")
        }
    ));
    let st = &p.settings;
    let lit = |x: f64| literal(x, Lang::Rust);
    s.push_str("// ---- Settings of the run ----\n");
    s.push_str(&format!(
        "const T0: f64 = {};\nconst T1: f64 = {};\nconst PRINT: f64 = {};\n",
        lit(st.t0),
        lit(st.t1),
        lit(st.print_interval)
    ));
    s.push_str(&format!(
        "const RTOL: f64 = {};\nconst ATOL: f64 = {};\n",
        lit(st.rtol),
        lit(st.atol)
    ));
    s.push_str(&format!(
        "const NORM: u8 = {}; // 0 mixed atol + rtol*|y|, 1 REL, 2 ABS\n",
        p.norm_code()
    ));
    s.push_str(&format!(
        "const CONTROL: u8 = {}; // 0 fixed step, 1 Hairer, 2 LEANS halve/double\n",
        p.control.code()
    ));
    s.push_str(&format!(
        "const H_FIXED: f64 = {}; // the fixed step (CONTROL 0)\n",
        lit(p.fixed_step())
    ));
    s.push_str(&format!("const DOUBLE_BELOW: f64 = {}; // halve/double: double when every error is below this share\n", lit(p.double_below())));
    s.push_str(&format!(
        "const NMAX: f64 = {}; // no LEANS step below PRINT/NMAX; 0: no floor\n",
        lit(st.nmax.map_or(0.0, f64::from))
    ));
    s.push_str(&format!("const MAX_STEPS: u64 = {};\n\n", st.max_steps));
    let tab = p.tableau;
    s.push_str(&format!(
        "// ---- The method: {} as a Butcher tableau ----\n",
        tab.name
    ));
    s.push_str(&format!("const NST: usize = {};\n", tab.stages()));
    s.push_str(&format!("const TAB_C: [f64; NST] = [{}];\n", list(tab.c)));
    s.push_str("const TAB_A: [f64; NST * NST] = [\n");
    for row in p.a_full().chunks(tab.stages()) {
        s.push_str(&format!("    {},\n", list(row)));
    }
    s.push_str("];\n");
    s.push_str(&format!("const TAB_B: [f64; NST] = [{}];\n", list(tab.b)));
    s.push_str(&format!(
        "const TAB_E: [f64; NST] = [{}]; // error = h * sum e_j k_j\n",
        list(&p.e_full())
    ));
    s.push_str(&format!(
        "const FSAL: bool = {};\nconst ERR_ORDER: u32 = {};\n\n",
        tab.fsal, tab.error_order
    ));
    let f = p.fmt.constants();
    let [upper, left, plus, space, zero] = f.flags;
    s.push_str(&format!(
        "// ---- Table format: {} ----\n",
        p.fmt.describe()
    ));
    s.push_str(&format!(
        "const FMT_FORTRAN: bool = {}; // Fortran Ew.d (FMT_W.FMT_P) rather than printf\n",
        f.fortran
    ));
    s.push_str(&format!(
        "const FMT_W: i64 = {}; // field width; -1: none\n",
        f.width
    ));
    s.push_str(&format!(
        "const FMT_P: usize = {}; // decimals or precision\n",
        f.precision
    ));
    s.push_str(&format!("const FMT_CONV: char = '{}';\n", f.conv));
    s.push_str(&format!(
        "const FMT_UPPER: bool = {upper};\nconst FMT_LEFT: bool = {left};\nconst FMT_PLUS: bool = {plus};\nconst FMT_SPACE: bool = {space};\nconst FMT_ZERO: bool = {zero};\nconst FMT_ALT: bool = {};\n\n",
        f.alt
    ));
    s.push_str(HELPERS);
    s.push('\n');

    let ids = p.param_ids();
    let slots = p.slots(&ids, false);
    s.push_str("// ---- The dynamics ----\n");
    s.push_str("/// Inputs t, y = [q, q'] and the modes; outputs M (upper triangle, row by row), f, and the\n");
    s.push_str("/// guard quantities. One local per tape register: shared subexpressions are computed once.\n");
    s.push_str("fn dynamics(t: f64, y: &[f64], mode: &[f64], out: &mut [f64]) {\n");
    write_body(&mut s, p, p.dynamics, &slots, &|k| p.dyn_output_name(k));
    s.push_str("}\n\n");
    let oslots = p.slots(&ids, true);
    s.push_str(
        "/// The printed outputs: inputs t, y = [q, q'], q''; one value per column after t.\n",
    );
    s.push_str("fn outputs(t: f64, y: &[f64], qdd: &[f64], out: &mut [f64]) {\n");
    write_body(&mut s, p, p.outputs, &oslots, &|k| p.columns[k + 1].clone());
    s.push_str("}\n\n");
    for part in RUNTIME {
        s.push_str(part);
    }
    Ok(s)
}

fn write_body(
    s: &mut String,
    p: &Plan,
    prog: &ergon_tape::Program,
    slots: &Slots,
    out_name: &dyn Fn(usize) -> String,
) {
    let ids = slots.params;
    let input = |k: u32| match slots.slot(k) {
        Slot::Time => "t".to_string(),
        Slot::State(i) => format!("y[{i}]"),
        Slot::Param(i) => ids[i].clone(),
        Slot::Mode(i) => format!("mode[{i}]"),
        Slot::Accel(i) => format!("qdd[{i}]"),
    };
    for ((r, rhs), inst) in assignments(prog, Lang::Rust, &input)
        .into_iter()
        .zip(&prog.insts)
    {
        match inst {
            ergon_tape::Inst::Input(k) => s.push_str(&format!(
                "    let {r}: f64 = {rhs}; // {}\n",
                p.slot_text(&slots.slot(*k))
            )),
            _ => s.push_str(&format!("    let {r}: f64 = {rhs};\n")),
        }
    }
    for (k, &r) in prog.outputs.iter().enumerate() {
        s.push_str(&format!("    out[{k}] = r{r}; // {}\n", out_name(k)));
    }
}
