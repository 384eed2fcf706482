//! The one explicit Runge–Kutta engine: takes a step of any tableau and forms its error.

use crate::error::IntegrationError;
use crate::system::OdeSystem;
use crate::tableau::{ErrorEstimate, Tableau};

/// Evaluates f and rejects non-finite derivatives, so no NaN ever enters a stage.
pub(crate) fn eval_rhs(
    sys: &mut dyn OdeSystem,
    evals: &mut u64,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
) -> Result<(), IntegrationError> {
    *evals += 1;
    sys.rhs(t, y, dy)
        .map_err(|e| IntegrationError::system(t, y, e))?;
    if let Some(index) = dy.iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::NonFinite {
            t,
            y: y.to_vec(),
            index,
        });
    }
    Ok(())
}

/// Stage storage for one tableau and dimension, allocated once per run.
pub(crate) struct RkEngine {
    pub tab: &'static Tableau,
    n: usize,
    /// Stage derivatives k_i = f(t + c_i h, Y_i), stage-major.
    k: Vec<f64>,
    ytmp: Vec<f64>,
    /// Solution at t + h after `step`.
    pub y_new: Vec<f64>,
    /// Local error estimate (already multiplied by h).
    pub err: Vec<f64>,
    /// DOP853's second (3rd-order) estimate.
    pub err3: Vec<f64>,
    /// Right-hand-side evaluation count.
    pub evals: u64,
    /// DOP853's dense output (extra stages, computed on demand).
    hi_dense: Option<Box<crate::dop853::Dop853Dense>>,
}

impl RkEngine {
    pub fn new(tab: &'static Tableau, n: usize) -> Self {
        Self {
            tab,
            n,
            k: vec![0.0; tab.stages() * n],
            ytmp: vec![0.0; n],
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            err3: vec![0.0; n],
            evals: 0,
            hi_dense: matches!(tab.error, ErrorEstimate::Dop853 { .. })
                .then(|| Box::new(crate::dop853::Dop853Dense::new(n))),
        }
    }

    /// f(t, y) at the start of the step.
    pub fn k1(&self) -> &[f64] {
        &self.k[..self.n]
    }

    /// Stage derivative k_i of the last step (read by the stiffness test).
    pub fn stage(&self, i: usize) -> &[f64] {
        &self.k[i * self.n..(i + 1) * self.n]
    }

    /// The last stage; for an FSAL tableau this is f(t + h, y_new).
    pub fn k_last(&self) -> &[f64] {
        &self.k[(self.tab.stages() - 1) * self.n..]
    }

    /// Evaluates the first stage f(t, y).
    pub fn eval_k1(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        let n = self.n;
        eval_rhs(sys, &mut self.evals, t, y, &mut self.k[..n])
    }

    /// Takes one step of size h from (t, y); the first stage must already hold f(t, y).
    /// Fills `y_new` and, when the tableau has one, the error estimate.
    pub fn step(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<(), IntegrationError> {
        let n = self.n;
        let tab = self.tab;
        if let Some(d) = self.hi_dense.as_mut() {
            d.invalidate();
        }
        for i in 1..tab.stages() {
            let (done, rest) = self.k.split_at_mut(i * n);
            self.ytmp.copy_from_slice(y);
            for (j, &a) in tab.a[i].iter().enumerate() {
                if a != 0.0 {
                    let kj = &done[j * n..(j + 1) * n];
                    for (yt, &kv) in self.ytmp.iter_mut().zip(kj) {
                        *yt += h * a * kv;
                    }
                }
            }
            eval_rhs(
                sys,
                &mut self.evals,
                t + tab.c[i] * h,
                &self.ytmp,
                &mut rest[..n],
            )?;
        }
        combine(&self.k, n, tab.b, h, y, &mut self.y_new);
        if let Some(index) = self.y_new.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFinite {
                t: t + h,
                y: self.y_new.clone(),
                index,
            });
        }
        match tab.error {
            ErrorEstimate::None => {}
            ErrorEstimate::Weights(e) => weighted(&self.k, n, e, h, &mut self.err),
            ErrorEstimate::Embedded(bh) => {
                weighted(&self.k, n, tab.b, h, &mut self.err);
                weighted(&self.k, n, bh, h, &mut self.ytmp);
                for (e, &lo) in self.err.iter_mut().zip(&self.ytmp) {
                    *e -= lo;
                }
            }
            ErrorEstimate::Dop853 { e5, b3 } => {
                weighted(&self.k, n, e5, h, &mut self.err);
                weighted(&self.k, n, tab.b, h, &mut self.err3);
                weighted(&self.k, n, b3, h, &mut self.ytmp);
                for (e, &lo) in self.err3.iter_mut().zip(&self.ytmp) {
                    *e -= lo;
                }
            }
        }
        Ok(())
    }
}

/// out = y + h Σ w_j k_j.
fn combine(k: &[f64], n: usize, w: &[f64], h: f64, y: &[f64], out: &mut [f64]) {
    out.copy_from_slice(y);
    for (j, &wj) in w.iter().enumerate() {
        if wj != 0.0 {
            for (o, &kv) in out.iter_mut().zip(&k[j * n..(j + 1) * n]) {
                *o += h * wj * kv;
            }
        }
    }
}

/// out = h Σ w_j k_j.
fn weighted(k: &[f64], n: usize, w: &[f64], h: f64, out: &mut [f64]) {
    out.fill(0.0);
    for (j, &wj) in w.iter().enumerate() {
        if wj != 0.0 {
            for (o, &kv) in out.iter_mut().zip(&k[j * n..(j + 1) * n]) {
                *o += h * wj * kv;
            }
        }
    }
}

/// The cubic Hermite interpolant of one step, from both end values and slopes.
pub(crate) struct Hermite {
    pub t0: f64,
    pub h: f64,
    pub y0: Vec<f64>,
    pub f0: Vec<f64>,
    pub y1: Vec<f64>,
    pub f1: Vec<f64>,
}

impl Hermite {
    pub fn new(n: usize) -> Self {
        Self {
            t0: 0.0,
            h: 0.0,
            y0: vec![0.0; n],
            f0: vec![0.0; n],
            y1: vec![0.0; n],
            f1: vec![0.0; n],
        }
    }

    /// The interpolated state at time t.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let s = (t - self.t0) / self.h;
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        let ends = self
            .y0
            .iter()
            .zip(&self.f0)
            .zip(self.y1.iter().zip(&self.f1));
        for (o, ((y0, f0), (y1, f1))) in out.iter_mut().zip(ends) {
            *o = h00 * y0 + h10 * self.h * f0 + h01 * y1 + h11 * self.h * f1;
        }
    }
}

impl RkEngine {
    /// Whether the tableau has a continuous extension (`dense`): Dormand–Prince 5(4)'s,
    /// free, or DOP853's, which [`prepare_dense`](Self::prepare_dense) computes.
    pub fn has_dense(&self) -> bool {
        (self.tab.dense.is_some() && self.tab.fsal) || self.hi_dense.is_some()
    }

    /// Makes the continuous extension of the last step `(t0, y0, h)` available: DOP853's
    /// four extra stages (once per step); nothing for Dormand–Prince 5(4).
    pub fn prepare_dense(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        h: f64,
    ) -> Result<(), IntegrationError> {
        let Some(d) = self.hi_dense.as_mut() else {
            return Ok(());
        };
        if d.is_ready(t0, h) {
            return Ok(());
        }
        d.prepare(sys, &mut self.evals, &self.k, (t0, y0, h), &self.y_new)
    }

    /// After an accepted step whose DOP853 extension was prepared: its 13th stage,
    /// f(t0 + h, y_new), becomes the next first stage; true when it did.
    pub fn reuse_end_derivative(&mut self, t0: f64, h: f64) -> bool {
        let n = self.n;
        match &self.hi_dense {
            Some(d) if d.is_ready(t0, h) => {
                self.k[..n].copy_from_slice(d.end_derivative());
                true
            }
            _ => false,
        }
    }

    /// The continuous extension of the last step (t0, y0) → (t0 + h, `y_new`) at
    /// t0 + θh: DOP853's of order 7 (after `prepare_dense`), else Dormand–Prince's in
    /// Shampine's form: y0 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5))) with
    /// r2 = y1 − y0, r3 = h k1 − r2, r4 = r2 − h k_last − r3 and r5 = h Σ d_j k_j.
    /// Needs the stages of that step (call before `fsal_advance`) and `has_dense`.
    pub fn dense(&self, y0: &[f64], h: f64, theta: f64, out: &mut [f64]) {
        if let Some(d) = &self.hi_dense {
            d.eval(self.k1(), y0, &self.y_new, h, theta, out);
            return;
        }
        let Some(d) = self.tab.dense else {
            return;
        };
        let n = self.n;
        let last = self.tab.stages() - 1;
        let t1 = 1.0 - theta;
        for i in 0..n {
            let r2 = self.y_new[i] - y0[i];
            let r3 = h * self.k[i] - r2;
            let r4 = r2 - h * self.k[last * n + i] - r3;
            let mut r5 = 0.0;
            for (j, &dj) in d.iter().enumerate() {
                if dj != 0.0 {
                    r5 += dj * self.k[j * n + i];
                }
            }
            out[i] = y0[i] + theta * (r2 + t1 * (r3 + theta * (r4 + t1 * h * r5)));
        }
    }

    /// For an FSAL tableau after an accepted step: the last stage becomes the next first one.
    pub fn fsal_advance(&mut self) {
        let n = self.n;
        let last = (self.tab.stages() - 1) * n;
        self.k.copy_within(last..last + n, 0);
    }
}
