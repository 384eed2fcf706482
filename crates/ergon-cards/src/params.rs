//! The readable parameter file: `NAME = VALUE` lines, `#` comments, arrays as
//! `KG = 40, 40, 40, 40, 40, 40` (setting `KG[1]` to `KG[6]`) or per index `KG[3] = 40`, and
//! the run's times as `sim start = 0, stop = 2, print = 0.01`.

use crate::ParamsError;

/// What a parameter file sets.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamFile {
    /// Overrides in file order (`("KG[1]", 40.0)`); a later line wins over an earlier one.
    pub overrides: Vec<(String, f64)>,
    /// Where each override was written, index for index with `overrides`: the name (for an
    /// array given value by value, each value).
    pub override_places: Vec<Place>,
    /// `sim` settings in file order: `("stop", 2.0)`. The names are `start`, `stop`, `print`.
    pub sim: Vec<(String, f64)>,
    /// Where each `sim` setting's value was written, index for index with `sim`.
    pub sim_places: Vec<Place>,
    /// The arrays given element by element (`KG = 40, 40, 40`): the name, how many values
    /// and the place of the values, so that the caller can check the count against the
    /// model's family (this file does not know the model).
    pub arrays: Vec<(String, usize, Place)>,
}

/// A place in a parameter file: 1-based line and column (in characters) and a length.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Place {
    /// Line, from 1.
    pub line: usize,
    /// Column of the first character, from 1.
    pub column: usize,
    /// Characters covered (at least 1).
    pub length: usize,
}

/// The `sim` settings a parameter file may give.
pub const SIM_SETTINGS: [&str; 3] = ["start", "stop", "print"];

fn is_name(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && c.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Column (1-based, characters) of the byte offset `at` in `line`.
fn column(line: &str, at: usize) -> usize {
    line[..at.min(line.len())].chars().count() + 1
}

/// Parse a parameter file.
pub fn parse_params(text: &str) -> Result<ParamFile, ParamsError> {
    let mut out = ParamFile::default();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let body = raw.split('#').next().unwrap_or("");
        if body.trim().is_empty() {
            continue;
        }
        let at = |sub: &str| -> usize {
            // Byte offset of `sub`, a slice of `raw`.
            (sub.as_ptr() as usize).saturating_sub(raw.as_ptr() as usize)
        };
        let place = |sub: &str| Place {
            line: line_no,
            column: column(raw, at(sub)),
            length: sub.chars().count().max(1),
        };
        let bad = |sub: &str, why: String| {
            let p = place(sub);
            ParamsError {
                line: p.line,
                column: p.column,
                length: p.length,
                why,
            }
        };
        let trimmed = body.trim_start();
        if let Some(rest) = trimmed.strip_prefix("sim ") {
            for item in rest.split(',') {
                let item_t = item.trim();
                let Some((name, value)) = item_t.split_once('=') else {
                    return Err(bad(
                        item_t,
                        "a sim setting is NAME = VALUE, as in `sim stop = 2`".into(),
                    ));
                };
                let name = name.trim();
                if !SIM_SETTINGS.contains(&name) {
                    return Err(bad(name, format!("`{name}` is not a sim setting of a parameter file (start, stop, print)")));
                }
                let v = value.trim();
                out.sim
                    .push((name.to_string(), number(v).map_err(|w| bad(v, w))?));
                out.sim_places
                    .push(place(if v.is_empty() { item_t } else { v }));
            }
            continue;
        }
        let Some((lhs, rhs)) = body.split_once('=') else {
            let t = body.trim();
            return Err(bad(t, "expected NAME = VALUE".into()));
        };
        let name = lhs.trim();
        let (base, index) = match name.split_once('[') {
            Some((b, ix)) => {
                let Some(ix) = ix.strip_suffix(']') else {
                    return Err(bad(name, format!("`{name}`: an index is written NAME[i]")));
                };
                match ix.trim().parse::<usize>() {
                    Ok(k) if k >= 1 => (b.trim(), Some(k)),
                    _ => {
                        return Err(bad(
                            name,
                            format!("`{name}`: the index must be a whole number from 1"),
                        ))
                    }
                }
            }
            None => (name, None),
        };
        if !is_name(base) {
            return Err(bad(
                if name.is_empty() { body } else { name },
                format!("`{name}` is not a parameter name"),
            ));
        }
        let mut nums = Vec::new();
        let mut places = Vec::new();
        for piece in rhs.split(',') {
            let v = piece.trim();
            // The value's own text for the column, or the whole right side when it is empty.
            let shown = if v.is_empty() { rhs } else { v };
            nums.push(number(v).map_err(|w| bad(shown, w))?);
            places.push(place(shown));
        }
        match (index, nums.len()) {
            (Some(k), 1) => {
                out.overrides.push((format!("{base}[{k}]"), nums[0]));
                out.override_places.push(place(name));
            }
            (Some(_), _) => {
                return Err(bad(
                    rhs.trim(),
                    format!("`{name}` is one element: give one value"),
                ))
            }
            (None, 1) => {
                out.overrides.push((base.to_string(), nums[0]));
                out.override_places.push(place(name));
            }
            (None, n) => {
                out.arrays.push((base.to_string(), n, place(rhs.trim())));
                out.overrides.extend(
                    nums.iter()
                        .enumerate()
                        .map(|(k, &v)| (format!("{base}[{}]", k + 1), v)),
                );
                out.override_places.extend(places);
            }
        }
    }
    Ok(out)
}

fn number(v: &str) -> Result<f64, String> {
    if v.is_empty() {
        return Err("a value is missing".into());
    }
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("`{v}` is not a finite number")),
        Err(_) => Err(format!("`{v}` is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_arrays_indices_and_sim() {
        let p = parse_params(
            "# comment\nMT = 15.5405   # table mass\nKG = 40, 40,40\nKF[2] = 7.5\nsim start = 0, stop = 2.5\n\n",
        )
        .unwrap();
        assert_eq!(
            p.overrides,
            vec![
                ("MT".to_string(), 15.5405),
                ("KG[1]".to_string(), 40.0),
                ("KG[2]".to_string(), 40.0),
                ("KG[3]".to_string(), 40.0),
                ("KF[2]".to_string(), 7.5),
            ]
        );
        assert_eq!(
            p.sim,
            vec![("start".to_string(), 0.0), ("stop".to_string(), 2.5)]
        );
        // A name's place for one value; each value's own in an array.
        assert_eq!(p.override_places.len(), p.overrides.len());
        let at = |i: usize| (p.override_places[i].line, p.override_places[i].column);
        assert_eq!(
            [at(0), at(1), at(3), at(4)],
            [(2, 1), (3, 6), (3, 13), (4, 1)]
        );
        assert_eq!(
            p.arrays,
            vec![(
                "KG".to_string(),
                3,
                Place {
                    line: 3,
                    column: 6,
                    length: 9
                }
            )]
        );
        let stop = p.sim_places[1];
        assert_eq!((stop.line, stop.column, stop.length), (5, 23, 3));
    }

    #[test]
    fn values_that_are_not_finite_are_refused() {
        let e = parse_params("m = nan\n").unwrap_err().to_string();
        assert_eq!(e, "line 1, column 5: `nan` is not a finite number");
        let e = parse_params("sim stop = inf\n").unwrap_err().to_string();
        assert_eq!(e, "line 1, column 12: `inf` is not a finite number");
    }

    #[test]
    fn errors_have_line_and_column() {
        let e = |t: &str| parse_params(t).unwrap_err().to_string();
        assert_eq!(
            e("MT = 1\nKG = 40, 4o\n"),
            "line 2, column 10: `4o` is not a number"
        );
        assert_eq!(e("MT 1\n"), "line 1, column 1: expected NAME = VALUE");
        assert_eq!(
            e("KG[0] = 1\n"),
            "line 1, column 1: `KG[0]`: the index must be a whole number from 1"
        );
        assert_eq!(
            e("KG[2] = 1, 2\n"),
            "line 1, column 9: `KG[2]` is one element: give one value"
        );
        assert_eq!(e("sim stop = 2, step = 1\n"), "line 1, column 15: `step` is not a sim setting of a parameter file (start, stop, print)");
        assert_eq!(
            e("  2x = 1\n"),
            "line 1, column 3: `2x` is not a parameter name"
        );
        assert_eq!(e("KG = 1,,2\n"), "line 1, column 5: a value is missing");
    }
}
