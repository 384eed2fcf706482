//! printf-style formatting of `double` following C's rules for `%e`, `%f` and `%g`.

use crate::number_format::{Conversion, PrintfSpec};

/// C's default precision.
const DEFAULT_PRECISION: usize = 6;

/// `d.ddde±XX` with `precision` digits after the point and at least two exponent digits, as C
/// prints; Rust prints `1e5`, so the exponent is rewritten. `a` is finite and non-negative.
fn exp_form(a: f64, precision: usize, alternate: bool) -> String {
    let s = format!("{a:.precision$e}");
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let sign = if exp < 0 { '-' } else { '+' };
    let point = if alternate && precision == 0 { "." } else { "" };
    format!("{mantissa}{point}e{sign}{:02}", exp.unsigned_abs())
}

/// `ddd.ddd`; `a` is finite and non-negative.
fn fixed_form(a: f64, precision: usize, alternate: bool) -> String {
    let point = if alternate && precision == 0 { "." } else { "" };
    format!("{a:.precision$}{point}")
}

/// Remove trailing zeros of the fraction (and a bare point), keeping any exponent.
fn strip_zeros(s: &str) -> String {
    let (num, exp) = match s.find('e') {
        Some(i) => s.split_at(i),
        None => (s, ""),
    };
    if !num.contains('.') {
        return s.to_string();
    }
    let num = num.trim_end_matches('0').trim_end_matches('.');
    format!("{num}{exp}")
}

/// `%g`: precision P significant digits; `%e` style when the exponent X of the rounded value is
/// below -4 or at least P, else `%f` with P-1-X decimals (C99 §7.19.6.1).
fn general_form(a: f64, precision: usize, alternate: bool) -> String {
    let p = precision.max(1);
    let x: i64 = if a == 0.0 {
        0
    } else {
        let s = format!("{:.*e}", p - 1, a);
        s.split_once('e')
            .and_then(|(_, e)| e.parse().ok())
            .unwrap_or(0)
    };
    let s = if x < -4 || x >= p as i64 {
        exp_form(a, p - 1, alternate)
    } else {
        // Here -4 <= x < p, so the decimal count is in 0..=p+3.
        fixed_form(a, (p as i64 - 1 - x) as usize, alternate)
    };
    if alternate {
        s
    } else {
        strip_zeros(&s)
    }
}

/// Format `x` by `spec`.
pub(crate) fn printf(spec: &PrintfSpec, x: f64) -> String {
    let precision = spec.precision.unwrap_or(DEFAULT_PRECISION);
    let negative = x.is_sign_negative() && !x.is_nan();
    let a = x.abs();
    let mut body = if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        "inf".to_string()
    } else {
        match spec.conversion {
            Conversion::Exp => exp_form(a, precision, spec.alternate),
            Conversion::Fixed => fixed_form(a, precision, spec.alternate),
            Conversion::General => general_form(a, precision, spec.alternate),
        }
    };
    if spec.upper {
        body = body.to_uppercase();
    }
    let sign = if negative {
        "-"
    } else if spec.plus_sign {
        "+"
    } else if spec.space_sign {
        " "
    } else {
        ""
    };
    let width = spec.width.unwrap_or(0);
    let len = sign.len() + body.len();
    if len >= width {
        return format!("{sign}{body}");
    }
    let pad = width - len;
    if spec.left_align {
        format!("{sign}{body}{}", " ".repeat(pad))
    } else if spec.zero_pad && x.is_finite() {
        format!("{sign}{}{body}", "0".repeat(pad))
    } else {
        format!("{}{sign}{body}", " ".repeat(pad))
    }
}

#[cfg(test)]
mod tests {
    use crate::NumberFormat;

    fn f(spec: &str, x: f64) -> String {
        NumberFormat::parse_printf(spec)
            .unwrap_or_else(|e| panic!("{spec}: {e}"))
            .format(x)
    }

    // Expected strings are what glibc's printf prints for the same spec and value.
    #[test]
    fn exponent_form() {
        assert_eq!(f("%12.6e", 1.0), "1.000000e+00");
        assert_eq!(f("%14.6e", -12345.0), " -1.234500e+04");
        assert_eq!(f("%.8e", 1e-5), "1.00000000e-05");
        assert_eq!(f("%e", 0.0), "0.000000e+00");
        assert_eq!(f("%.2E", 9.999), "1.00E+01");
        assert_eq!(f("%.3e", 1e300), "1.000e+300");
        assert_eq!(f("%.0e", 2.5), "2e+00");
        assert_eq!(f("%#.0e", 3.0), "3.e+00");
        assert_eq!(f("%+.1e", 0.25), "+2.5e-01");
    }

    #[test]
    fn fixed_form() {
        assert_eq!(f("%10.4f", 1.23456789), "    1.2346");
        assert_eq!(f("%-10.4f", -1.23456789), "-1.2346   ");
        assert_eq!(f("%010.3f", -2.5), "-00002.500");
        assert_eq!(f("%.0f", 0.5), "0");
        assert_eq!(f("%.0f", 1.5), "2");
        assert_eq!(f("% .2f", 1.0), " 1.00");
        assert_eq!(f("%f", 1e-7), "0.000000");
        assert_eq!(f("%lf", 2.0), "2.000000");
    }

    #[test]
    fn general_form() {
        assert_eq!(f("%g", 0.0), "0");
        assert_eq!(f("%g", 100000.0), "100000");
        assert_eq!(f("%g", 1000000.0), "1e+06");
        assert_eq!(f("%g", 0.0001), "0.0001");
        assert_eq!(f("%g", 0.00001), "1e-05");
        assert_eq!(f("%g", 1.0 / 3.0), "0.333333");
        assert_eq!(f("%.3g", 999.6), "1e+03");
        assert_eq!(f("%.3g", 2.5), "2.5");
        assert_eq!(f("%#.3g", 2.5), "2.50");
        assert_eq!(f("%10.4G", 1.5e-7), "   1.5E-07");
        assert_eq!(f("%.0g", 123.0), "1e+02");
        assert_eq!(f("%.17g", 0.1), "0.10000000000000001");
    }

    #[test]
    fn non_finite() {
        assert_eq!(f("%8.3f", f64::NAN), "     nan");
        assert_eq!(f("%08.3f", f64::NEG_INFINITY), "    -inf");
        assert_eq!(f("%+E", f64::INFINITY), "+INF");
        assert_eq!(f("%-5g", f64::NAN), "nan  ");
    }

    #[test]
    fn refuses_malformed_specs() {
        use crate::FormatError;
        assert_eq!(NumberFormat::parse_printf(""), Err(FormatError::Empty));
        assert!(matches!(
            NumberFormat::parse_printf("12.6e"),
            Err(FormatError::MissingPercent(_))
        ));
        assert!(matches!(
            NumberFormat::parse_printf("%12.6d"),
            Err(FormatError::BadConversion { .. })
        ));
        assert!(matches!(
            NumberFormat::parse_printf("%12.6"),
            Err(FormatError::BadConversion { .. })
        ));
        assert!(matches!(
            NumberFormat::parse_printf("%e and more"),
            Err(FormatError::TrailingText { .. })
        ));
        assert!(matches!(
            NumberFormat::parse_printf("%99999999999999999999999.2e"),
            Err(FormatError::TooLarge(_))
        ));
    }
}
