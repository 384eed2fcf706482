//! RODAS4, the stiff method: a 6-stage Rosenbrock method of order 4(3), L-stable and stiffly
//! accurate, with its order-3 dense output.
//!
//! A Rosenbrock step needs no Newton iteration: each stage solves one linear system with the
//! same matrix (1/(hγ))·I − J, so a step costs one Jacobian, one LU factorization and six
//! right-hand sides, and the factorization is reused by every stage and by every retake of
//! the step from the same point with the same size.

#![allow(clippy::excessive_precision, clippy::unreadable_literal)]

use crate::error::IntegrationError;
use crate::rk::eval_rhs;
use crate::stage_matrix::StageMatrix;
use crate::system::{OdeSystem, SystemError};

// The coefficients of RODAS4 in Hairer and Wanner's transformed form (u_i = γ Σ γ_ij k_j),
// from "Solving Ordinary Differential Equations II", 2nd ed., Springer 1996, §IV.7, Table 7.2
// and its published code rodas.f (subroutine ROCOE, METH = 1), digit for digit.
const GAMMA: f64 = 0.25;
/// Nodes c_i (c5 = c6 = 1: the last two stages sit at t + h).
const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// Weights γ_i of the h·∂f/∂t term of each stage (rodas.f's D1..D4; D5 = D6 = 0).
const D: [f64; 6] = [
    0.2500000000000000e+00,
    -0.1043000000000000e+00,
    0.1035000000000000e+00,
    -0.3620000000000023e-01,
    0.0,
    0.0,
];
const A51: f64 = 0.1221224509226641e+01;
const A52: f64 = 0.6019134481288629e+01;
const A53: f64 = 0.1253708332932087e+02;
const A54: f64 = -0.6878860361058950e+00;
/// Stage arguments Y_i = y + Σ_j a_ij u_j; row 6 is row 5 plus u5 (stiff accuracy).
const A: [&[f64]; 6] = [
    &[],
    &[0.1544000000000000e+01],
    &[0.9466785280815826e+00, 0.2557011698983284e+00],
    &[
        0.3314825187068521e+01,
        0.2896124015972201e+01,
        0.9986419139977817e+00,
    ],
    &[A51, A52, A53, A54],
    &[A51, A52, A53, A54, 1.0],
];
/// Coupling of earlier increments into a stage's right-hand side, divided by h.
const CC: [&[f64]; 6] = [
    &[],
    &[-0.5668800000000000e+01],
    &[-0.2430093356833875e+01, -0.2063599157091915e+00],
    &[
        -0.1073529058151375e+00,
        -0.9594562251023355e+01,
        -0.2047028614809616e+02,
    ],
    &[
        0.7496443313967647e+01,
        -0.1024680431464352e+02,
        -0.3399990352819905e+02,
        0.1170890893206160e+02,
    ],
    &[
        0.8083246795921522e+01,
        -0.7981132988064893e+01,
        -0.3152159432874371e+02,
        0.1631930543123136e+02,
        -0.6058818238834054e+01,
    ],
];
/// Dense output: y(t0 + s·h) = (1 − s)·y0 + s·(y1 + (1 − s)·(Σ D2_j u_j + s·Σ D3_j u_j)).
const DENSE2: [f64; 5] = [
    0.1012623508344586e+02,
    -0.7487995877610167e+01,
    -0.3480091861555747e+02,
    -0.7992771707568823e+01,
    0.1025137723295662e+01,
];
const DENSE3: [f64; 5] = [
    -0.6762803392801253e+00,
    0.6087714651680015e+01,
    0.1643084320892478e+02,
    0.2476722511418386e+02,
    -0.6594389125716872e+01,
];
const STAGES: usize = 6;

/// Order of the embedded (error) solution; the controller's exponent is 1/(q + 1).
pub(crate) const RODAS_ERROR_ORDER: u32 = 3;

/// Stage storage and the start-point data (f, J, ∂f/∂t) of RODAS4 for one dimension.
pub(crate) struct Rodas {
    n: usize,
    /// f(t, y) at the start of the step.
    f0: Vec<f64>,
    /// Row-major ∂f/∂y at the start of the step.
    jac: Vec<f64>,
    /// ∂f/∂t at the start of the step.
    dfdt: Vec<f64>,
    mat: StageMatrix,
    /// Stage increments u_1..u_6, stage-major.
    u: Vec<f64>,
    ytmp: Vec<f64>,
    ftmp: Vec<f64>,
    /// Solution at t + h after `step`.
    pub y_new: Vec<f64>,
    /// Local error estimate u_6 (the difference of the order-4 and order-3 solutions).
    pub err: Vec<f64>,
    /// Right-hand-side evaluations, including those of difference quotients.
    pub evals: u64,
    /// Jacobian evaluations (exact or by differences).
    pub jacobian_evals: u64,
    /// Whether any Jacobian was formed by forward differences.
    pub jacobian_fd: bool,
    /// Whether any ∂f/∂t was formed by a forward difference.
    pub time_derivative_fd: bool,
    /// Whether the last step found its iteration matrix singular (and so did not move).
    pub singular: bool,
    t0: f64,
    h: f64,
}

impl Rodas {
    /// Buffers for a system of dimension n.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            f0: vec![0.0; n],
            jac: vec![0.0; n * n],
            dfdt: vec![0.0; n],
            mat: StageMatrix::new(n),
            u: vec![0.0; STAGES * n],
            ytmp: vec![0.0; n],
            ftmp: vec![0.0; n],
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            evals: 0,
            jacobian_evals: 0,
            jacobian_fd: false,
            time_derivative_fd: false,
            singular: false,
            t0: 0.0,
            h: 0.0,
        }
    }

    /// f(t, y) of the start point, valid after `prepare`.
    pub fn f0(&self) -> &[f64] {
        &self.f0
    }

    /// LU factorizations made so far.
    pub fn factorizations(&self) -> u64 {
        self.mat.factorizations
    }

    /// Evaluates f, the Jacobian and ∂f/∂t at the start point (t, y) of the next steps.
    /// The model's own derivatives are used when it has them; otherwise forward differences
    /// with Hairer's increments √(ε·max(1e-5, |v|)).
    pub fn prepare(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        let n = self.n;
        eval_rhs(sys, &mut self.evals, t, y, &mut self.f0)?;
        self.mat.invalidate();
        self.jacobian_evals += 1;
        let exact = sys
            .jacobian(t, y, &mut self.jac)
            .map_err(|e| IntegrationError::system(t, y, e))?;
        if exact {
            if let Some(k) = self.jac.iter().position(|v| !v.is_finite()) {
                let msg = format!("Jacobian entry ({}, {}) is not finite", k / n, k % n);
                return Err(IntegrationError::system(t, y, SystemError::new(msg)));
            }
        } else {
            self.jacobian_fd = true;
            self.ytmp.copy_from_slice(y);
            for (j, &yj) in y.iter().enumerate() {
                self.ytmp[j] = yj + increment(yj);
                let delta = self.ytmp[j] - yj;
                eval_rhs(sys, &mut self.evals, t, &self.ytmp, &mut self.ftmp)?;
                for i in 0..n {
                    self.jac[i * n + j] = (self.ftmp[i] - self.f0[i]) / delta;
                }
                self.ytmp[j] = yj;
            }
        }
        let exact_t = sys
            .time_derivative(t, y, &mut self.dfdt)
            .map_err(|e| IntegrationError::system(t, y, e))?;
        if exact_t {
            if let Some(i) = self.dfdt.iter().position(|v| !v.is_finite()) {
                let msg = format!("time derivative of component {i} is not finite");
                return Err(IntegrationError::system(t, y, SystemError::new(msg)));
            }
        } else {
            self.time_derivative_fd = true;
            let t_plus = t + increment(t);
            let delta = t_plus - t;
            eval_rhs(sys, &mut self.evals, t_plus, y, &mut self.ftmp)?;
            for ((d, &f1), &f0) in self.dfdt.iter_mut().zip(&self.ftmp).zip(&self.f0) {
                *d = (f1 - f0) / delta;
            }
        }
        Ok(())
    }

    /// Takes one step of size h from (t, y); `prepare` must have been called at (t, y).
    /// A singular iteration matrix does not fail: the error becomes infinite, so the
    /// controller rejects the step and shrinks h, as rodas.f does.
    pub fn step(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<(), IntegrationError> {
        let n = self.n;
        self.t0 = t;
        self.h = h;
        self.singular = false;
        if !self.mat.factor(&self.jac, h * GAMMA) {
            self.reject_singular(y);
            return Ok(());
        }
        for i in 0..STAGES {
            let (done, rest) = self.u.split_at_mut(i * n);
            let ui = &mut rest[..n];
            if i == 0 {
                ui.copy_from_slice(&self.f0);
            } else {
                self.ytmp.copy_from_slice(y);
                for (j, &a) in A[i].iter().enumerate() {
                    let uj = &done[j * n..(j + 1) * n];
                    for (yt, &v) in self.ytmp.iter_mut().zip(uj) {
                        *yt += a * v;
                    }
                }
                eval_rhs(sys, &mut self.evals, t + C[i] * h, &self.ytmp, ui)?;
                for (j, &c) in CC[i].iter().enumerate() {
                    let uj = &done[j * n..(j + 1) * n];
                    let w = c / h;
                    for (r, &v) in ui.iter_mut().zip(uj) {
                        *r += w * v;
                    }
                }
            }
            if D[i] != 0.0 {
                let w = h * D[i];
                for (r, &ft) in ui.iter_mut().zip(&self.dfdt) {
                    *r += w * ft;
                }
            }
            if !self.mat.solve(ui) {
                self.reject_singular(y);
                return Ok(());
            }
        }
        // Stiffly accurate: the new solution is the last stage argument plus u_6.
        let u6 = &self.u[5 * n..];
        for ((yn, &yt), &v) in self.y_new.iter_mut().zip(&self.ytmp).zip(u6) {
            *yn = yt + v;
        }
        self.err.copy_from_slice(u6);
        if let Some(index) = self.y_new.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFinite {
                t: t + h,
                y: self.y_new.clone(),
                index,
            });
        }
        Ok(())
    }

    fn reject_singular(&mut self, y: &[f64]) {
        self.singular = true;
        self.y_new.copy_from_slice(y);
        self.err.fill(f64::INFINITY);
    }

    /// The dense output of the last step at time t (between its ends), given its start state.
    pub fn dense(&self, t: f64, y0: &[f64], out: &mut [f64]) {
        let n = self.n;
        let s = (t - self.t0) / self.h;
        for (i, o) in out.iter_mut().enumerate() {
            let mut c2 = 0.0;
            let mut c3 = 0.0;
            for j in 0..5 {
                let v = self.u[j * n + i];
                c2 += DENSE2[j] * v;
                c3 += DENSE3[j] * v;
            }
            *o = (1.0 - s) * y0[i] + s * (self.y_new[i] + (1.0 - s) * (c2 + s * c3));
        }
    }
}

/// Hairer's forward-difference increment for a value v.
fn increment(v: f64) -> f64 {
    (f64::EPSILON * v.abs().max(1e-5)).sqrt()
}
