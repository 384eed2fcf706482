//! Axis ranges and tick labels: what the data asks for, made safe for plotters (which asserts on
//! NaN ranges) and readable in a report (`0.25`, not `0.25000000000000006`).

use plotters::coord::combinators::{IntoLogRange, LogCoord};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

/// Values beyond this magnitude are left out like infinities: `hi - lo` must stay finite, and
/// plotters overflows an `i32` mapping a point far outside its range.
const LIMIT: f64 = 1e300;

/// How the labels of a linear axis are written.
#[derive(Clone, Copy, Debug, PartialEq)]
enum LabelStyle {
    /// `{:.d$}`.
    Fixed(usize),
    /// `{:.m$e}`, for axes whose numbers are very large or very small.
    Scientific(usize),
    /// Log axes: the shortest form of each decade value.
    Decade,
}

/// One resolved axis: its range, whether it is logarithmic, and its labelled tick values.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// The values plotters will label, computed the same way plotters does so that the label
    /// area can be sized before drawing.
    pub ticks: Vec<f64>,
    /// The largest number of labels asked of plotters.
    pub max_ticks: usize,
    step: f64,
    style: LabelStyle,
}

/// Whether `v` can be placed on an axis of this kind.
pub(crate) fn plottable(v: f64, log: bool) -> bool {
    v.abs() <= LIMIT && (!log || v > 0.0)
}

impl Axis {
    /// An axis covering the plottable `values` (NaN, infinities, magnitudes over 1e300 and,
    /// on a log axis, values
    /// that are not positive are left out). `pad` adds 5% at both ends, for y axes, so that
    /// curves do not run along the frame. With no plottable value the axis is 0..1 (1..10 on
    /// a log axis); a constant gets a range around it.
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
        let max_ticks = max_ticks.max(2);
        if log {
            Self::log_axis(lo, hi, max_ticks)
        } else {
            let scale = lo.abs().max(hi.abs());
            if hi - lo <= scale * 1e-12 {
                let c = 0.5 * (lo + hi);
                let half = if c == 0.0 { 1.0 } else { 0.1 * c.abs() };
                (lo, hi) = (c - half, c + half);
            } else if pad {
                let p = 0.05 * (hi - lo);
                (lo, hi) = (lo - p, hi + p);
            }
            Self::linear_axis(lo, hi, max_ticks)
        }
    }

    fn linear_axis(lo: f64, hi: f64, max_ticks: usize) -> Axis {
        let ticks = RangedCoordf64::from(lo..hi).key_points(max_ticks);
        let step = ticks
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() && step > 0.0 {
            step
        } else {
            hi - lo
        };
        let mag = ticks.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let exact = |f: &dyn Fn(f64) -> String| {
            ticks.iter().all(|&v| {
                f(v).parse::<f64>()
                    .is_ok_and(|p| (p - v).abs() <= 1e-6 * step)
            })
        };
        let style = if mag >= 1e5 || (mag > 0.0 && mag < 1e-3) {
            let m = (0..=12)
                .find(|&m| exact(&|v| format!("{v:.m$e}")))
                .unwrap_or(12);
            LabelStyle::Scientific(m)
        } else {
            let d = (0..=15)
                .find(|&d| exact(&|v| format!("{v:.d$}")))
                .unwrap_or(15);
            LabelStyle::Fixed(d)
        };
        Axis {
            lo,
            hi,
            log: false,
            ticks,
            max_ticks,
            step,
            style,
        }
    }

    /// Log axes are widened to whole decades: plotters labels only powers of ten, and a range
    /// inside one decade would get no label at all.
    fn log_axis(lo: f64, hi: f64, max_ticks: usize) -> Axis {
        let lo_e = lo.log10().floor().clamp(-300.0, 299.0);
        let mut hi_e = hi.log10().ceil().clamp(-299.0, 300.0);
        if hi_e <= lo_e {
            hi_e = lo_e + 1.0;
        }
        // A hair wider than the decades, or rounding in powf/ln can drop the end labels.
        let (lo, hi) = (
            10f64.powf(lo_e) * (1.0 - 1e-9),
            10f64.powf(hi_e) * (1.0 + 1e-9),
        );
        let ticks = LogCoord::from((lo..hi).log_scale()).key_points(max_ticks);
        Axis {
            lo,
            hi,
            log: true,
            ticks,
            max_ticks,
            step: 0.0,
            style: LabelStyle::Decade,
        }
    }

    /// The label of tick value `v`.
    pub fn label(&self, v: f64) -> String {
        match self.style {
            LabelStyle::Fixed(d) => format!("{:.d$}", self.snap(v)),
            LabelStyle::Scientific(m) => match self.snap(v) {
                0.0 => "0".to_string(),
                s => format!("{s:.m$e}"),
            },
            LabelStyle::Decade => {
                // Round away the error of powf, then print the shortest form.
                let r: f64 = format!("{v:.11e}").parse().unwrap_or(v);
                if (1e-3..1e5).contains(&r) {
                    format!("{r}")
                } else {
                    format!("{r:e}")
                }
            }
        }
    }

    /// Labels of all ticks, for sizing the label area.
    pub fn labels(&self) -> Vec<String> {
        self.ticks.iter().map(|&v| self.label(v)).collect()
    }

    /// A tick that should be zero but carries rounding error would print as `-0.0` or `1e-17`.
    fn snap(&self, v: f64) -> f64 {
        if v.abs() < 1e-9 * self.step {
            0.0
        } else {
            v
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_axis_pads_and_labels_cleanly() {
        let a = Axis::new([-1.0, 0.3, 1.0], false, true, 10);
        assert!((a.lo + 1.1).abs() < 1e-12 && (a.hi - 1.1).abs() < 1e-12);
        assert_eq!(a.labels().first().map(String::as_str), Some("-1.0"));
        assert!(a.labels().contains(&"0.0".to_string()));
        let t = Axis::new([0.0, 4.0], false, false, 10);
        assert_eq!((t.lo, t.hi), (0.0, 4.0));
        assert!(t.labels().contains(&"2.0".to_string()) || t.labels().contains(&"2".to_string()));
    }

    #[test]
    fn constant_nan_and_empty_columns_get_a_usable_range() {
        let c = Axis::new([5.0, f64::NAN, 5.0], false, true, 10);
        assert_eq!((c.lo, c.hi), (4.5, 5.5));
        let z = Axis::new([0.0, 0.0], false, true, 10);
        assert_eq!((z.lo, z.hi), (-1.0, 1.0));
        let n = Axis::new([f64::NAN, f64::INFINITY], false, true, 10);
        assert!((n.lo + 0.05).abs() < 1e-12 && (n.hi - 1.05).abs() < 1e-12);
        assert!(!n.ticks.is_empty());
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
        assert!((big.lo / 1e6 - 1.0).abs() < 1e-8 && (big.hi / 1e7 - 1.0).abs() < 1e-8);
        assert!(big.labels().contains(&"1e6".to_string()));
    }

    #[test]
    fn small_and_large_magnitudes_switch_to_scientific_labels() {
        let a = Axis::new([0.0, 2e-5], false, false, 5);
        let labels = a.labels();
        assert!(
            labels.iter().any(|l| l == "1.0e-5" || l == "1e-5"),
            "{labels:?}"
        );
        assert!(
            labels.iter().all(|l| l.contains('e') || l == "0"),
            "{labels:?}"
        );
    }
}
