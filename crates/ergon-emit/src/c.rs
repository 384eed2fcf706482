//! The C generator: one C99 file, `cc -O2 prog.c -o prog -lm`.

use crate::insts::{assignments, literal, Slot};
use crate::names::quoted;
use crate::plan::Plan;
use crate::{EmitError, Lang};

/// The runtime: the system, RK engine and step rules; switch location and the step attempt;
/// the table and main.
const RUNTIME: [&str; 3] = [
    include_str!("runtime/driver.c"),
    include_str!("runtime/switch.c"),
    include_str!("runtime/table.c"),
];

const HELPERS: &str = r#"/* ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) ---- */

/* x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order. */
static inline double e_powi(double x, int n) {
    unsigned e = n < 0 ? 0u - (unsigned)n : (unsigned)n;
    double square = x, product = 1.0;
    int have = 0;
    while (e != 0) {
        if (e & 1u) { product = have ? product * square : square; have = 1; }
        e >>= 1;
        if (e != 0) square = square * square;
    }
    return n < 0 ? 1.0 / product : product;
}
/* Fortran SIGN(a, b): |a| when b >= 0 (also b = -0), else -|a| (so -|a| for NaN). */
static inline double e_sign(double a, double b) { return b >= 0.0 ? fabs(a) : -fabs(a); }
/* IEEE 754-2019 minimum/maximum: NaN if either is NaN; -0 < +0. */
static inline double e_min(double a, double b) {
    if (isnan(a) || isnan(b)) return NAN;
    if (a == b) return signbit(a) ? a : b;
    return a < b ? a : b;
}
static inline double e_max(double a, double b) {
    if (isnan(a) || isnan(b)) return NAN;
    if (a == b) return signbit(a) ? b : a;
    return a > b ? a : b;
}
"#;

fn list(xs: &[f64]) -> String {
    xs.iter()
        .map(|&x| literal(x, Lang::C))
        .collect::<Vec<_>>()
        .join(", ")
}

fn strings(xs: &[String]) -> String {
    xs.iter()
        .map(|s| format!("\"{}\"", quoted(s, false)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Writes the C program.
pub(crate) fn write(p: &Plan) -> Result<String, EmitError> {
    let mut s = String::new();
    s.push_str("/*\n");
    for l in p.header_lines(Lang::C) {
        s.push_str(&format!(" * {}\n", l.replace("*/", "* /")).replace(" * \n", " *\n"));
    }
    s.push_str(
        " */\n#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\n\n",
    );

    let (n, ng) = (p.n, p.n_guards());
    s.push_str("/* ---- Sizes ---- */\n");
    s.push_str(&format!("#define N {n}          /* coordinates */\n"));
    s.push_str(&format!(
        "#define NY {}         /* states [q, q'] */\n",
        2 * n
    ));
    s.push_str(&format!(
        "#define NM {}         /* entries of M's upper triangle */\n",
        p.n_mass()
    ));
    s.push_str(&format!(
        "#define NG {ng}         /* frozen discontinuities (modes and guards) */\n"
    ));
    s.push_str("#define NGA (NG > 0 ? NG : 1)\n");
    s.push_str(&format!(
        "#define NOUT {}       /* printed outputs besides t */\n",
        p.columns.len() - 1
    ));
    s.push_str("#define NDYN (NM + N + NG)\n");
    s.push_str(&format!(
        "#define NEED_ACCEL {}  /* whether an output uses q'' */\n\n",
        u8::from(p.need_accel)
    ));

    s.push_str("/* ---- Parameters ---- */\n");
    for (name, id, v) in &p.params {
        s.push_str(&format!(
            "static const double {id} = {};  /* {name} */\n",
            literal(*v, Lang::C)
        ));
    }
    s.push_str("\n/* ---- Initial state, names ---- */\n");
    s.push_str(&format!(
        "static const double Y0[NY] = {{{}}};\n",
        list(&p.y0)
    ));
    s.push_str(&format!(
        "static const char *const STATE_NAMES[NY] = {{{}}};\n",
        strings(&p.states)
    ));
    s.push_str(&format!(
        "static const char *const COLUMNS[NOUT + 1] = {{{}}};\n",
        strings(&p.columns)
    ));
    s.push_str(&format!(
        "static const char *const TITLE = \"{}\";\n",
        quoted(&p.title, false)
    ));
    s.push_str("/* Kind of each discontinuity: 0 sign (mode +-1), 1 strict comparison, 2 comparison, 3 aint. */\n");
    let kinds: Vec<String> = p.discs.iter().map(|(k, _)| k.to_string()).collect();
    s.push_str(&format!(
        "static const int DISC_KIND[NGA] = {{{}}};\n\n",
        if kinds.is_empty() {
            "0".to_string()
        } else {
            kinds.join(", ")
        }
    ));

    let st = &p.settings;
    s.push_str("/* ---- Settings of the run ---- */\n");
    s.push_str(&format!(
        "static const double T0 = {}, T1 = {}, PRINT = {};\n",
        literal(st.t0, Lang::C),
        literal(st.t1, Lang::C),
        literal(st.print_interval, Lang::C)
    ));
    s.push_str(&format!(
        "static const double RTOL = {}, ATOL = {};\n",
        literal(st.rtol, Lang::C),
        literal(st.atol, Lang::C)
    ));
    s.push_str(&format!(
        "static const int NORM = {};            /* 0 mixed atol + rtol*|y|, 1 REL, 2 ABS */\n",
        p.norm_code()
    ));
    s.push_str(&format!("static const int CONTROL = {};         /* 0 fixed step, 1 Hairer, 2 LEANS halve/double */\n", p.control.code()));
    s.push_str(&format!(
        "static const double H_FIXED = {};      /* the fixed step (CONTROL 0) */\n",
        literal(p.fixed_step(), Lang::C)
    ));
    s.push_str(&format!("static const double DOUBLE_BELOW = {}; /* halve/double: double when every error is below this share */\n", literal(p.double_below(), Lang::C)));
    s.push_str(&format!("static const double NMAX = {};         /* no LEANS step below PRINT/NMAX; 0: no floor */\n", literal(st.nmax.map_or(0.0, f64::from), Lang::C)));
    s.push_str(&format!(
        "static const long long MAX_STEPS = {};\n\n",
        st.max_steps
    ));

    let tab = p.tableau;
    s.push_str(&format!(
        "/* ---- The method: {} as a Butcher tableau ---- */\n",
        tab.name
    ));
    s.push_str(&format!("#define NST {}\n", tab.stages()));
    s.push_str(&format!(
        "static const double TAB_C[NST] = {{{}}};\n",
        list(tab.c)
    ));
    s.push_str("static const double TAB_A[NST * NST] = {\n");
    let a = p.a_full();
    for row in a.chunks(tab.stages()) {
        s.push_str(&format!("    {},\n", list(row)));
    }
    s.push_str("};\n");
    s.push_str(&format!(
        "static const double TAB_B[NST] = {{{}}};\n",
        list(tab.b)
    ));
    s.push_str(&format!(
        "static const double TAB_E[NST] = {{{}}};  /* error = h * sum e_j k_j */\n",
        list(&p.e_full())
    ));
    s.push_str(&format!(
        "static const int FSAL = {}, ERR_ORDER = {};\n\n",
        u8::from(tab.fsal),
        tab.error_order
    ));

    let f = p.fmt.constants();
    let [upper, left, plus, space, zero] = f.flags.map(u8::from);
    s.push_str(&format!(
        "/* ---- Table format: {} ---- */\n",
        p.fmt.describe()
    ));
    s.push_str(&format!(
        "#define FMT_FORTRAN {}  /* Fortran Ew.d (FMT_W.FMT_P) rather than printf */\n",
        u8::from(f.fortran)
    ));
    s.push_str(&format!(
        "#define FMT_W {}        /* field width; -1: none */\n",
        f.width
    ));
    s.push_str(&format!(
        "#define FMT_P {}        /* decimals or precision */\n",
        f.precision
    ));
    s.push_str(&format!("#define FMT_CONV '{}'\n", f.conv));
    s.push_str(&format!(
        "#define FMT_UPPER {upper}\n#define FMT_LEFT {left}\n#define FMT_PLUS {plus}\n#define FMT_SPACE {space}\n#define FMT_ZERO {zero}\n#define FMT_ALT {}\n\n",
        u8::from(f.alt)
    ));
    s.push_str(HELPERS);
    s.push('\n');

    let ids = p.param_ids();
    // The dynamics routine.
    let slots = p.slots(&ids, false);
    let input = |k: u32| match slots.slot(k) {
        Slot::Time => "t".to_string(),
        Slot::State(i) => format!("y[{i}]"),
        Slot::Param(i) => ids[i].clone(),
        Slot::Mode(i) => format!("mode[{i}]"),
        Slot::Accel(i) => format!("qdd[{i}]"),
    };
    s.push_str("/* ---- The dynamics ----\n");
    s.push_str(" * Inputs t, y = [q, q'] and the modes; outputs M (upper triangle, row by row), f, and the\n");
    s.push_str(" * guard quantities. One local per tape register: shared subexpressions are computed once. */\n");
    s.push_str(
        "static void dynamics(double t, const double *y, const double *mode, double *out) {\n",
    );
    s.push_str("    (void)t; (void)y; (void)mode;\n");
    write_body(&mut s, p, p.dynamics, &input, &slots, &|k| {
        p.dyn_output_name(k)
    });
    s.push_str("}\n\n");

    let oslots = p.slots(&ids, true);
    let oinput = |k: u32| match oslots.slot(k) {
        Slot::Time => "t".to_string(),
        Slot::State(i) => format!("y[{i}]"),
        Slot::Param(i) => ids[i].clone(),
        Slot::Accel(i) => format!("qdd[{i}]"),
        Slot::Mode(i) => format!("mode[{i}]"),
    };
    s.push_str("/* ---- The printed outputs: inputs t, y = [q, q'], q''; one value per column after t. */\n");
    s.push_str(
        "static void outputs(double t, const double *y, const double *qdd, double *out) {\n",
    );
    s.push_str("    (void)t; (void)y; (void)qdd;\n");
    write_body(&mut s, p, p.outputs, &oinput, &oslots, &|k| {
        p.columns[k + 1].clone()
    });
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
    input: &dyn Fn(u32) -> String,
    slots: &crate::insts::Slots,
    out_name: &dyn Fn(usize) -> String,
) {
    for ((r, rhs), inst) in assignments(prog, Lang::C, input)
        .into_iter()
        .zip(&prog.insts)
    {
        match inst {
            ergon_tape::Inst::Input(k) => s.push_str(&format!(
                "    const double {r} = {rhs};  /* {} */\n",
                p.slot_text(&slots.slot(*k)).replace("*/", "* /")
            )),
            _ => s.push_str(&format!("    const double {r} = {rhs};\n")),
        }
    }
    for (k, &r) in prog.outputs.iter().enumerate() {
        s.push_str(&format!(
            "    out[{k}] = r{r};  /* {} */\n",
            out_name(k).replace("*/", "* /")
        ));
    }
}
