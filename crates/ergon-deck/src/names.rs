//! What the names of a deck mean, and what they are called in a `.erg` model.

/// A generalized coordinate of a deck: `Q` (no digit) or `Q0` ... `Q9`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct CoordId(pub Option<u8>);

impl CoordId {
    /// The name on the cards and in the model (`Q1`, `Q`).
    pub fn name(self) -> String {
        match self.0 {
            Some(d) => format!("Q{d}"),
            None => "Q".to_string(),
        }
    }

    /// The velocity's name on the cards (`DQ1DT`).
    pub fn velocity_name(self) -> String {
        match self.0 {
            Some(d) => format!("DQ{d}DT"),
            None => "DQDT".to_string(),
        }
    }
}

/// What a (compacted, upper-case) name on a card refers to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum NameKind {
    /// `T`
    Time,
    /// `Q`, `Q1`
    Position(CoordId),
    /// `DQDT`, `DQ1DT`
    Velocity(CoordId),
    /// Anything else: a constant (it must be defined on a constant card).
    Constant,
}

/// Classifies a name as the 1973 program did: `T` is time, `Q` with at most one digit a
/// coordinate, `DQ…DT` its velocity, every other name a constant.
pub(crate) fn classify(name: &str) -> NameKind {
    if name == "T" {
        return NameKind::Time;
    }
    let coord = |rest: &str| -> Option<CoordId> {
        match rest.as_bytes() {
            [] => Some(CoordId(None)),
            [d] if d.is_ascii_digit() => Some(CoordId(Some(d - b'0'))),
            _ => None,
        }
    };
    if let Some(c) = name.strip_prefix('Q').and_then(coord) {
        return NameKind::Position(c);
    }
    if let Some(c) = name
        .strip_prefix("DQ")
        .and_then(|r| r.strip_suffix("DT"))
        .and_then(coord)
    {
        return NameKind::Velocity(c);
    }
    NameKind::Constant
}

/// Deck constant names that mean something else in a `.erg` model, and what that is.
/// Deck names are upper case, so lower-case keywords, `t`, `pi` and the function names
/// cannot clash; only the energy letters can (`T` is time on the cards, never a constant).
const CLASHES: &[(&str, &str)] = &[
    ("V", "the potential energy"),
    ("D", "the dissipation function"),
    ("L", "the Lagrangian"),
    ("P", "the power statement"),
];

/// The model name of a deck constant, and, when it has to differ, why. Deck names have
/// no `_`, so the renamed `L_` cannot clash with another constant.
pub(crate) fn model_constant_name(name: &str) -> (String, Option<&'static str>) {
    match CLASHES.iter().find(|(c, _)| *c == name) {
        Some((_, why)) => (format!("{name}_"), Some(why)),
        None => (name.to_string(), None),
    }
}

/// A Fortran function of the decks: how many arguments it takes and how it is written
/// in a model.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Fortran {
    /// A `.erg` function of the same meaning and arity.
    Same(&'static str, usize),
    /// `ALOG10(x)`, written `log(x)/log(10)`.
    Log10,
    /// `AMAX1`/`AMIN1`: two or more arguments, the `.erg` `max`/`min`.
    Extremum(&'static str),
    /// `MOD(a, b)`, written `a - b*aint(a/b)` (Fortran's truncating remainder).
    Mod,
}

/// The Fortran functions a deck may use, by name.
pub(crate) const FUNCTIONS: &[(&str, Fortran)] = &[
    ("SIN", Fortran::Same("sin", 1)),
    ("COS", Fortran::Same("cos", 1)),
    ("TAN", Fortran::Same("tan", 1)),
    ("SQRT", Fortran::Same("sqrt", 1)),
    ("EXP", Fortran::Same("exp", 1)),
    ("ALOG", Fortran::Same("log", 1)),
    ("ALOG10", Fortran::Log10),
    ("ATAN", Fortran::Same("atan", 1)),
    ("ATAN2", Fortran::Same("atan2", 2)),
    ("TANH", Fortran::Same("tanh", 1)),
    ("ABS", Fortran::Same("abs", 1)),
    ("SIGN", Fortran::Same("sign", 2)),
    ("AINT", Fortran::Same("aint", 1)),
    ("AMAX1", Fortran::Extremum("max")),
    ("AMIN1", Fortran::Extremum("min")),
    ("MOD", Fortran::Mod),
];

/// The Fortran function `name`, if it is one.
pub(crate) fn fortran(name: &str) -> Option<Fortran> {
    FUNCTIONS.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
}

/// The number of arguments of `f`: exactly `n`, or at least `n` when the flag is set.
pub(crate) fn arity(f: Fortran) -> (usize, bool) {
    match f {
        Fortran::Same(_, n) => (n, false),
        Fortran::Log10 => (1, false),
        Fortran::Extremum(_) => (2, true),
        Fortran::Mod => (2, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classification() {
        assert_eq!(classify("T"), NameKind::Time);
        assert_eq!(classify("Q"), NameKind::Position(CoordId(None)));
        assert_eq!(classify("Q7"), NameKind::Position(CoordId(Some(7))));
        assert_eq!(classify("DQ0DT"), NameKind::Velocity(CoordId(Some(0))));
        assert_eq!(classify("DQDT"), NameKind::Velocity(CoordId(None)));
        assert_eq!(classify("Q12"), NameKind::Constant);
        assert_eq!(classify("DQ1D"), NameKind::Constant);
        assert_eq!(classify("M1"), NameKind::Constant);
        assert_eq!(CoordId(Some(3)).velocity_name(), "DQ3DT");
    }

    #[test]
    fn renames_only_the_energy_letters() {
        assert_eq!(
            model_constant_name("L"),
            ("L_".into(), Some("the Lagrangian"))
        );
        assert_eq!(model_constant_name("L1"), ("L1".into(), None));
        assert_eq!(model_constant_name("G"), ("G".into(), None));
    }

    #[test]
    fn function_table() {
        assert_eq!(fortran("ALOG"), Some(Fortran::Same("log", 1)));
        assert_eq!(arity(fortran("AMAX1").unwrap()), (2, true));
        assert_eq!(fortran("LOG"), None);
    }
}
