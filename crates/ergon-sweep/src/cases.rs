//! The cases of a sweep: `--param NAME=...` values and their cartesian product.

use crate::SweepError;

/// The most cases one sweep may have: a typo in a range (`1:10:100000`) or a product of many
/// lists should be an error, not hours of runs.
pub const MAX_CASES: usize = 100_000;

/// One swept name and the values it takes, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSpec {
    /// A parameter or an initial value (`k`, `x`, `x'`), as `--set` takes it.
    pub name: String,
    /// The values, in the order they were given or generated.
    pub values: Vec<f64>,
}

impl ParamSpec {
    /// Parse `NAME=v1,v2,...`, `NAME=start:stop:count` (evenly spaced, both ends included) or
    /// `NAME=start:stop:count:log` (evenly spaced logarithms; both ends positive).
    pub fn parse(text: &str) -> Result<ParamSpec, SweepError> {
        let bad = |why: String| SweepError::BadParam {
            text: text.to_string(),
            why,
        };
        let Some((name, rhs)) = text.split_once('=') else {
            return Err(bad(
                "expected NAME=v1,v2,... or NAME=start:stop:count".into()
            ));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("the name before `=` is empty".into()));
        }
        let rhs = rhs.trim();
        let values = if rhs.contains(':') {
            range(rhs).map_err(bad)?
        } else {
            rhs.split(',')
                .map(|v| number(v.trim()))
                .collect::<Result<Vec<_>, _>>()
                .map_err(bad)?
        };
        Ok(ParamSpec {
            name: name.to_string(),
            values,
        })
    }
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

fn range(rhs: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = rhs.split(':').map(str::trim).collect();
    let log = match parts.as_slice() {
        [_, _, _] => false,
        [_, _, _, "log"] => true,
        [_, _, _, "lin"] => false,
        [_, _, _, other] => {
            return Err(format!(
                "unknown spacing `{other}`: write start:stop:count or start:stop:count:log"
            ))
        }
        _ => return Err("a range is start:stop:count or start:stop:count:log".into()),
    };
    let start = number(parts[0])?;
    let stop = number(parts[1])?;
    let count: usize = parts[2]
        .parse()
        .map_err(|_| format!("the count `{}` is not a whole number", parts[2]))?;
    if count == 0 {
        return Err("the count must be at least 1".into());
    }
    if count > MAX_CASES {
        return Err(format!("the count {count} is more than {MAX_CASES}"));
    }
    if count == 1 {
        if start != stop {
            return Err(format!(
                "a count of 1 cannot reach from {start} to {stop}: give count 2 or more"
            ));
        }
        return Ok(vec![start]);
    }
    if log && (start <= 0.0 || stop <= 0.0) {
        return Err(format!(
            "a logarithmic range needs positive ends, but it is {start} to {stop}"
        ));
    }
    let last = (count - 1) as f64;
    Ok((0..count)
        .map(|i| {
            let f = i as f64 / last;
            // The ends are given exactly rather than through rounding of a + f·(b − a).
            if i == 0 {
                start
            } else if i == count - 1 {
                stop
            } else if log {
                (start.ln() + (stop.ln() - start.ln()) * f).exp()
            } else {
                start + (stop - start) * f
            }
        })
        .collect())
}

/// One case: its number (1-based, the `NNN` of `case_NNN.csv`) and the value of every swept
/// name, in the order of the specs.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// 1-based case number.
    pub number: usize,
    /// (name, value) for each swept name.
    pub values: Vec<(String, f64)>,
}

impl Case {
    /// The value of a swept name in this case.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

/// The cartesian product of the specs, the first spec varying slowest (as nested loops with
/// the first `--param` outermost). No specs give no cases; a name given twice is an error.
pub fn cases(specs: &[ParamSpec]) -> Result<Vec<Case>, SweepError> {
    for (i, s) in specs.iter().enumerate() {
        if specs[..i].iter().any(|p| p.name == s.name) {
            return Err(SweepError::DuplicateParam(s.name.clone()));
        }
        if s.values.is_empty() {
            return Err(SweepError::BadParam {
                text: s.name.clone(),
                why: "no values".into(),
            });
        }
    }
    if specs.is_empty() {
        return Ok(Vec::new());
    }
    let total = specs.iter().try_fold(1usize, |acc, s| {
        acc.checked_mul(s.values.len()).filter(|&n| n <= MAX_CASES)
    });
    let Some(total) = total else {
        return Err(SweepError::TooManyCases {
            limit: MAX_CASES,
            sizes: specs.iter().map(|s| s.values.len()).collect(),
        });
    };
    let mut out = Vec::with_capacity(total);
    let mut index = vec![0usize; specs.len()];
    for number in 1..=total {
        out.push(Case {
            number,
            values: specs
                .iter()
                .zip(&index)
                .map(|(s, &i)| (s.name.clone(), s.values[i]))
                .collect(),
        });
        // Odometer increment, the last spec fastest.
        for d in (0..specs.len()).rev() {
            index[d] += 1;
            if index[d] < specs[d].values.len() {
                break;
            }
            index[d] = 0;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn list_and_ranges() {
        let p = ParamSpec::parse("k = 1, 2.5,4").unwrap();
        assert_eq!(p.name, "k");
        assert_eq!(p.values, vec![1.0, 2.5, 4.0]);
        let r = ParamSpec::parse("c=0:1:5").unwrap();
        assert_eq!(r.values, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let l = ParamSpec::parse("w=0.1:1000:5:log").unwrap();
        let expect = [0.1, 1.0, 10.0, 100.0, 1000.0];
        assert_eq!(l.values.len(), 5);
        for (v, e) in l.values.iter().zip(expect) {
            assert!((v / e - 1.0).abs() < 1e-14, "{v} vs {e}");
        }
        assert_eq!(l.values[0], 0.1);
        assert_eq!(l.values[4], 1000.0);
        let down = ParamSpec::parse("x'=1:-1:3").unwrap();
        assert_eq!(down.name, "x'");
        assert_eq!(down.values, vec![1.0, 0.0, -1.0]);
    }

    #[test]
    fn bad_specs_say_why() {
        let why = |t: &str| match ParamSpec::parse(t) {
            Err(SweepError::BadParam { why, .. }) => why,
            other => panic!("{t}: {other:?}"),
        };
        assert_eq!(why("k"), "expected NAME=v1,v2,... or NAME=start:stop:count");
        assert_eq!(why("k=1,,2"), "a value is missing");
        assert_eq!(why("k=1,two"), "`two` is not a number");
        assert_eq!(why("k=1:2:0"), "the count must be at least 1");
        assert_eq!(why("k=1:2:2.5"), "the count `2.5` is not a whole number");
        assert_eq!(
            why("k=0:2:3:log"),
            "a logarithmic range needs positive ends, but it is 0 to 2"
        );
        assert_eq!(
            why("k=1:2:3:cubic"),
            "unknown spacing `cubic`: write start:stop:count or start:stop:count:log"
        );
        assert_eq!(why("k=inf"), "`inf` is not a finite number");
    }

    #[test]
    fn product_first_spec_slowest() {
        let specs = [
            ParamSpec::parse("a=1,2").unwrap(),
            ParamSpec::parse("b=10:30:3").unwrap(),
        ];
        let cs = cases(&specs).unwrap();
        let got: Vec<(usize, f64, f64)> = cs
            .iter()
            .map(|c| (c.number, c.value("a").unwrap(), c.value("b").unwrap()))
            .collect();
        assert_eq!(
            got,
            vec![
                (1, 1.0, 10.0),
                (2, 1.0, 20.0),
                (3, 1.0, 30.0),
                (4, 2.0, 10.0),
                (5, 2.0, 20.0),
                (6, 2.0, 30.0),
            ]
        );
        assert!(matches!(
            cases(&[specs[0].clone(), specs[0].clone()]),
            Err(SweepError::DuplicateParam(n)) if n == "a"
        ));
        let big = ParamSpec::parse("a=0:1:1000").unwrap();
        assert!(matches!(
            cases(&[big.clone(), big.clone().renamed("b")]),
            Err(SweepError::TooManyCases { .. })
        ));
    }

    impl ParamSpec {
        fn renamed(mut self, n: &str) -> Self {
            self.name = n.into();
            self
        }
    }
}
