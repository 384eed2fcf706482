//! Number formats of printed listings: the Fortran `Ew.d` of the 1973 listings and printf-style
//! specifications given by the user.

use crate::fortran::fortran_e;
use crate::printf::printf;

/// The largest width or precision a parsed format may ask for; anything larger is a typo, and
/// refusing it keeps a listing from allocating megabytes per number.
pub const MAX_FIELD: usize = 400;

/// Why a number format string was refused.
#[derive(thiserror::Error, Debug, Clone, PartialEq, Eq)]
pub enum FormatError {
    /// The format is empty.
    #[error("empty number format")]
    Empty,
    /// A printf format that does not start with `%`.
    #[error("number format `{0}` must start with `%` (for example %12.6e)")]
    MissingPercent(String),
    /// The conversion letter is missing or is not one of `e E f F g G`.
    #[error("number format `{format}`: expected a conversion e, E, f, F, g or G, found {found}")]
    BadConversion {
        /// The whole format.
        format: String,
        /// What was found instead, quoted, or "the end".
        found: String,
    },
    /// Text after the conversion letter.
    #[error("number format `{format}`: unexpected text `{rest}` after the conversion")]
    TrailingText {
        /// The whole format.
        format: String,
        /// The text after the conversion.
        rest: String,
    },
    /// A Fortran format that is not of the form `Ew.d`.
    #[error("number format `{0}`: expected a Fortran edit descriptor Ew.d such as E10.2")]
    BadFortran(String),
    /// A width or precision over [`MAX_FIELD`].
    #[error("number format `{0}`: width and precision must be at most {MAX_FIELD}")]
    TooLarge(String),
}

/// The conversion letter of a printf specification.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conversion {
    /// `%e`: `d.ddddde+XX`.
    Exp,
    /// `%f`: `ddd.dddddd`.
    Fixed,
    /// `%g`: `%e` or `%f`, whichever is shorter for the value, trailing zeros removed.
    General,
}

/// A parsed printf-style specification such as `%12.6e`, following C's rules for `double`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PrintfSpec {
    /// `-`: pad on the right instead of the left.
    pub left_align: bool,
    /// `+`: print `+` before non-negative numbers.
    pub plus_sign: bool,
    /// ` `: print a space before non-negative numbers (ignored with `+`).
    pub space_sign: bool,
    /// `0`: pad with zeros after the sign instead of spaces (ignored with `-` and for NaN/inf).
    pub zero_pad: bool,
    /// `#`: always print the decimal point; `%g` keeps its trailing zeros.
    pub alternate: bool,
    /// Minimum field width; the number is never cut to fit.
    pub width: Option<usize>,
    /// Digits after the point (`e`, `f`) or significant digits (`g`); C's default is 6.
    pub precision: Option<usize>,
    /// The conversion letter.
    pub conversion: Conversion,
    /// The letter was upper case (`E F G`): `E+05`, `INF`, `NAN`.
    pub upper: bool,
}

impl PrintfSpec {
    /// Parse `%[flags][width][.precision][l]conv` with conv one of `e E f F g G`; surrounding
    /// blanks are ignored, any other text is refused.
    pub fn parse(s: &str) -> Result<PrintfSpec, FormatError> {
        let text = s.trim();
        if text.is_empty() {
            return Err(FormatError::Empty);
        }
        let Some(body) = text.strip_prefix('%') else {
            return Err(FormatError::MissingPercent(text.to_string()));
        };
        let mut spec = PrintfSpec {
            left_align: false,
            plus_sign: false,
            space_sign: false,
            zero_pad: false,
            alternate: false,
            width: None,
            precision: None,
            conversion: Conversion::Exp,
            upper: false,
        };
        let mut chars = body.char_indices().peekable();
        while let Some(&(_, c)) = chars.peek() {
            match c {
                '-' => spec.left_align = true,
                '+' => spec.plus_sign = true,
                ' ' => spec.space_sign = true,
                '0' => spec.zero_pad = true,
                '#' => spec.alternate = true,
                _ => break,
            }
            chars.next();
        }
        let too_large = || FormatError::TooLarge(text.to_string());
        let number = |chars: &mut std::iter::Peekable<std::str::CharIndices>| {
            let mut n: Option<usize> = None;
            while let Some(&(_, c)) = chars.peek() {
                let Some(d) = c.to_digit(10) else { break };
                let v = n.unwrap_or(0).saturating_mul(10).saturating_add(d as usize);
                n = Some(v.min(MAX_FIELD + 1));
                chars.next();
            }
            n
        };
        spec.width = number(&mut chars);
        if let Some(&(_, '.')) = chars.peek() {
            chars.next();
            // C reads a bare `.` as precision 0.
            spec.precision = Some(number(&mut chars).unwrap_or(0));
        }
        if spec.width.unwrap_or(0) > MAX_FIELD || spec.precision.unwrap_or(0) > MAX_FIELD {
            return Err(too_large());
        }
        // `%le` and `%Lf` are what C programmers type for doubles; the modifier changes nothing.
        if let Some(&(_, 'l' | 'L')) = chars.peek() {
            chars.next();
        }
        let (conversion, upper) = match chars.next() {
            Some((_, 'e')) => (Conversion::Exp, false),
            Some((_, 'E')) => (Conversion::Exp, true),
            Some((_, 'f')) => (Conversion::Fixed, false),
            Some((_, 'F')) => (Conversion::Fixed, true),
            Some((_, 'g')) => (Conversion::General, false),
            Some((_, 'G')) => (Conversion::General, true),
            other => {
                return Err(FormatError::BadConversion {
                    format: text.to_string(),
                    found: other.map_or("the end".to_string(), |(_, c)| format!("`{c}`")),
                })
            }
        };
        spec.conversion = conversion;
        spec.upper = upper;
        if let Some((i, _)) = chars.next() {
            return Err(FormatError::TrailingText {
                format: text.to_string(),
                rest: body[i..].to_string(),
            });
        }
        Ok(spec)
    }
}

/// Number formats for printed tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumberFormat {
    /// Fortran Ew.d as in the 1973 listings, e.g. E10.2 prints 0.12E+01 right-aligned in 10
    /// columns. A field too narrow for the number is filled with `*`, as Fortran does.
    FortranE {
        /// Field width w.
        width: usize,
        /// Digits d after the point.
        decimals: usize,
    },
    /// A printf-style spec given by the user: %12.6e, %10.4f, %g, %.8e ...
    Printf(PrintfSpec),
}

impl Default for NumberFormat {
    /// `%14.6e`: seven significant digits, enough to compare with the old listings and to see
    /// integration error, in a fixed width so columns line up.
    fn default() -> Self {
        NumberFormat::Printf(PrintfSpec {
            left_align: false,
            plus_sign: false,
            space_sign: false,
            zero_pad: false,
            alternate: false,
            width: Some(14),
            precision: Some(6),
            conversion: Conversion::Exp,
            upper: false,
        })
    }
}

impl NumberFormat {
    /// Parse a printf-style format such as `"%12.6e"`.
    pub fn parse_printf(s: &str) -> Result<NumberFormat, FormatError> {
        PrintfSpec::parse(s).map(NumberFormat::Printf)
    }

    /// Parse a Fortran edit descriptor `Ew.d` such as `"E10.2"` (either case).
    pub fn parse_fortran(s: &str) -> Result<NumberFormat, FormatError> {
        let text = s.trim();
        let bad = || FormatError::BadFortran(text.to_string());
        let rest = text
            .strip_prefix('E')
            .or_else(|| text.strip_prefix('e'))
            .ok_or_else(bad)?;
        let (w, d) = rest.split_once('.').ok_or_else(bad)?;
        let digits = |p: &str| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit());
        if !digits(w) || !digits(d) {
            return Err(bad());
        }
        let too_large = || FormatError::TooLarge(text.to_string());
        let width: usize = w.parse().map_err(|_| too_large())?;
        let decimals: usize = d.parse().map_err(|_| too_large())?;
        if width > MAX_FIELD || decimals > MAX_FIELD {
            return Err(too_large());
        }
        if width == 0 {
            return Err(bad());
        }
        Ok(NumberFormat::FortranE { width, decimals })
    }

    /// Parse either kind: a format starting with `%` is printf-style, any other is Fortran.
    pub fn parse(s: &str) -> Result<NumberFormat, FormatError> {
        let text = s.trim();
        if text.is_empty() {
            Err(FormatError::Empty)
        } else if text.starts_with('%') {
            Self::parse_printf(text)
        } else {
            Self::parse_fortran(text)
        }
    }

    /// Format one number.
    pub fn format(&self, x: f64) -> String {
        match self {
            NumberFormat::FortranE { width, decimals } => fortran_e(x, *width, *decimals),
            NumberFormat::Printf(spec) => printf(spec, x),
        }
    }
}
