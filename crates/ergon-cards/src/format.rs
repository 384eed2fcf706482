//! Fortran edit descriptors (`6E12.6`, `4I4`, `13A6,A2`, `2X`) and the reading of one field
//! under them.

/// One edit descriptor of a format, repeat counts expanded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edit {
    /// `Ew.d`, `Fw.d`, `Gw.d` or `Dw.d`: a real number in `width` columns.
    Real {
        /// The descriptor letter, for messages.
        letter: char,
        /// Columns.
        width: usize,
        /// Digits after the implied decimal point.
        decimals: usize,
    },
    /// `Iw`: a whole number in `width` columns.
    Int {
        /// Columns.
        width: usize,
    },
    /// `Aw`: `width` characters of text.
    Alpha {
        /// Columns.
        width: usize,
    },
    /// `wX`: `width` columns skipped.
    Skip {
        /// Columns.
        width: usize,
    },
}

impl Edit {
    /// Columns the descriptor covers.
    pub fn width(&self) -> usize {
        match *self {
            Edit::Real { width, .. }
            | Edit::Int { width }
            | Edit::Alpha { width }
            | Edit::Skip { width } => width,
        }
    }

    /// Whether it reads a list item (every descriptor but `X`).
    pub fn is_data(&self) -> bool {
        !matches!(self, Edit::Skip { .. })
    }

    /// The descriptor as written (`E12.6`, `I4`).
    pub fn text(&self) -> String {
        match *self {
            Edit::Real {
                letter,
                width,
                decimals,
            } => format!("{letter}{width}.{decimals}"),
            Edit::Int { width } => format!("I{width}"),
            Edit::Alpha { width } => format!("A{width}"),
            Edit::Skip { width } => format!("{width}X"),
        }
    }
}

/// A format: its descriptors in order and the text it was written as.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Format {
    /// The descriptors, repeat counts expanded (`6E12.6` is six entries).
    pub edits: Vec<Edit>,
    /// As written in the layout, without the parentheses (`4E12.6,2I5`).
    pub text: String,
}

impl Format {
    /// Columns of one record under the whole format.
    pub fn record_width(&self) -> usize {
        self.edits.iter().map(Edit::width).sum()
    }
}

/// The widest field accepted: a card has 80 columns, a typed line a few more.
const MAX_WIDTH: usize = 200;

/// Parse `(6E12.6)`, `4E12.6,2I5` or `13A6,A2` (parentheses optional). Groups in
/// parentheses inside the format are not supported.
pub fn parse_format(text: &str) -> Result<Format, String> {
    let inner = text.trim();
    let inner = inner
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .unwrap_or(inner);
    if inner.contains(['(', ')']) {
        return Err(format!(
            "`{text}`: groups in parentheses inside a format are not supported; write the descriptors out"
        ));
    }
    let mut edits = Vec::new();
    for item in inner.split(',') {
        let item: String = item.chars().filter(|c| !c.is_whitespace()).collect();
        if item.is_empty() {
            return Err(format!("`{text}`: an empty descriptor between commas"));
        }
        let digits = item.chars().take_while(|c| c.is_ascii_digit()).count();
        let (count, rest) = item.split_at(digits);
        let count: usize = if count.is_empty() {
            1
        } else {
            count
                .parse()
                .map_err(|_| format!("`{text}`: bad repeat count `{count}`"))?
        };
        if count == 0 || count > MAX_WIDTH {
            return Err(format!("`{text}`: repeat count {count} is out of range"));
        }
        let upper = rest.to_ascii_uppercase();
        let mut chars = upper.chars();
        let Some(letter) = chars.next() else {
            return Err(format!("`{text}`: `{item}` has no descriptor letter"));
        };
        let spec: String = chars.collect();
        let width = |s: &str| -> Result<usize, String> {
            match s.parse::<usize>() {
                Ok(w) if (1..=MAX_WIDTH).contains(&w) => Ok(w),
                _ => Err(format!(
                    "`{text}`: `{item}` needs a width from 1 to {MAX_WIDTH}"
                )),
            }
        };
        let edit = match letter {
            'E' | 'F' | 'G' | 'D' => {
                let Some((w, d)) = spec.split_once('.') else {
                    return Err(format!(
                        "`{text}`: `{item}` needs a width and decimals, as in {letter}12.6"
                    ));
                };
                let width = width(w)?;
                let decimals: usize = d
                    .parse()
                    .ok()
                    .filter(|&d| d < width)
                    .ok_or_else(|| format!("`{text}`: `{item}` has bad decimals `{d}`"))?;
                Edit::Real {
                    letter,
                    width,
                    decimals,
                }
            }
            'I' => Edit::Int {
                width: width(&spec)?,
            },
            'A' => Edit::Alpha {
                width: width(&spec)?,
            },
            'X' if spec.is_empty() => {
                // `nX`: the repeat count is the width.
                edits.push(Edit::Skip { width: count });
                continue;
            }
            _ => {
                return Err(format!(
                    "`{text}`: `{item}` is not a descriptor this reader knows (E, F, G, D, I, A, X)"
                ))
            }
        };
        edits.extend(std::iter::repeat_n(edit, count));
    }
    if !edits.iter().any(Edit::is_data) {
        return Err(format!("`{text}`: the format reads nothing"));
    }
    Ok(Format {
        edits,
        text: inner.split_whitespace().collect::<Vec<_>>().join(""),
    })
}

/// A value read from a field.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// From an `E`, `F`, `G` or `D` field.
    Real(f64),
    /// From an `I` field.
    Int(i64),
    /// From an `A` field, as typed (trailing blanks kept).
    Text(String),
}

impl Value {
    /// The value as a number (text is not one).
    pub fn number(&self) -> Option<f64> {
        match self {
            Value::Real(x) => Some(*x),
            Value::Int(i) => Some(*i as f64),
            Value::Text(_) => None,
        }
    }
}

/// Why a field could not be read, with an optional hint.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldProblem {
    /// What is wrong, in a few words.
    pub why: String,
    /// How to put it right, when that is not obvious.
    pub help: Option<String>,
}

fn problem(why: String, help: Option<String>) -> FieldProblem {
    FieldProblem { why, help }
}

/// The text of a numeric field with its blanks checked: leading and trailing blanks are
/// padding; a blank between characters is refused. (Fortran's default ignores such blanks, so
/// `3000.0 10000` in one field would read as 3000.01; a number that spills out of its
/// columns must be an error, not a different number.)
fn packed(text: &str, edit: &Edit) -> Result<String, FieldProblem> {
    let t = text.trim();
    if t.contains(char::is_whitespace) {
        return Err(problem(
            format!("`{t}` has a blank inside the field"),
            Some(format!(
                "each value must sit inside its own {} columns ({})",
                edit.width(),
                edit.text()
            )),
        ));
    }
    Ok(t.to_string())
}

/// Read the text of one field under `edit` (not `X`). An all-blank numeric field is 0, as in
/// Fortran.
pub fn read_field(text: &str, edit: &Edit) -> Result<Value, FieldProblem> {
    match *edit {
        Edit::Alpha { .. } => Ok(Value::Text(text.to_string())),
        Edit::Int { .. } => {
            let t = packed(text, edit)?;
            if t.is_empty() {
                return Ok(Value::Int(0));
            }
            let digits = t.strip_prefix(['+', '-']).unwrap_or(&t);
            if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
                return Err(problem(
                    format!("`{t}` is not a whole number"),
                    Some(format!(
                        "an {} field holds digits with an optional sign",
                        edit.text()
                    )),
                ));
            }
            t.parse::<i64>()
                .map(Value::Int)
                .map_err(|_| problem(format!("`{t}` is too large"), None))
        }
        Edit::Real { decimals, .. } => {
            let t = packed(text, edit)?;
            if t.is_empty() {
                return Ok(Value::Real(0.0));
            }
            read_real(&t, &edit.text(), decimals).map(Value::Real)
        }
        Edit::Skip { .. } => Ok(Value::Text(String::new())),
    }
}

/// A Fortran real: sign, digits with an optional point, and an optional exponent written
/// `E±n`, `D±n` or just `±n` (`1.5+3`).
fn read_real(t: &str, edit: &str, decimals: usize) -> Result<f64, FieldProblem> {
    let not_a_number = || {
        problem(
            format!("`{t}` is not a number"),
            Some(format!(
                "write a number such as `1.0E5` or `2.5` inside the field ({edit})"
            )),
        )
    };
    let upper = t.to_ascii_uppercase();
    let body = upper.strip_prefix(['+', '-']).unwrap_or(&upper);
    // Split mantissa and exponent: at E or D, or at a sign after the first character.
    let split = body
        .char_indices()
        .find(|&(i, c)| c == 'E' || c == 'D' || (i > 0 && (c == '+' || c == '-')))
        .map(|(i, _)| i);
    let (mantissa, exponent) = match split {
        Some(i) => {
            let e = &body[i..];
            let e = e.strip_prefix(['E', 'D']).unwrap_or(e);
            (&body[..i], Some(e))
        }
        None => (body, None),
    };
    let mantissa_ok = !mantissa.is_empty()
        && mantissa.chars().filter(|&c| c == '.').count() <= 1
        && mantissa.chars().all(|c| c.is_ascii_digit() || c == '.')
        && mantissa.chars().any(|c| c.is_ascii_digit());
    let exp: i32 = match exponent {
        None => 0,
        Some(e) => {
            let digits = e.strip_prefix(['+', '-']).unwrap_or(e);
            if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
                return Err(not_a_number());
            }
            e.parse().map_err(|_| not_a_number())?
        }
    };
    if !mantissa_ok {
        return Err(not_a_number());
    }
    let negative = upper.starts_with('-');
    let m: f64 = mantissa.parse().map_err(|_| not_a_number())?;
    if !mantissa.contains('.') && m != 0.0 && decimals > 0 {
        // Fortran would place the implied point `decimals` digits from the right; reading it
        // so silently turns 3000 into 0.003.
        let scaled: f64 = format!("{mantissa}e{}", exp - decimals as i32)
            .parse()
            .unwrap_or(f64::NAN);
        return Err(problem(
            format!("`{t}` has no decimal point"),
            Some(format!(
                "under {edit} Fortran reads it as {scaled:e}; write `{mantissa}.` if {m} is meant"
            )),
        ));
    }
    // Rust's parser wants a digit on each side of the point.
    let mut digits = mantissa.to_string();
    if digits.starts_with('.') {
        digits.insert(0, '0');
    }
    if digits.ends_with('.') {
        digits.push('0');
    }
    let v = format!("{}{digits}e{exp}", if negative { "-" } else { "" })
        .parse::<f64>()
        .map_err(|_| not_a_number())?;
    if !v.is_finite() {
        return Err(problem(format!("`{t}` is out of range"), None));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    const E126: Edit = Edit::Real {
        letter: 'E',
        width: 12,
        decimals: 6,
    };

    #[test]
    fn formats_expand_repeats() {
        let f = parse_format("(4E12.6,2I5)").unwrap();
        assert_eq!(f.edits.len(), 6);
        assert_eq!(f.edits[0], E126);
        assert_eq!(f.edits[5], Edit::Int { width: 5 });
        assert_eq!(f.record_width(), 58);
        assert_eq!(f.text, "4E12.6,2I5");
        let t = parse_format("13A6, A2").unwrap();
        assert_eq!(t.record_width(), 80);
        let s = parse_format("(2X,I3)").unwrap();
        assert_eq!(
            s.edits,
            vec![Edit::Skip { width: 2 }, Edit::Int { width: 3 }]
        );
        assert!(parse_format("(2(E12.6))").unwrap_err().contains("groups"));
        assert!(parse_format("(E12)")
            .unwrap_err()
            .contains("width and decimals"));
        assert!(parse_format("(Q4)")
            .unwrap_err()
            .contains("not a descriptor"));
        assert!(parse_format("(3X)").unwrap_err().contains("reads nothing"));
    }

    #[test]
    fn reals_read_as_fortran_does() {
        let r = |t: &str| read_field(t, &E126).map(|v| v.number().unwrap());
        assert_eq!(r("      3000.0").unwrap(), 3000.0);
        assert_eq!(r("   1.0E+05  ").unwrap(), 1.0e5);
        assert_eq!(r("  1.0D-3").unwrap(), 1.0e-3);
        assert_eq!(r("   2.5-3").unwrap(), 2.5e-3);
        assert_eq!(r("   -.75").unwrap(), -0.75);
        assert_eq!(r("            ").unwrap(), 0.0);
        assert_eq!(r("    0").unwrap(), 0.0);
        assert_eq!(r("1.E2").unwrap(), 100.0);
        let e = r("      1.0e5x").unwrap_err();
        assert_eq!(e.why, "`1.0e5x` is not a number");
        let e = r("  3000").unwrap_err();
        assert_eq!(e.why, "`3000` has no decimal point");
        assert!(e.help.unwrap().contains("3e-3"));
        let e = r("3000.0 10000").unwrap_err();
        assert_eq!(e.why, "`3000.0 10000` has a blank inside the field");
        assert!(r("1.2.3").is_err());
        assert!(r("E5").is_err());
        assert!(r("1.0E").is_err());
    }

    #[test]
    fn integers_and_text() {
        let i = |t: &str| read_field(t, &Edit::Int { width: 4 });
        assert_eq!(i("  18").unwrap(), Value::Int(18));
        assert_eq!(i("    ").unwrap(), Value::Int(0));
        assert_eq!(i("  -1").unwrap(), Value::Int(-1));
        assert_eq!(i(" 1.5").unwrap_err().why, "`1.5` is not a whole number");
        assert_eq!(
            read_field("AB C ", &Edit::Alpha { width: 5 }).unwrap(),
            Value::Text("AB C ".into())
        );
    }
}
