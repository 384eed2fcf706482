//! Axis ranges and tick labels: what the data asks for, made safe for plotters (which asserts on
//! NaN ranges) and readable in a report: at least three labelled ticks, each label different
//! from its neighbours (`0.25`, not `0.25000000000000006`), and an offset or a power-of-ten
//! factor written once beside the axis when the labels would otherwise be long
//! (`×10⁻³`, `+26.6`).

/// Values beyond this magnitude are left out like infinities: `hi - lo` must stay finite, and
/// plotters overflows an `i32` mapping a point far outside its range.
const LIMIT: f64 = 1e300;

/// The fewest labelled ticks an axis gets, whatever its length.
pub(crate) const MIN_TICKS: usize = 3;

/// Labels with more significant digits than this get an offset.
const MAX_DIGITS: i32 = 5;

/// One resolved axis: its range, whether it is logarithmic, and its labelled tick values.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// The labelled values, in increasing order, all inside `lo..=hi`.
    pub ticks: Vec<f64>,
    /// Unlabelled grid values between the ticks.
    pub minor: Vec<f64>,
    /// A label is `(v - offset) / 10^exp`, written with `decimals` decimals.
    offset: f64,
    exp: i32,
    decimals: usize,
}

/// Whether `v` can be placed on an axis of this kind.
pub(crate) fn plottable(v: f64, log: bool) -> bool {
    v.abs() <= LIMIT && (!log || v > 0.0)
}

impl Axis {
    /// An axis covering the plottable `values` (NaN, infinities, magnitudes over 1e300 and,
    /// on a log axis, values that are not positive are left out). `pad` adds 5% at both ends,
    /// for y axes, so that curves do not run along the frame. With no plottable value the axis
    /// is 0..1 (1..100 on a log axis); a constant gets a range around it. `max_ticks` is the
    /// number of labels that fit; the axis gets at least [`MIN_TICKS`] even so.
    pub fn new(
        values: impl IntoIterator<Item = f64>,
        log: bool,
        pad: bool,
        max_ticks: usize,
    ) -> Axis {
        let (mut lo, mut hi) = values
            .into_iter()
            .filter(|&v| plottable(v, log))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        if lo > hi {
            (lo, hi) = if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        let max_ticks = max_ticks.max(MIN_TICKS);
        if log {
            return Self::log_axis(lo, hi);
        }
        let scale = lo.abs().max(hi.abs());
        if hi - lo <= scale * 1e-12 || hi - lo < 1e-280 {
            // (Ranges near the subnormals have no round step: they are drawn as constants.)
            let c = 0.5 * (lo + hi);
            let half = if c.abs() < 1e-280 { 1.0 } else { 0.1 * c.abs() };
            (lo, hi) = (c - half, c + half);
        } else if pad {
            let p = 0.05 * (hi - lo);
            (lo, hi) = (lo - p, hi + p);
        }
        Self::linear_axis(lo, hi, max_ticks)
    }

    fn linear_axis(lo: f64, hi: f64, max_ticks: usize) -> Axis {
        let mut step = nice_step(lo, hi, max_ticks);
        if !(step > 0.0 && (hi - lo) / step < 1e4) {
            step = (hi - lo) / 2.0;
        }
        let (first, last) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
        let ticks: Vec<f64> = (first..=last).map(|k| k as f64 * step).collect();
        let half = step / 2.0;
        let minor = ((lo / half).ceil() as i64..=(hi / half).floor() as i64)
            .filter(|k| k % 2 != 0)
            .map(|k| k as f64 * half)
            .collect();
        let step_e = step.log10().floor() as i32;
        let mag = lo.abs().max(hi.abs());
        let mag_e = mag.log10().floor() as i32;
        // Long labels (1000.001, 1000.002) get an offset, a round number near the data, so
        // that only the digits that change are written.
        let offset = if mag_e - step_e + 1 > MAX_DIGITS {
            let unit = 10f64.powi(step_e + 2);
            ((lo + hi) / 2.0 / unit).round() * unit
        } else {
            0.0
        };
        let rest = ticks
            .iter()
            .fold(0.0_f64, |m, &v| m.max((v - offset).abs()));
        let rest_e = if rest > 0.0 {
            rest.log10().floor() as i32
        } else {
            0
        };
        // Very large or small numbers: a factor 10^(3k), written once beside the axis.
        let exp = if !(-2..5).contains(&rest_e) {
            rest_e.div_euclid(3) * 3
        } else {
            0
        };
        let decimals = (exp - step_e).max(0) as usize;
        Axis {
            lo,
            hi,
            log: false,
            ticks,
            minor,
            offset,
            exp,
            decimals,
        }
    }

    /// Log axes are widened to whole decades, at least two of them: every power of ten is
    /// labelled, and the axis needs three labels.
    fn log_axis(lo: f64, hi: f64) -> Axis {
        let mut lo_e = lo.log10().floor().clamp(-300.0, 298.0);
        let mut hi_e = hi.log10().ceil().clamp(-298.0, 300.0);
        while hi_e - lo_e < 2.0 {
            // Widen on the side where the data comes nearer the end of its decade.
            if hi.log10() - (hi_e - 1.0) > lo_e + 1.0 - lo.log10() {
                hi_e += 1.0;
            } else {
                lo_e -= 1.0;
            }
        }
        let ticks: Vec<f64> = (lo_e as i32..=hi_e as i32).map(|e| 10f64.powi(e)).collect();
        let minor = (lo_e as i32..hi_e as i32)
            .flat_map(|e| (2..=9).map(move |k| f64::from(k) * 10f64.powi(e)))
            .collect();
        // A hair wider than the decades, or rounding in powf/ln can drop the end labels.
        let (lo, hi) = (
            10f64.powf(lo_e) * (1.0 - 1e-9),
            10f64.powf(hi_e) * (1.0 + 1e-9),
        );
        Axis {
            lo,
            hi,
            log: true,
            ticks,
            minor,
            offset: 0.0,
            exp: 0,
            decimals: 0,
        }
    }

    /// The label of tick value `v`.
    pub fn label(&self, v: f64) -> String {
        if self.log {
            let r: f64 = format!("{v:.11e}").parse().unwrap_or(v);
            return if (1e-3..1e5).contains(&r) {
                format!("{r}")
            } else {
                format!("1e{}", r.log10().round())
            };
        }
        let scaled = (v - self.offset) / 10f64.powi(self.exp);
        let d = self.decimals;
        let text = format!("{scaled:.d$}");
        // A tick that should be zero but carries rounding error would print as `-0.0`.
        match text.strip_prefix('-') {
            Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
            _ => text,
        }
    }

    /// Labels of all ticks.
    pub fn labels(&self) -> Vec<String> {
        self.ticks.iter().map(|&v| self.label(v)).collect()
    }

    /// What is written once beside the axis: the factor and the offset of its labels
    /// (`×10⁻³`, `+1000`, `×10⁻³ +26.6`); empty when the labels are the values.
    pub fn note(&self) -> String {
        let mut note = String::new();
        if self.exp != 0 {
            note.push_str(&format!("×10{}", superscript(self.exp)));
        }
        if self.offset != 0.0 {
            if !note.is_empty() {
                note.push(' ');
            }
            let sign = if self.offset > 0.0 { "+" } else { "−" };
            note.push_str(&format!("{sign}{}", shortest(self.offset.abs())));
        }
        note
    }
}

/// The step 1, 2 or 5 times a power of ten that gives the most ticks in `lo..=hi` not over
/// `max_ticks`, but never fewer than [`MIN_TICKS`].
fn nice_step(lo: f64, hi: f64, max_ticks: usize) -> f64 {
    let count = |s: f64| ((hi / s).floor() - (lo / s).ceil()) as i64 + 1;
    let top = (hi - lo).log10().floor() as i32 + 1;
    let mut steps = Vec::new();
    for e in (top - 3..=top).rev() {
        for m in [5.0, 2.0, 1.0] {
            steps.push(m * 10f64.powi(e));
        }
    }
    // From the largest step down: the last step that still fits, or the first with enough.
    let mut best = steps[0];
    for &s in &steps {
        let n = count(s);
        if n as usize > max_ticks && count(best) as usize >= MIN_TICKS {
            break;
        }
        best = s;
        if n as usize >= max_ticks {
            break;
        }
    }
    best
}

/// `v` with the fewest digits that read back as it (to 12 significant digits).
fn shortest(v: f64) -> String {
    let r: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    if r != 0.0 && !(1e-4..1e9).contains(&r.abs()) {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

/// `-3` as `⁻³`.
fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distinct(a: &Axis) -> bool {
        let l = a.labels();
        l.windows(2).all(|w| w[0] != w[1])
    }

    #[test]
    fn linear_axis_pads_and_labels_cleanly() {
        let a = Axis::new([-1.0, 0.3, 1.0], false, true, 10);
        assert!((a.lo + 1.1).abs() < 1e-12 && (a.hi - 1.1).abs() < 1e-12);
        assert!(a.labels().contains(&"0.0".to_string()), "{:?}", a.labels());
        assert!(a.labels().contains(&"-1.0".to_string()), "{:?}", a.labels());
        let t = Axis::new([0.0, 4.0], false, false, 10);
        assert_eq!((t.lo, t.hi), (0.0, 4.0));
        assert!(t.labels().contains(&"2.0".to_string()), "{:?}", t.labels());
        assert_eq!(t.note(), "");
    }

    #[test]
    fn every_axis_has_three_distinct_labels() {
        for (lo, hi) in [
            (-1e-3, 1.2e-3),
            (0.0, 1.0),
            (999.999, 1000.003),
            (-26.60001, -26.59999),
            (0.0, 3e7),
            (-5.0, 1e-9),
        ] {
            for max in [2, 3, 5, 10] {
                let a = Axis::new([lo, hi], false, true, max);
                assert!(
                    a.ticks.len() >= MIN_TICKS,
                    "{lo}..{hi} ({max}): {:?}",
                    a.ticks
                );
                assert!(distinct(&a), "{lo}..{hi} ({max}): {:?}", a.labels());
                assert!(a.ticks.iter().all(|t| (a.lo..=a.hi).contains(t)));
            }
        }
    }

    #[test]
    fn tiny_ranges_get_an_offset_and_small_numbers_a_factor() {
        let a = Axis::new([-26.60001, -26.59999], false, false, 5);
        assert_eq!(a.note(), "×10⁻⁶ −26.6");
        assert!(a.labels().iter().all(|l| l.len() <= 8), "{:?}", a.labels());
        let b = Axis::new([0.0, 2e-5], false, false, 5);
        assert_eq!(b.note(), "×10⁻⁶");
        assert!(b.labels().contains(&"10".to_string()), "{:?}", b.labels());
    }

    #[test]
    fn constant_nan_and_empty_columns_get_a_usable_range() {
        let c = Axis::new([5.0, f64::NAN, 5.0], false, true, 10);
        assert_eq!((c.lo, c.hi), (4.5, 5.5));
        let z = Axis::new([0.0, 0.0], false, true, 10);
        assert_eq!((z.lo, z.hi), (-1.0, 1.0));
        let n = Axis::new([f64::NAN, f64::INFINITY], false, true, 10);
        assert!((n.lo + 0.05).abs() < 1e-12 && (n.hi - 1.05).abs() < 1e-12);
        assert!(n.ticks.len() >= 3);
        let huge = Axis::new([-1e300, 1e300, f64::MAX], false, true, 10);
        assert!((huge.hi - huge.lo).is_finite());
        assert!(!plottable(-f64::MAX, false) && plottable(-1e300, false));
    }

    #[test]
    fn log_axis_covers_whole_decades_and_skips_non_positive_values() {
        let a = Axis::new([0.0, -3.0, 0.02, 350.0], true, true, 10);
        assert!((a.lo - 0.01).abs() < 1e-10 && (a.hi - 1000.0).abs() < 1e-5);
        let labels = a.labels();
        assert!(labels.contains(&"0.01".to_string()), "{labels:?}");
        assert!(labels.contains(&"1000".to_string()), "{labels:?}");
        let big = Axis::new([1e6, 2e6], true, false, 10);
        assert!(big.ticks.len() >= 3);
        assert!(
            big.labels().contains(&"1e6".to_string()),
            "{:?}",
            big.labels()
        );
    }
}
