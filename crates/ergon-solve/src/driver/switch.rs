//! Handling a guard crossing found after an accepted step.

use super::Run;
use crate::error::IntegrationError;
use crate::rk::eval_rhs;
use crate::settings::Flow;
use crate::switching::{locate, Crossing};
use crate::system::OdeSystem;

/// Switches that advance time by less than this fraction of the run count as chattering.
const CHATTER_ADVANCE: f64 = 1e-9;
const CHATTER_COUNT: u32 = 100;

impl Run<'_> {
    /// After an accepted step to `t_end`: if a guard went negative, locates the earliest
    /// crossing, moves the state to the right end of its bracket and re-derives the modes.
    /// Returns true when a switch was made (the state is then already committed).
    pub(super) fn check_switch(&mut self, t_end: f64) -> Result<bool, IntegrationError> {
        self.sys
            .guards(t_end, self.stepper.y_new(), &mut self.g_new)
            .map_err(|e| IntegrationError::system(t_end, self.stepper.y_new(), e))?;
        let crossed = self
            .g_cur
            .iter()
            .zip(&self.g_new)
            .any(|(&a, &b)| a >= 0.0 && b < 0.0);
        if !crossed {
            return Ok(false);
        }
        let (t0, h) = (self.t, t_end - self.t);
        let tol = (1e-12 * t0.abs().max(1.0)).max(1e-9 * h);
        let dense = self.stepper.explicit().is_some_and(|rk| rk.has_dense());
        let located = if dense {
            self.locate_on_dense(t_end, tol)?
        } else {
            self.locate_on_steps(t_end, tol)?
        };
        let Some(cross) = located else {
            return Ok(false);
        };
        self.t = cross.tb;
        std::mem::swap(&mut self.y, self.stepper.y_new_mut());
        self.k1_valid = false;
        self.sys
            .update_modes(self.t, &self.y)
            .map_err(|e| IntegrationError::system(self.t, &self.y, e))?;
        let before = self.y.clone();
        let flow = self
            .sys
            .after_switch(self.t, &mut self.y)
            .map_err(|e| IntegrationError::system(self.t, &before, e))?;
        if flow == Flow::Stop {
            self.stopped = true;
        } else if self.y != before {
            // A reset moved the state: the modes follow the new state.
            if let Some(index) = self.y.iter().position(|v| !v.is_finite()) {
                return Err(IntegrationError::NonFinite {
                    t: self.t,
                    y: self.y.clone(),
                    index,
                });
            }
            self.sys
                .update_modes(self.t, &self.y)
                .map_err(|e| IntegrationError::system(self.t, &self.y, e))?;
        }
        self.eval_guards_cur()?;
        self.stats.switches += 1;
        if self.t - self.last_switch < CHATTER_ADVANCE * (self.s.t1 - self.s.t0) {
            self.small_switches += 1;
            if self.small_switches >= CHATTER_COUNT {
                return Err(IntegrationError::Chattering {
                    t: self.t,
                    y: self.y.clone(),
                    guard: cross.guard,
                });
            }
        } else {
            self.small_switches = 0;
        }
        self.last_switch = self.t;
        Ok(true)
    }

    /// Locates the crossing on the step's own continuous extension and leaves the
    /// interpolated state there in `y_new`. The extension is of the order of the error
    /// estimate, so the switch state is as accurate as the step itself, and it costs
    /// guard evaluations only: no step is taken again. The step was taken in the modes of
    /// its start, so its stages, and the extension, are smooth across the crossing.
    fn locate_on_dense(
        &mut self,
        t_end: f64,
        tol: f64,
    ) -> Result<Option<Crossing>, IntegrationError> {
        let (t0, h) = (self.t, t_end - self.t);
        let Some(rk) = self.stepper.explicit() else {
            return Ok(None);
        };
        let mut ybuf = vec![0.0; self.y.len()];
        let y0 = &self.y;
        let cross = on_interpolant(
            &mut *self.sys,
            |t, y| rk.dense(y0, h, (t - t0) / h, y),
            (&self.g_cur, &self.g_new),
            &mut self.g_tmp,
            (t0, t_end),
            tol,
        )?;
        if let Some(c) = cross {
            rk.dense(y0, h, (c.tb - t0) / h, &mut ybuf);
            self.stepper.y_new_mut().copy_from_slice(&ybuf);
        }
        Ok(cross)
    }

    /// Locates the crossing for a method without a continuous extension: first on an
    /// interpolant, then on true steps, and leaves the state of the step to the switch
    /// in `y_new`.
    fn locate_on_steps(
        &mut self,
        t_end: f64,
        tol: f64,
    ) -> Result<Option<Crossing>, IntegrationError> {
        let (t0, h) = (self.t, t_end - self.t);

        // Phase 1: on an interpolant of the step: RODAS4's own dense output, or the cubic
        // Hermite one of an explicit step (free for FSAL tableaux).
        let stiff = self.stepper.rosenbrock().is_some();
        if !stiff {
            self.herm.t0 = t0;
            self.herm.h = h;
            self.herm.y0.copy_from_slice(&self.y);
            self.herm.f0.copy_from_slice(self.stepper.f0());
            self.herm.y1.copy_from_slice(self.stepper.y_new());
            if let Some(f1) = self.stepper.fsal_derivative() {
                self.herm.f1.copy_from_slice(f1);
            } else {
                let stepper = &mut self.stepper;
                let y_new = stepper.y_new().to_vec();
                eval_rhs(
                    self.sys,
                    stepper.evals_mut(),
                    t_end,
                    &y_new,
                    &mut self.herm.f1,
                )?;
            }
        }
        let herm = &self.herm;
        let dense = self.stepper.rosenbrock();
        let y_start = &self.y;
        let rough = on_interpolant(
            &mut *self.sys,
            |t, y| match dense {
                Some(ros) => ros.dense(t, y_start, y),
                None => herm.eval(t, y),
            },
            (&self.g_cur, &self.g_new),
            &mut self.g_tmp,
            (t0, t_end),
            tol,
        )?;
        let mut ga = self.g_cur.clone();
        let mut gb = self.g_new.clone();
        let sys = &mut *self.sys;
        // Phase 2: on true RK steps from t0, so the switch point is a genuine RK solution.
        // Each evaluation is a whole step, so it starts where phase 1 ended: one step to the
        // interpolant's crossing, then Newton steps on the crossing guard, and only if they
        // do not settle it, regula falsi on the bracket they left. The states of the steps
        // are kept, so the one at the switch need not be computed again.
        let stepper = &mut self.stepper;
        let y0 = &self.y;
        let mut taken: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut step_to = |t: f64, g: &mut [f64]| -> Result<(), IntegrationError> {
            stepper.step(sys, t0, y0, t - t0)?;
            taken.push((t, stepper.y_new().to_vec()));
            sys.guards(t, stepper.y_new(), g)
                .map_err(|e| IntegrationError::system(t, stepper.y_new(), e))
        };
        let (mut ta, mut tb) = (t0, t_end);
        // A true step that has crossed is the switch point when every guard it crossed went
        // through zero at most `close` before its end (by the interpolant's slope, or for
        // another guard the secant over the step). The RK solution's own crossing time is
        // uncertain by about its local error over the guard's slope, which is no less than
        // rtol·h while a step moves a guard by less than its size; so a switch within a
        // tenth of that is as good as an exact one, and usually needs one or two steps.
        let close = (1e-12 * t0.abs().max(1.0)).max(0.1 * h * self.s.rtol.min(1e-3));
        let g_start = &self.g_cur;
        let near = |t: f64, g: &[f64], c: &Crossing| {
            g_start.iter().zip(g).enumerate().all(|(j, (&a, &v))| {
                if !(a >= 0.0 && v < 0.0) {
                    return true;
                }
                let slope = if j == c.guard {
                    c.slope
                } else {
                    (v - a) / (t - t0)
                };
                slope < 0.0 && v / slope <= close
            })
        };
        let mut accepted = None;
        if let Some(c) = rough {
            let g = &mut self.g_tmp;
            // Newton on the true steps' crossing guard with the interpolant's slope, aimed
            // half of `close` past the root so that the step lands on the crossed side.
            let mut tau = c.tb;
            for _ in 0..3 {
                step_to(tau, g)?;
                if ga.iter().zip(g.iter()).any(|(&a, &v)| a >= 0.0 && v < 0.0) {
                    tb = tau;
                    gb.copy_from_slice(g);
                    if near(tau, g, &c) {
                        accepted = Some(Crossing { tb: tau, ..c });
                        break;
                    }
                } else {
                    ta = tau;
                    ga.copy_from_slice(g);
                }
                let next = tau - g[c.guard] / c.slope + 0.5 * close;
                if !(c.slope < 0.0 && ta < next && next < tb) {
                    break;
                }
                tau = next;
            }
        }
        let exact = match accepted {
            Some(c) => Some(c),
            None => locate(
                &mut step_to,
                ta,
                tb,
                &mut ga,
                &mut gb,
                &mut self.g_tmp,
                tol,
                &[],
            )?,
        };
        let Some(cross) = exact else {
            return Ok(None);
        };
        // The step to the bracket's right end: kept from phase 2, or taken again.
        match taken.iter().rev().find(|(t, _)| *t == cross.tb) {
            Some((_, y)) => self.stepper.y_new_mut().copy_from_slice(y),
            None => self.stepper.step(self.sys, t0, &self.y, cross.tb - t0)?,
        }
        Ok(Some(cross))
    }
}

/// Locates the earliest crossing of the guards `(at t0, at t_end)` of a step on one of its
/// interpolants, `interp(t, y)` filling the state at `t`.
fn on_interpolant(
    sys: &mut dyn OdeSystem,
    mut interp: impl FnMut(f64, &mut [f64]),
    (g_start, g_end): (&[f64], &[f64]),
    g_tmp: &mut [f64],
    (t0, t_end): (f64, f64),
    tol: f64,
) -> Result<Option<Crossing>, IntegrationError> {
    let (mut ga, mut gb) = (g_start.to_vec(), g_end.to_vec());
    let mut y = vec![0.0; sys.dim()];
    locate(
        |t, g| {
            interp(t, &mut y);
            sys.guards(t, &y, g)
                .map_err(|e| IntegrationError::system(t, &y, e))
        },
        t0,
        t_end,
        &mut ga,
        &mut gb,
        g_tmp,
        tol,
        &[],
    )
}
