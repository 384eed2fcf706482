//! Hairer's stiffness test of DOPRI5, which decides when `method = auto` leaves the explicit
//! method.
//!
//! The last two stages of an FSAL tableau with c = 1 both sit at t + h, at the arguments
//! Y_{s-1} and y_new, so ‖f(y_new) − f(Y_{s-1})‖ / ‖y_new − Y_{s-1}‖ estimates the dominant
//! eigenvalue ρ of the Jacobian for free. When h·ρ is near the real stability boundary of
//! DOPRI5 (about 3.3), the step size is being held by stability rather than accuracy.

use crate::rk::RkEngine;

/// h·ρ above this counts as a stiff step (Hairer's 3.25 for DOPRI5).
const STIFF_HRHO: f64 = 3.25;
/// Stiff steps, with fewer than `RESET_AFTER` non-stiff steps between them, that declare
/// the problem stiff (Hairer's 15).
const STIFF_COUNT: u32 = 15;
/// Consecutive non-stiff steps that reset the count (Hairer's 6).
const RESET_AFTER: u32 = 6;

/// The running counts of Hairer's test.
#[derive(Debug, Default)]
pub(crate) struct StiffnessTest {
    stiff: u32,
    nonstiff: u32,
}

impl StiffnessTest {
    /// Observes an accepted step of size h whose stages are still in `rk`; true when the
    /// problem has been found stiff.
    pub fn observe(&mut self, rk: &RkEngine, h: f64) -> bool {
        let tab = rk.tab;
        let s = tab.stages();
        // Only FSAL tableaux whose last two nodes are 1 carry the estimate (DOPRI5 does).
        if !tab.fsal || s < 3 || tab.c[s - 1] != 1.0 || tab.c[s - 2] != 1.0 {
            return false;
        }
        let f_last = rk.k_last();
        let f_prev = rk.stage(s - 2);
        let a_prev = tab.a[s - 2];
        let mut num = 0.0;
        let mut den = 0.0;
        for i in 0..f_last.len() {
            num += (f_last[i] - f_prev[i]).powi(2);
            // y_new − Y_{s-1} = h Σ_j (b_j − a_{s-1,j}) k_j.
            let mut d = 0.0;
            for j in 0..s - 1 {
                let w = tab.b[j] - a_prev.get(j).copied().unwrap_or(0.0);
                if w != 0.0 {
                    d += w * rk.stage(j)[i];
                }
            }
            den += (h * d).powi(2);
        }
        if den <= 0.0 {
            return false;
        }
        let h_rho = h * (num / den).sqrt();
        if h_rho > STIFF_HRHO {
            self.nonstiff = 0;
            self.stiff += 1;
            self.stiff >= STIFF_COUNT
        } else {
            self.nonstiff += 1;
            if self.nonstiff >= RESET_AFTER {
                self.stiff = 0;
            }
            false
        }
    }
}
