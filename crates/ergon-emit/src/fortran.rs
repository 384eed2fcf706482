//! The Fortran generator: one free-form Fortran 2008 file, `gfortran -O2 prog.f90 -o prog`.

use crate::insts::{assignments, literal, Slot, Slots};
use crate::plan::Plan;
use crate::{EmitError, Lang};

/// The runtime: the system, RK engine and step rules; switch location and the step attempt;
/// the table and main.
const RUNTIME: [&str; 3] = [
    include_str!("runtime/driver.f90"),
    include_str!("runtime/switch.f90"),
    include_str!("runtime/table.f90"),
];

const HELPERS: &str = r#"  ! ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) ----

  ! x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order.
  pure real(dp) function e_powi(x, n)
    real(dp), intent(in) :: x
    integer, intent(in) :: n
    real(dp) :: square, product
    integer(8) :: e
    logical :: have
    e = abs(int(n, 8))
    square = x
    product = 1.0_dp
    have = .false.
    do while (e /= 0)
      if (iand(e, 1_8) == 1) then
        if (have) then
          product = product * square
        else
          product = square
          have = .true.
        end if
      end if
      e = shiftr(e, 1)
      if (e /= 0) square = square * square
    end do
    if (n < 0) then
      e_powi = 1.0_dp / product
    else
      e_powi = product
    end if
  end function e_powi

  ! Fortran SIGN(a, b) as the tape defines it: |a| when b >= 0 (also b = -0), else -|a|.
  pure real(dp) function e_sign(a, b)
    real(dp), intent(in) :: a, b
    e_sign = merge(abs(a), -abs(a), b >= 0.0_dp)
  end function e_sign

  ! IEEE 754-2019 minimum and maximum: NaN if either is NaN; -0 < +0.
  pure real(dp) function e_min(a, b)
    real(dp), intent(in) :: a, b
    if (ieee_is_nan(a) .or. ieee_is_nan(b)) then
      e_min = ieee_value(1.0_dp, ieee_quiet_nan)
    else if (a == b) then
      e_min = merge(a, b, sign(1.0_dp, a) < 0.0_dp)
    else
      e_min = merge(a, b, a < b)
    end if
  end function e_min

  pure real(dp) function e_max(a, b)
    real(dp), intent(in) :: a, b
    if (ieee_is_nan(a) .or. ieee_is_nan(b)) then
      e_max = ieee_value(1.0_dp, ieee_quiet_nan)
    else if (a == b) then
      e_max = merge(b, a, sign(1.0_dp, a) < 0.0_dp)
    else
      e_max = merge(a, b, a > b)
    end if
  end function e_max
"#;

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

fn reals(xs: &[f64]) -> Vec<String> {
    xs.iter().map(|&x| literal(x, Lang::Fortran)).collect()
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

/// Writes the Fortran program.
pub(crate) fn write(p: &Plan) -> Result<String, EmitError> {
    let mut s = String::new();
    for l in p.header_lines(Lang::Fortran) {
        comment(&mut s, "", &l);
    }
    s.push_str("\nmodule model\n  use, intrinsic :: ieee_arithmetic\n  implicit none\n");
    s.push_str("  integer, parameter :: dp = kind(1.0d0)\n\n");
    let n = p.n;
    s.push_str("  ! ---- Sizes ----\n");
    s.push_str(&format!(
        "  integer, parameter :: n = {n}       ! coordinates\n"
    ));
    s.push_str(&format!(
        "  integer, parameter :: ny = {}      ! states [q, q']\n",
        2 * n
    ));
    s.push_str(&format!(
        "  integer, parameter :: nm = {}      ! entries of M's upper triangle\n",
        p.n_mass()
    ));
    s.push_str(&format!(
        "  integer, parameter :: ng = {}      ! frozen discontinuities (modes and guards)\n",
        p.n_guards()
    ));
    s.push_str("  integer, parameter :: nga = max(ng, 1)\n");
    s.push_str(&format!(
        "  integer, parameter :: nout = {}    ! printed outputs besides t\n",
        p.columns.len() - 1
    ));
    s.push_str("  integer, parameter :: ndyn = nm + n + ng\n");
    s.push_str(&format!(
        "  logical, parameter :: need_accel = .{}.   ! whether an output uses q''\n\n",
        p.need_accel
    ));
    s.push_str("  ! ---- Parameters ----\n");
    for (name, id, v) in &p.params {
        s.push_str(&format!(
            "  real(dp), parameter :: {id} = {}   ! {name}\n",
            literal(*v, Lang::Fortran)
        ));
    }
    s.push_str("\n  ! ---- Initial state, names ----\n");
    s.push_str(&format!(
        "  real(dp), parameter :: y0(ny) = {}\n",
        array(&reals(&p.y0))
    ));
    let strs = |xs: &[String]| -> (usize, String) {
        let l = xs.iter().map(|x| x.len()).max().unwrap_or(1).max(1);
        let items: Vec<String> = xs.iter().map(|x| string(x)).collect();
        let body = array(&items).replacen("[ &", &format!("[character(len={l}) :: &"), 1);
        (l, body)
    };
    let (l, body) = strs(&p.states);
    s.push_str(&format!(
        "  character(len={l}), parameter :: state_names(ny) = {body}\n"
    ));
    let (l, body) = strs(&p.columns);
    s.push_str(&format!(
        "  character(len={l}), parameter :: columns(nout + 1) = {body}\n"
    ));
    s.push_str(&format!(
        "  character(len=*), parameter :: title = {}\n",
        string(&p.title)
    ));
    s.push_str("  ! Kind of each discontinuity: 0 sign (mode +-1), 1 strict comparison, 2 comparison, 3 aint.\n");
    let mut kinds: Vec<String> = p.discs.iter().map(|(k, _)| k.to_string()).collect();
    if kinds.is_empty() {
        kinds.push("0".into());
    }
    s.push_str(&format!(
        "  integer, parameter :: disc_kind(nga) = {}\n\n",
        array(&kinds)
    ));
    let st = &p.settings;
    let lit = |x: f64| literal(x, Lang::Fortran);
    s.push_str("  ! ---- Settings of the run ----\n");
    s.push_str(&format!(
        "  real(dp), parameter :: t0 = {}, t1 = {}, print_dt = {}\n",
        lit(st.t0),
        lit(st.t1),
        lit(st.print_interval)
    ));
    s.push_str(&format!(
        "  real(dp), parameter :: rtol = {}, atol = {}\n",
        lit(st.rtol),
        lit(st.atol)
    ));
    s.push_str(&format!(
        "  integer, parameter :: norm = {}      ! 0 mixed atol + rtol*|y|, 1 REL, 2 ABS\n",
        p.norm_code()
    ));
    s.push_str(&format!(
        "  integer, parameter :: control = {}   ! 0 fixed step, 1 Hairer, 2 LEANS halve/double\n",
        p.control.code()
    ));
    s.push_str(&format!(
        "  real(dp), parameter :: h_fixed = {}   ! the fixed step (control 0)\n",
        lit(p.fixed_step())
    ));
    s.push_str(&format!(
        "  real(dp), parameter :: double_below = {}   ! halve/double: double below this share\n",
        lit(p.double_below())
    ));
    s.push_str(&format!(
        "  real(dp), parameter :: nmax = {}   ! no LEANS step below print/nmax; 0: no floor\n",
        lit(st.nmax.map_or(0.0, f64::from))
    ));
    s.push_str(&format!(
        "  integer(8), parameter :: max_steps = {}_8\n\n",
        st.max_steps
    ));
    let tab = p.tableau;
    s.push_str(&format!(
        "  ! ---- The method: {} as a Butcher tableau ----\n",
        tab.name
    ));
    s.push_str(&format!("  integer, parameter :: nst = {}\n", tab.stages()));
    s.push_str(&format!(
        "  real(dp), parameter :: tab_c(nst) = {}\n",
        array(&reals(tab.c))
    ));
    s.push_str(&format!(
        "  real(dp), parameter :: tab_a(nst, nst) = reshape({}, [nst, nst], order=[2, 1])\n",
        array(&reals(&p.a_full()))
    ));
    s.push_str(&format!(
        "  real(dp), parameter :: tab_b(nst) = {}\n",
        array(&reals(tab.b))
    ));
    s.push_str("  ! error = h * sum e_j k_j\n");
    s.push_str(&format!(
        "  real(dp), parameter :: tab_e(nst) = {}\n",
        array(&reals(&p.e_full()))
    ));
    s.push_str(&format!(
        "  logical, parameter :: fsal = .{}.\n  integer, parameter :: err_order = {}\n\n",
        tab.fsal, tab.error_order
    ));
    let f = p.fmt.constants();
    let b = |x: bool| if x { ".true." } else { ".false." };
    let [upper, left, plus, space, zero] = f.flags.map(b);
    s.push_str(&format!(
        "  ! ---- Table format: {} ----\n",
        p.fmt.describe()
    ));
    s.push_str(&format!(
        "  logical, parameter :: fmt_fortran = {}   ! Fortran Ew.d (fmt_w.fmt_p) rather than printf\n",
        b(f.fortran)
    ));
    s.push_str(&format!(
        "  integer, parameter :: fmt_w = {}, fmt_p = {}   ! width (-1: none), decimals or precision\n",
        f.width, f.precision
    ));
    s.push_str(&format!(
        "  character, parameter :: fmt_conv = '{}'\n",
        f.conv
    ));
    s.push_str(&format!(
        "  logical, parameter :: fmt_upper = {upper}, fmt_left = {left}, fmt_plus = {plus}, &\n      fmt_space = {space}, fmt_zero = {zero}, fmt_alt = {}\n\n",
        b(f.alt)
    ));
    s.push_str("contains\n\n");
    s.push_str(HELPERS);
    s.push('\n');

    let ids = p.param_ids();
    let slots = p.slots(&ids, false);
    s.push_str("  ! ---- The dynamics ----\n");
    s.push_str("  ! Inputs t, y = [q, q'] and the modes; outputs M (upper triangle, row by row), f, and the\n");
    s.push_str("  ! guard quantities. One local per tape register: shared subexpressions are computed once.\n");
    s.push_str("  subroutine dynamics(t, y, mode, out)\n");
    s.push_str(
        "    real(dp), intent(in) :: t, y(*), mode(*)\n    real(dp), intent(out) :: out(*)\n",
    );
    write_body(&mut s, p, p.dynamics, &slots, &|k| p.dyn_output_name(k));
    s.push_str("  end subroutine dynamics\n\n");
    let oslots = p.slots(&ids, true);
    s.push_str(
        "  ! The printed outputs: inputs t, y = [q, q'], q''; one value per column after t.\n",
    );
    s.push_str("  subroutine outputs(t, y, qdd, out)\n");
    s.push_str(
        "    real(dp), intent(in) :: t, y(*), qdd(*)\n    real(dp), intent(out) :: out(*)\n",
    );
    write_body(&mut s, p, p.outputs, &oslots, &|k| p.columns[k + 1].clone());
    s.push_str("  end subroutine outputs\n\nend module model\n\n");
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
    let regs: Vec<String> = (0..prog.insts.len()).map(|i| format!("r{i}")).collect();
    // (An output routine with no outputs has no registers.)
    for chunk in regs.chunks(12) {
        s.push_str(&format!("    real(dp) :: {}\n", chunk.join(", ")));
    }
    let input = |k: u32| match slots.slot(k) {
        Slot::Time => "t".to_string(),
        Slot::State(i) => format!("y({})", i + 1),
        Slot::Param(i) => ids[i].clone(),
        Slot::Mode(i) => format!("mode({})", i + 1),
        Slot::Accel(i) => format!("qdd({})", i + 1),
    };
    for ((r, rhs), inst) in assignments(prog, Lang::Fortran, &input)
        .into_iter()
        .zip(&prog.insts)
    {
        match inst {
            ergon_tape::Inst::Input(k) => s.push_str(&format!(
                "    {r} = {rhs}   ! {}\n",
                p.slot_text(&slots.slot(*k))
            )),
            _ => s.push_str(&format!("    {r} = {rhs}\n")),
        }
    }
    for (k, &r) in prog.outputs.iter().enumerate() {
        s.push_str(&format!("    out({}) = r{r}   ! {}\n", k + 1, out_name(k)));
    }
}
