    # ---- Switch location (Illinois regula falsi on the guards) ------------------------------

    def locate(self, eval_guards, ta, tb, ga, gb, tol, hints):
        """Narrows [ta, tb] until it is at most tol wide: (guard or -1, ta, tb)."""
        if crossing_guard(ga, gb) < 0:
            return -1, ta, tb
        side = 0  # 0 none, 1 left, 2 right
        hints = list(hints)
        for it in range(400):
            width = tb - ta
            if width <= tol:
                break
            if hints:
                tau = hints.pop(0)
            elif it % 6 == 5:
                tau = 0.5 * (ta + tb)
            else:
                tau = tb  # the earliest secant root among the crossing guards
                for i in range(NG):
                    if ga[i] >= 0.0 and gb[i] < 0.0:
                        tau = f64_min(tau, ta + e_div(width * ga[i], ga[i] - gb[i]))
            margin = 1e-3 * f64_min(tol, width)
            if math.isfinite(tau):
                tau = min(max(tau, ta + margin), tb - margin)
            else:
                tau = 0.5 * (ta + tb)
            g = eval_guards(tau)
            if any(ga[i] >= 0.0 and g[i] < 0.0 for i in range(NG)):
                tb, gb = tau, g
                if side == 2:
                    ga = [v * 0.5 for v in ga]
                side = 2
            else:
                ta, ga = tau, g
                if side == 1:
                    gb = [v * 0.5 for v in gb]
                side = 1
        return crossing_guard(ga, gb), ta, tb

    def check_switch(self, t_end):
        """After an accepted step to t_end: if a guard went negative, move to the right end
        of the located bracket and re-derive the modes. True when a switch was made."""
        self.g_new = self.guards(t_end, self.y_new)
        if crossing_guard(self.g_cur, self.g_new) < 0:
            return False
        t0, h = self.t, t_end - self.t
        y0 = self.y
        tol = f64_max(1e-12 * f64_max(abs(t0), 1.0), 1e-9 * h)
        f0 = list(self.k[0])
        y1 = list(self.y_new)
        f1 = list(self.k[NST - 1]) if FSAL else self.eval_rhs(t_end, y1)

        def on_hermite(t):
            s = (t - t0) / h
            h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s)
            h10 = s * (1.0 - s) * (1.0 - s)
            h01 = s * s * (3.0 - 2.0 * s)
            h11 = s * s * (s - 1.0)
            yb = [h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i] for i in range(NY)]
            return self.guards(t, yb)

        def on_steps(t):
            self.rk_step(t0, y0, t - t0)
            return self.guards(t, self.y_new)

        g, ta, tb = self.locate(on_hermite, t0, t_end, list(self.g_cur), list(self.g_new), tol, [])
        hints = [tb, ta] if g >= 0 else []
        g, ta, tb = self.locate(on_steps, t0, t_end, list(self.g_cur), list(self.g_new), tol, hints)
        if g < 0:
            return False
        self.rk_step(t0, y0, tb - t0)
        self.t = tb
        self.y = self.y_new
        self.k1_valid = False
        update_modes(self.t, self.y, self.modes)
        self.g_cur = self.guards(self.t, self.y)
        if self.t - self.last_switch < 1e-9 * (T1 - T0):
            self.small_switches += 1
            if self.small_switches >= 100:
                fail(self.t, self.y, "a term switches back and forth without the solution "
                     "moving on (sticking is not handled)")
        else:
            self.small_switches = 0
        self.last_switch = self.t
        return True

    def attempt(self, target):
        """One step attempt towards target: accepted (t advances, possibly only to a switch)
        or rejected (the proposal shrinks)."""
        if self.steps + self.rejected >= MAX_STEPS:
            fail(self.t, self.y, "too many steps")
        remaining = target - self.t
        landing = remaining <= self.h_prop * (1.0 + 1e-6)
        h = remaining if landing else self.h_prop
        if not landing and self.too_small(h):
            self.step_too_small(h)
        clipped = h < self.h_prop
        self.ensure_k1()
        self.rk_step(self.t, self.y, h)
        if not self.accept_or_reject(h, clipped):
            return
        self.steps += 1
        t_end = target if landing else self.t + h
        if NG > 0 and self.check_switch(t_end):
            return
        self.t = t_end
        self.y = self.y_new
        self.g_cur = self.g_new
        if FSAL:
            self.k[0] = self.k[NST - 1]
        else:
            self.k1_valid = False


def update_modes(t, y, md):
    """A guard may depend on the modes of terms nested inside it, so settle them in turn."""
    for _ in range(min(NG, 8) + 1):
        out = dynamics(t, y, md)
        changed = False
        for i in range(NG):
            m = mode_of(DISC_KIND[i], out[NM + N + i])
            if md[i] != m:
                md[i] = m
                changed = True
        if not changed:
            return


