//! The Python generator: one Python 3 script using the standard library only.

use crate::insts::{assignments, literal, Slot, Slots};
use crate::names::quoted;
use crate::plan::Plan;
use crate::{EmitError, Lang};

/// The runtime: the system, RK engine and step rules; switch location and the step attempt;
/// the table and main.
const RUNTIME: [&str; 3] = [
    include_str!("runtime/driver.py"),
    include_str!("runtime/switch.py"),
    include_str!("runtime/table.py"),
];

const HELPERS: &str = r#"# ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) --------------------------
# Python's math module raises where IEEE arithmetic gives NaN or an infinity; these helpers
# give the IEEE results instead.

def e_div(a, b):
    if b == 0.0:
        if a == 0.0 or a != a:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b


def e_powi(x, n):
    """x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order."""
    e = abs(n)
    square, product = x, None
    while e != 0:
        if e & 1:
            product = square if product is None else product * square
        e >>= 1
        if e != 0:
            square = square * square
    magnitude = 1.0 if product is None else product
    return e_div(1.0, magnitude) if n < 0 else magnitude


def e_pow(a, b):
    try:
        return math.pow(a, b)
    except OverflowError:
        return math.inf
    except ValueError:
        return math.inf if a == 0.0 and b < 0.0 else math.nan


def e_sqrt(x):
    return math.nan if x < 0.0 else math.sqrt(x)


def e_log(x):
    if x < 0.0:
        return math.nan
    return -math.inf if x == 0.0 else math.log(x)


def e_exp(x):
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


def e_sin(x):
    return math.nan if math.isinf(x) else math.sin(x)


def e_cos(x):
    return math.nan if math.isinf(x) else math.cos(x)


def e_tan(x):
    return math.nan if math.isinf(x) else math.tan(x)


def e_trunc(x):
    if not math.isfinite(x):
        return x
    return math.copysign(float(math.trunc(x)), x)


def e_sign(a, b):
    """Fortran SIGN(a, b): |a| when b >= 0 (also b = -0), else -|a| (so -|a| for NaN)."""
    return abs(a) if b >= 0.0 else -abs(a)


def e_min(a, b):
    """IEEE 754-2019 minimum: NaN if either is NaN; -0 < +0."""
    if a != a or b != b:
        return math.nan
    if a == b:
        return a if math.copysign(1.0, a) < 0.0 else b
    return a if a < b else b


def e_max(a, b):
    """IEEE 754-2019 maximum: NaN if either is NaN; +0 > -0."""
    if a != a or b != b:
        return math.nan
    if a == b:
        return b if math.copysign(1.0, a) < 0.0 else a
    return a if a > b else b
"#;

fn list(xs: &[f64]) -> String {
    xs.iter()
        .map(|&x| literal(x, Lang::Python))
        .collect::<Vec<_>>()
        .join(", ")
}

fn strings(xs: &[String]) -> String {
    xs.iter()
        .map(|s| format!("\"{}\"", quoted(s, false)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Writes the Python program.
pub(crate) fn write(p: &Plan) -> Result<String, EmitError> {
    let mut s = String::from("#!/usr/bin/env python3\n");
    for l in p.header_lines(Lang::Python) {
        s.push_str(format!("# {l}").trim_end());
        s.push('\n');
    }
    s.push_str("\nimport math\nimport sys\n\n");
    let n = p.n;
    s.push_str("# ---- Sizes ----\n");
    s.push_str(&format!("N = {n}  # coordinates\nNY = {}  # states [q, q']\nNM = {}  # entries of M's upper triangle\n", 2 * n, p.n_mass()));
    s.push_str(&format!(
        "NG = {}  # frozen discontinuities (modes and guards)\n",
        p.n_guards()
    ));
    s.push_str(&format!(
        "NEED_ACCEL = {}  # whether an output uses q''\n\n",
        if p.need_accel { "True" } else { "False" }
    ));
    s.push_str("# ---- Parameters ----\n");
    for (name, id, v) in &p.params {
        s.push_str(&format!("{id} = {}  # {name}\n", literal(*v, Lang::Python)));
    }
    s.push_str("\n# ---- Initial state, names ----\n");
    s.push_str(&format!("Y0 = [{}]\n", list(&p.y0)));
    s.push_str(&format!("STATE_NAMES = [{}]\n", strings(&p.states)));
    s.push_str(&format!("COLUMNS = [{}]\n", strings(&p.columns)));
    s.push_str(&format!("TITLE = \"{}\"\n", quoted(&p.title, false)));
    s.push_str("# Kind of each discontinuity: 0 sign (mode +-1), 1 strict comparison, 2 comparison, 3 aint.\n");
    let kinds: Vec<String> = p.discs.iter().map(|(k, _)| k.to_string()).collect();
    s.push_str(&format!("DISC_KIND = [{}]\n\n", kinds.join(", ")));
    let st = &p.settings;
    let lit = |x: f64| literal(x, Lang::Python);
    s.push_str("# ---- Settings of the run ----\n");
    s.push_str(&format!(
        "T0, T1, PRINT = {}, {}, {}\n",
        lit(st.t0),
        lit(st.t1),
        lit(st.print_interval)
    ));
    s.push_str(&format!(
        "RTOL, ATOL = {}, {}\n",
        lit(st.rtol),
        lit(st.atol)
    ));
    s.push_str(&format!(
        "NORM = {}  # 0 mixed atol + rtol*|y|, 1 REL, 2 ABS\n",
        p.norm_code()
    ));
    s.push_str(&format!(
        "CONTROL = {}  # 0 fixed step, 1 Hairer, 2 LEANS halve/double\n",
        p.control.code()
    ));
    s.push_str(&format!(
        "H_FIXED = {}  # the fixed step (CONTROL 0)\n",
        lit(p.fixed_step())
    ));
    s.push_str(&format!(
        "DOUBLE_BELOW = {}  # halve/double: double when every error is below this share\n",
        lit(p.double_below())
    ));
    s.push_str(&format!(
        "NMAX = {}  # no LEANS step below PRINT/NMAX; 0: no floor\n",
        lit(st.nmax.map_or(0.0, f64::from))
    ));
    s.push_str(&format!("MAX_STEPS = {}\n\n", st.max_steps));
    let tab = p.tableau;
    s.push_str(&format!(
        "# ---- The method: {} as a Butcher tableau ----\n",
        tab.name
    ));
    s.push_str(&format!("NST = {}\n", tab.stages()));
    s.push_str(&format!("TAB_C = [{}]\n", list(tab.c)));
    s.push_str("TAB_A = [\n");
    for row in p.a_full().chunks(tab.stages()) {
        s.push_str(&format!("    [{}],\n", list(row)));
    }
    s.push_str("]\n");
    s.push_str(&format!("TAB_B = [{}]\n", list(tab.b)));
    s.push_str(&format!(
        "TAB_E = [{}]  # error = h * sum e_j k_j\n",
        list(&p.e_full())
    ));
    s.push_str(&format!(
        "FSAL = {}\nERR_ORDER = {}\n\n",
        if tab.fsal { "True" } else { "False" },
        tab.error_order
    ));
    let f = p.fmt.constants();
    let b = |x: bool| if x { "True" } else { "False" };
    let [upper, left, plus, space, zero] = f.flags.map(b);
    s.push_str(&format!("# ---- Table format: {} ----\n", p.fmt.describe()));
    s.push_str(&format!(
        "FMT_FORTRAN = {}  # Fortran Ew.d (FMT_W.FMT_P) rather than printf\n",
        b(f.fortran)
    ));
    s.push_str(&format!(
        "FMT_W, FMT_P, FMT_CONV = {}, {}, \"{}\"  # width (-1: none), decimals or precision\n",
        f.width, f.precision, f.conv
    ));
    s.push_str(&format!(
        "FMT_UPPER, FMT_LEFT, FMT_PLUS, FMT_SPACE, FMT_ZERO, FMT_ALT = {upper}, {left}, {plus}, {space}, {zero}, {}\n\n\n",
        b(f.alt)
    ));
    s.push_str(HELPERS);
    s.push_str("\n\n");

    let ids = p.param_ids();
    let slots = p.slots(&ids, false);
    s.push_str("# ---- The dynamics ----\n");
    s.push_str("def dynamics(t, y, mode):\n");
    s.push_str("    \"\"\"Inputs t, y = [q, q'] and the modes; returns M (upper triangle, row by row), f, and\n");
    s.push_str("    the guard quantities. One local per tape register: shared subexpressions are computed\n");
    s.push_str("    once.\"\"\"\n");
    write_body(&mut s, p, p.dynamics, &slots, "mode", &|k| {
        p.dyn_output_name(k)
    });
    s.push_str("\n\n");
    let oslots = p.slots(&ids, true);
    s.push_str("def outputs(t, y, qdd):\n");
    s.push_str("    \"\"\"The printed outputs: inputs t, y = [q, q'], q''; one value per column after t.\"\"\"\n");
    write_body(&mut s, p, p.outputs, &oslots, "mode", &|k| {
        p.columns[k + 1].clone()
    });
    s.push_str("\n\n");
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
    mode: &str,
    out_name: &dyn Fn(usize) -> String,
) {
    let ids = slots.params;
    let input = |k: u32| match slots.slot(k) {
        Slot::Time => "t".to_string(),
        Slot::State(i) => format!("y[{i}]"),
        Slot::Param(i) => ids[i].clone(),
        Slot::Mode(i) => format!("{mode}[{i}]"),
        Slot::Accel(i) => format!("qdd[{i}]"),
    };
    for ((r, rhs), inst) in assignments(prog, Lang::Python, &input)
        .into_iter()
        .zip(&prog.insts)
    {
        match inst {
            ergon_tape::Inst::Input(k) => s.push_str(&format!(
                "    {r} = {rhs}  # {}\n",
                p.slot_text(&slots.slot(*k))
            )),
            _ => s.push_str(&format!("    {r} = {rhs}\n")),
        }
    }
    s.push_str("    return [\n");
    for (k, &r) in prog.outputs.iter().enumerate() {
        s.push_str(&format!("        r{r},  # {}\n", out_name(k)));
    }
    s.push_str("    ]\n");
}
