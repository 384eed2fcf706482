//! Least-squares sinusoid fits and the amplitude ratio and phase of one frequency case.

/// The fewest samples accepted in the fitted window: with fewer, a print interval too coarse
/// for the period would alias and the fit would look plausible and be wrong.
pub const MIN_SAMPLES: usize = 8;

/// Why a frequency case has no amplitude ratio and phase.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    /// ω is zero, negative or not finite.
    #[error("the frequency must be positive and finite, but ω = {0} rad/s")]
    BadOmega(f64),
    /// The run is shorter than the periods asked for.
    #[error("less than {periods} full period(s) was simulated: the run covers {span} s and one period is {period} s; make `stop` at least {needed} (no fit is made)")]
    ShortRun {
        /// Periods asked for.
        periods: usize,
        /// Simulated time span.
        span: f64,
        /// One period, 2π/ω.
        period: f64,
        /// The smallest stop time that would do.
        needed: f64,
    },
    /// Too few print times fall in the fitted window.
    #[error("only {got} printed samples fall in the last {periods} period(s) (at least {MIN_SAMPLES} are needed): make `print` at most {max_print} s")]
    TooFewSamples {
        /// Samples in the window.
        got: usize,
        /// Periods fitted.
        periods: usize,
        /// A print interval that would give enough samples.
        max_print: f64,
    },
    /// A sample in the window is NaN or infinite.
    #[error("`{signal}` is not finite at t = {t}")]
    NotFinite {
        /// `response` or `input`.
        signal: &'static str,
        /// The time of the sample.
        t: f64,
    },
    /// The input has no sinusoidal part at ω, so no ratio can be formed.
    #[error("the input has no component at ω = {omega} rad/s (fitted amplitude {amplitude})")]
    NoInput {
        /// ω, rad/s.
        omega: f64,
        /// The input's fitted amplitude.
        amplitude: f64,
    },
}

/// `y ≈ A sin ω(t − t_a) + B cos ω(t − t_a) + C` fitted by least squares over a window
/// starting at `t_a`; equivalently `y ≈ R sin(ω(t − t_a) + φ) + C`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineFit {
    /// `A`, the coefficient of the sine.
    pub sin: f64,
    /// `B`, the coefficient of the cosine.
    pub cos: f64,
    /// `C`, the mean.
    pub offset: f64,
    /// Start of the window, `t_a` (the phase reference).
    pub t_start: f64,
    /// Root mean square of the residual: large when the signal is not a sinusoid at ω (a
    /// transient not yet decayed, harmonics of a nonlinearity).
    pub rms_residual: f64,
    /// Number of samples fitted.
    pub samples: usize,
}

impl SineFit {
    /// `R = √(A² + B²)`.
    pub fn amplitude(&self) -> f64 {
        self.sin.hypot(self.cos)
    }

    /// `φ` in radians, with `y = R sin(ω(t − t_a) + φ) + C`.
    pub fn phase(&self) -> f64 {
        self.cos.atan2(self.sin)
    }
}

/// The window of the last `periods` whole periods `2π/ω` that end at `t_end` and start no
/// earlier than `t_start`.
pub fn last_periods(
    t_start: f64,
    t_end: f64,
    omega: f64,
    periods: usize,
) -> Result<(f64, f64), FitError> {
    if !(omega.is_finite() && omega > 0.0) {
        return Err(FitError::BadOmega(omega));
    }
    let period = std::f64::consts::TAU / omega;
    let span = period * periods.max(1) as f64;
    let slack = 1e-9 * period;
    if t_end - t_start + slack < span {
        return Err(FitError::ShortRun {
            periods: periods.max(1),
            span: t_end - t_start,
            period,
            needed: t_start + span,
        });
    }
    Ok((t_end - span, t_end))
}

/// Fit a sinusoid at `omega` to the samples `(t[i], y[i])` with `t` in `window` (both ends
/// included, to within 1e-9 of a period).
pub fn fit_sine(
    t: &[f64],
    y: &[f64],
    omega: f64,
    window: (f64, f64),
    signal: &'static str,
) -> Result<SineFit, FitError> {
    let slack = 1e-9 * std::f64::consts::TAU / omega;
    let (ta, tb) = window;
    let inside: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(&ti, _)| ti >= ta - slack && ti <= tb + slack)
        .map(|(&ti, &yi)| (ti, yi))
        .collect();
    let periods = ((tb - ta) * omega / std::f64::consts::TAU).round().max(1.0) as usize;
    if inside.len() < MIN_SAMPLES {
        return Err(FitError::TooFewSamples {
            got: inside.len(),
            periods,
            max_print: (tb - ta) / MIN_SAMPLES as f64,
        });
    }
    if let Some(&(t, _)) = inside.iter().find(|(_, v)| !v.is_finite()) {
        return Err(FitError::NotFinite { signal, t });
    }
    let rows: Vec<[f64; 3]> = inside
        .iter()
        .map(|&(ti, _)| {
            let (s, c) = (omega * (ti - ta)).sin_cos();
            [s, c, 1.0]
        })
        .collect();
    let ys: Vec<f64> = inside.iter().map(|&(_, v)| v).collect();
    let x = least_squares(&rows, &ys);
    let ss: f64 = rows
        .iter()
        .zip(&ys)
        .map(|(r, &v)| {
            let e = v - (x[0] * r[0] + x[1] * r[1] + x[2] * r[2]);
            e * e
        })
        .sum();
    Ok(SineFit {
        sin: x[0],
        cos: x[1],
        offset: x[2],
        t_start: ta,
        rms_residual: (ss / ys.len() as f64).sqrt(),
        samples: ys.len(),
    })
}

/// Least squares for three unknowns by modified Gram–Schmidt QR: the normal equations would
/// square the condition number, and with the window of whole periods the columns are nearly
/// orthogonal anyway, so QR costs nothing extra.
fn least_squares(rows: &[[f64; 3]], y: &[f64]) -> [f64; 3] {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut q: Vec<Vec<f64>> = (0..3)
        .map(|j| rows.iter().map(|r| r[j]).collect())
        .collect();
    // Column j of R: rc[j][i] = R[i][j].
    let mut rc = [[0.0f64; 3]; 3];
    for (j, col) in rc.iter_mut().enumerate() {
        let (done, rest) = q.split_at_mut(j);
        let qj = &mut rest[0];
        for (i, qi) in done.iter().enumerate() {
            let d = dot(qi, qj);
            col[i] = d;
            qj.iter_mut().zip(qi).for_each(|(a, b)| *a -= d * b);
        }
        let norm = dot(qj, qj).sqrt();
        col[j] = norm;
        if norm > 0.0 {
            qj.iter_mut().for_each(|a| *a /= norm);
        }
    }
    let qty: Vec<f64> = q.iter().map(|qj| dot(qj, y)).collect();
    let mut x = [0.0; 3];
    for j in (0..3).rev() {
        let s = qty[j] - ((j + 1)..3).map(|i| rc[i][j] * x[i]).sum::<f64>();
        // A zero column (a window where sin ωt vanishes at every sample) leaves its
        // coefficient at zero rather than dividing by zero.
        x[j] = if rc[j][j] > 0.0 { s / rc[j][j] } else { 0.0 };
    }
    x
}

/// One point of a frequency response: the response's amplitude ratio and phase against the
/// input at ω.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrequencyPoint {
    /// ω, rad/s.
    pub omega: f64,
    /// Amplitude of the response over amplitude of the input.
    pub amplitude_ratio: f64,
    /// Phase of the response relative to the input, degrees, in (−180, 180]: negative when
    /// the response lags.
    pub phase_deg: f64,
    /// The response's fit.
    pub response: SineFit,
    /// The input's fit.
    pub input: SineFit,
}

impl FrequencyPoint {
    /// ω/2π, Hz.
    pub fn freq_hz(&self) -> f64 {
        self.omega / std::f64::consts::TAU
    }

    /// `20·log10(amplitude ratio)`.
    pub fn magnitude_db(&self) -> f64 {
        20.0 * self.amplitude_ratio.log10()
    }
}

/// Wrap an angle in degrees into (−180, 180].
pub fn wrap_degrees(d: f64) -> f64 {
    let r = d.rem_euclid(360.0);
    if r > 180.0 {
        r - 360.0
    } else {
        r
    }
}

/// Fit response `y` and input `u`, sampled at `t`, over the last `periods` whole periods of
/// the run (which starts at `t[0]` and ends at its last sample).
pub fn frequency_point(
    t: &[f64],
    y: &[f64],
    u: &[f64],
    omega: f64,
    periods: usize,
) -> Result<FrequencyPoint, FitError> {
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        return Err(FitError::TooFewSamples {
            got: 0,
            periods,
            max_print: f64::NAN,
        });
    };
    let window = last_periods(t0, t1, omega, periods)?;
    let fy = fit_sine(t, y, omega, window, "response")?;
    let fu = fit_sine(t, u, omega, window, "input")?;
    let au = fu.amplitude();
    let scale = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if au == 0.0 || au <= 1e-12 * scale {
        return Err(FitError::NoInput {
            omega,
            amplitude: au,
        });
    }
    Ok(FrequencyPoint {
        omega,
        amplitude_ratio: fy.amplitude() / au,
        phase_deg: wrap_degrees((fy.phase() - fu.phase()).to_degrees()),
        response: fy,
        input: fu,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_sinusoid_on_a_grid_that_is_not_whole_periods() {
        let w = 2.7;
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.0123).collect();
        let y: Vec<f64> = t.iter().map(|&t| 0.7 * (w * t - 0.4).sin() + 1.5).collect();
        let u: Vec<f64> = t.iter().map(|&t| 2.0 * (w * t).sin()).collect();
        let p = frequency_point(&t, &y, &u, w, 1).unwrap();
        assert!((p.amplitude_ratio - 0.35).abs() < 1e-12, "{p:?}");
        assert!(
            (p.phase_deg - (-0.4f64).to_degrees()).abs() < 1e-10,
            "{p:?}"
        );
        assert!((p.response.offset - 1.5).abs() < 1e-12);
        assert!(p.response.rms_residual < 1e-12);
        assert_eq!(
            p.response.samples,
            (0..=1000)
                .filter(|&i| i as f64 * 0.0123 >= 12.3 - std::f64::consts::TAU / w - 1e-9)
                .count()
        );
    }

    #[test]
    fn phase_is_wrapped_into_the_half_open_interval() {
        assert_eq!(wrap_degrees(180.0), 180.0);
        assert_eq!(wrap_degrees(-180.0), 180.0);
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-350.0), 10.0);
        assert_eq!(wrap_degrees(0.0), 0.0);
        // A lag of 200 degrees reads as a lead of 160.
        let w = 1.0;
        let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.05).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| (w * t - 200f64.to_radians()).sin())
            .collect();
        let u: Vec<f64> = t.iter().map(|&t| (w * t).sin()).collect();
        let p = frequency_point(&t, &y, &u, w, 2).unwrap();
        assert!((p.phase_deg - 160.0).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn short_runs_and_coarse_printing_are_refused() {
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let y = vec![0.0; t.len()];
        let e = frequency_point(&t, &y, &y, 1.0, 1).unwrap_err();
        assert!(
            matches!(e, FitError::ShortRun { periods: 1, span, period, .. }
                if span == 1.0 && (period - std::f64::consts::TAU).abs() < 1e-15),
            "{e:?}"
        );
        let t: Vec<f64> = (0..=10).map(|i| i as f64 * 2.0).collect();
        let y = vec![0.0; t.len()];
        let e = frequency_point(&t, &y, &y, 1.0, 1).unwrap_err();
        assert!(matches!(e, FitError::TooFewSamples { got: 4, .. }), "{e:?}");
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let zero = vec![1.0; t.len()];
        let e = frequency_point(&t, &y, &zero, 1.0, 1).unwrap_err();
        assert!(matches!(e, FitError::NoInput { .. }), "{e:?}");
        assert_eq!(
            frequency_point(&t, &y, &y, 0.0, 1).unwrap_err(),
            FitError::BadOmega(0.0)
        );
    }
}
