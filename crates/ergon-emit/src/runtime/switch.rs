// ---- Switch location (Illinois regula falsi on the guards) --------------------------------

impl Driver {
    /// Guards at t on the Hermite interpolant (`herm` given) or on a true RK step from
    /// (t0, y0).
    fn located_guards(
        &mut self,
        herm: Option<&Hermite>,
        t0: f64,
        y0: &[f64; NY],
        t: f64,
        g: &mut [f64],
    ) -> Result<(), Failure> {
        match herm {
            Some(hm) => {
                let yb = hm.eval(t);
                self.guards(t, &yb, g);
            }
            None => {
                self.rk_step(t0, y0, t - t0)?;
                let yn = self.y_new;
                self.guards(t, &yn, g);
            }
        }
        Ok(())
    }

    /// Narrows [ta, tb] until it is at most tol wide: the crossing guard and the bracket.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &mut self,
        herm: Option<&Hermite>,
        t0: f64,
        y0: &[f64; NY],
        mut ta: f64,
        mut tb: f64,
        ga: &mut [f64; NGA],
        gb: &mut [f64; NGA],
        tol: f64,
        hints: &[f64],
    ) -> Result<Option<(usize, f64, f64)>, Failure> {
        if crossing_guard(&ga[..NG], &gb[..NG]).is_none() {
            return Ok(None);
        }
        let mut side = 0; // 0 none, 1 left, 2 right
        let mut hints = hints.iter();
        let mut g = [0.0f64; NGA];
        for iter in 0..400 {
            let width = tb - ta;
            if width <= tol {
                break;
            }
            let tau = if let Some(&h) = hints.next() {
                h
            } else if iter % 6 == 5 {
                0.5 * (ta + tb)
            } else {
                // The earliest secant root among the crossing guards.
                (0..NG)
                    .filter(|&i| ga[i] >= 0.0 && gb[i] < 0.0)
                    .map(|i| ta + width * ga[i] / (ga[i] - gb[i]))
                    .fold(tb, f64::min)
            };
            let margin = 1e-3 * tol.min(width);
            let tau = if tau.is_finite() { tau.clamp(ta + margin, tb - margin) } else { 0.5 * (ta + tb) };
            self.located_guards(herm, t0, y0, tau, &mut g)?;
            if (0..NG).any(|i| ga[i] >= 0.0 && g[i] < 0.0) {
                tb = tau;
                *gb = g;
                if side == 2 {
                    ga.iter_mut().for_each(|v| *v *= 0.5);
                }
                side = 2;
            } else {
                ta = tau;
                *ga = g;
                if side == 1 {
                    gb.iter_mut().for_each(|v| *v *= 0.5);
                }
                side = 1;
            }
        }
        Ok(crossing_guard(&ga[..NG], &gb[..NG]).map(|i| (i, ta, tb)))
    }

    /// After an accepted step to t_end: if a guard went negative, move to the right end of
    /// the located bracket and re-derive the modes. True when a switch was made.
    fn check_switch(&mut self, t_end: f64) -> Result<bool, Failure> {
        let yn = self.y_new;
        let mut g_new = [0.0f64; NGA];
        self.guards(t_end, &yn, &mut g_new);
        self.g_new = g_new;
        if crossing_guard(&self.g_cur[..NG], &g_new[..NG]).is_none() {
            return Ok(false);
        }
        let (t0, h, y0) = (self.t, t_end - self.t, self.y);
        let tol = (1e-12 * t0.abs().max(1.0)).max(1e-9 * h);
        let f1 = if FSAL { self.k[NST - 1] } else { self.eval_rhs(t_end, &yn, None)? };
        let herm = Hermite { t0, h, y0, f0: self.k[0], y1: yn, f1 };
        let (mut ga, mut gb) = (self.g_cur, g_new);
        let rough = self.locate(Some(&herm), t0, &y0, t0, t_end, &mut ga, &mut gb, tol, &[])?;
        let hints: Vec<f64> = rough.map_or_else(Vec::new, |(_, ta, tb)| vec![tb, ta]);
        let (mut ga, mut gb) = (self.g_cur, g_new);
        let Some((_, _, tb)) = self.locate(None, t0, &y0, t0, t_end, &mut ga, &mut gb, tol, &hints)? else {
            return Ok(false);
        };
        self.rk_step(t0, &y0, tb - t0)?;
        self.t = tb;
        self.y = self.y_new;
        self.k1_valid = false;
        let (t, y) = (self.t, self.y);
        update_modes(t, &y, &mut self.modes);
        let mut g = [0.0f64; NGA];
        self.guards(t, &y, &mut g);
        self.g_cur = g;
        if self.t - self.last_switch < 1e-9 * (T1 - T0) {
            self.small_switches += 1;
            if self.small_switches >= 100 {
                return Err(failure(t, &y, "a term switches back and forth without the solution moving on (sticking is not handled)"));
            }
        } else {
            self.small_switches = 0;
        }
        self.last_switch = self.t;
        Ok(true)
    }

    /// One step attempt towards target: accepted (t advances, possibly only to a switch) or
    /// rejected (the proposal shrinks).
    fn attempt(&mut self, target: f64) -> Result<(), Failure> {
        if self.steps + self.rejected >= MAX_STEPS {
            return Err(failure(self.t, &self.y, "too many steps"));
        }
        let remaining = target - self.t;
        let landing = remaining <= self.h_prop * (1.0 + 1e-6);
        let h = if landing { remaining } else { self.h_prop };
        if !landing && self.too_small(h) {
            return Err(self.step_too_small(h));
        }
        let clipped = h < self.h_prop;
        self.ensure_k1()?;
        let y = self.y;
        self.rk_step(self.t, &y, h)?;
        if !self.accept_or_reject(h, clipped)? {
            return Ok(());
        }
        self.steps += 1;
        let t_end = if landing { target } else { self.t + h };
        if NG > 0 && self.check_switch(t_end)? {
            return Ok(());
        }
        self.t = t_end;
        self.y = self.y_new;
        self.g_cur = self.g_new;
        if FSAL {
            self.k[0] = self.k[NST - 1];
        } else {
            self.k1_valid = false;
        }
        Ok(())
    }
}

/// The cubic Hermite interpolant of one step, from both end values and slopes.
struct Hermite {
    t0: f64,
    h: f64,
    y0: [f64; NY],
    f0: [f64; NY],
    y1: [f64; NY],
    f1: [f64; NY],
}

impl Hermite {
    fn eval(&self, t: f64) -> [f64; NY] {
        let s = (t - self.t0) / self.h;
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        let mut out = [0.0f64; NY];
        for i in 0..NY {
            out[i] = h00 * self.y0[i] + h10 * self.h * self.f0[i] + h01 * self.y1[i] + h11 * self.h * self.f1[i];
        }
        out
    }
}

