//! Fortran `Ew.d` output editing, as in the 1973 listings: `0.12E+01`.

use crate::number_format::MAX_FIELD;

/// Mantissa digits and exponent of `|x|` written as `0.ddd × 10^exp` with `decimals` digits,
/// rounded to nearest. `x` must be finite and non-zero.
fn fraction_digits(a: f64, decimals: usize) -> (String, i32) {
    // Rust's `{:e}` rounds the exact binary value correctly; its mantissa d.ddd is our 0.dddd
    // shifted one place, so the exponent goes up by one.
    let s = format!("{:.*e}", decimals.saturating_sub(1), a);
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let digits: String = if decimals == 0 {
        String::new()
    } else {
        mantissa.chars().filter(char::is_ascii_digit).collect()
    };
    (digits, exp + 1)
}

/// Right-align `s` in `width` columns, or fill the field with `*` when it does not fit.
fn fit(s: &str, width: usize) -> String {
    if s.len() <= width {
        format!("{s:>width$}")
    } else {
        "*".repeat(width)
    }
}

/// Format `x` as Fortran `Ew.d`: `[-]0.d…dE±ee`, right-aligned in `width` columns.
///
/// As in Fortran, an exponent beyond ±99 drops the `E` to make room for a third digit
/// (`0.10+100`), the leading zero is dropped when only that makes the number fit, and a field
/// too narrow is all `*`. NaN prints as `NaN`, infinities as `Infinity` or `Inf` (gfortran's
/// choice). Zero prints unsigned, even negative zero, because a signed zero in a listing reads
/// as a defect. Width and decimals are capped at [`MAX_FIELD`].
pub(crate) fn fortran_e(x: f64, width: usize, decimals: usize) -> String {
    let width = width.min(MAX_FIELD);
    let decimals = decimals.min(MAX_FIELD);
    if x.is_nan() {
        return fit("NaN", width);
    }
    if x.is_infinite() {
        let sign = if x < 0.0 { "-" } else { "" };
        let long = format!("{sign}Infinity");
        let text = if long.len() <= width {
            long
        } else {
            format!("{sign}Inf")
        };
        return fit(&text, width);
    }
    if decimals + 2 > width {
        // Not even `.d…d` fits; skip the (possibly large) digit string.
        return "*".repeat(width);
    }
    let (digits, exp) = if x == 0.0 {
        ("0".repeat(decimals), 0)
    } else {
        fraction_digits(x.abs(), decimals)
    };
    let e = exp.unsigned_abs();
    let esign = if exp < 0 { '-' } else { '+' };
    let exponent = if e <= 99 {
        format!("E{esign}{e:02}")
    } else {
        format!("{esign}{e:03}")
    };
    let sign = if x < 0.0 { "-" } else { "" };
    let full = format!("{sign}0.{digits}{exponent}");
    if full.len() <= width {
        return fit(&full, width);
    }
    fit(&format!("{sign}.{digits}{exponent}"), width)
}

#[cfg(test)]
mod tests {
    use super::fortran_e;

    fn e10_2(x: f64) -> String {
        fortran_e(x, 10, 2)
    }

    #[test]
    fn matches_the_1973_listings() {
        assert_eq!(e10_2(0.0), "  0.00E+00");
        assert_eq!(e10_2(-0.0), "  0.00E+00");
        assert_eq!(e10_2(1.0), "  0.10E+01");
        assert_eq!(e10_2(1.57), "  0.16E+01");
        assert_eq!(e10_2(-12345.0), " -0.12E+05");
        assert_eq!(e10_2(1e-5), "  0.10E-04");
        assert_eq!(e10_2(0.1), "  0.10E+00");
        assert_eq!(e10_2(0.099), "  0.99E-01");
    }

    #[test]
    fn rounding_carries_into_the_exponent() {
        assert_eq!(e10_2(9.999), "  0.10E+02");
        assert_eq!(e10_2(-0.09999), " -0.10E+00");
        assert_eq!(fortran_e(999.96, 12, 4), "  0.1000E+04");
        assert_eq!(fortran_e(999.94, 12, 4), "  0.9999E+03");
    }

    #[test]
    fn non_finite_and_overflowing_fields() {
        assert_eq!(e10_2(f64::NAN), "       NaN");
        assert_eq!(e10_2(f64::INFINITY), "  Infinity");
        assert_eq!(e10_2(f64::NEG_INFINITY), " -Infinity");
        assert_eq!(fortran_e(f64::NEG_INFINITY, 6, 2), "  -Inf");
        assert_eq!(fortran_e(f64::NAN, 2, 0), "**");
        // Leading zero dropped, then stars.
        assert_eq!(fortran_e(-12345.0, 8, 2), "-.12E+05");
        assert_eq!(fortran_e(-12345.0, 7, 2), "*******");
        assert_eq!(fortran_e(1.0, 3, 5), "***");
    }

    #[test]
    fn three_digit_exponents_drop_the_e() {
        assert_eq!(fortran_e(1e100, 10, 2), "  0.10+101");
        assert_eq!(fortran_e(2.5e-300, 10, 2), "  0.25-299");
        assert_eq!(fortran_e(f64::MIN_POSITIVE / 4.0, 12, 3), "   0.556-308");
    }
}
