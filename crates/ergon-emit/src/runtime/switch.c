/* ---- Switch location (Illinois regula falsi on the guards) ---------------------------- */

static double herm_t0, herm_h, herm_y0[NY], herm_f0[NY], herm_y1[NY], herm_f1[NY];

static void hermite(double t, double *out) {
    double s = (t - herm_t0) / herm_h;
    double h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
    double h10 = s * (1.0 - s) * (1.0 - s);
    double h01 = s * s * (3.0 - 2.0 * s);
    double h11 = s * s * (s - 1.0);
    for (int i = 0; i < NY; i++)
        out[i] = h00 * herm_y0[i] + h10 * herm_h * herm_f0[i] + h01 * herm_y1[i] + h11 * herm_h * herm_f1[i];
}

/* Guards at t, either on the Hermite interpolant (phase 1) or on a true RK step from
 * (t_cur, y_cur) (phase 2). */
static void located_guards(int phase, double t, double *g) {
    static double yb[NY];
    if (phase == 1) { hermite(t, yb); guards(t, yb, g); }
    else { rk_step(t_cur, y_cur, t - t_cur); guards(t, y_new, g); }
}

static int crossing_guard(const double *ga, const double *gb) {
    for (int i = 0; i < NG; i++) if (ga[i] >= 0.0 && gb[i] < 0.0) return i;
    return -1;
}

/* Narrows [ta, tb] until it is at most tol wide; returns the crossing guard or -1. */
static int locate(int phase, double *ta_, double *tb_, double *ga, double *gb, double tol,
                  const double *hints, int n_hints) {
    double ta = *ta_, tb = *tb_;
    int side = 0, hint = 0;   /* side: 0 none, 1 left, 2 right */
    if (crossing_guard(ga, gb) < 0) return -1;
    for (int iter = 0; iter < 400; iter++) {
        double width = tb - ta, tau;
        if (width <= tol) break;
        if (hint < n_hints) tau = hints[hint++];
        else if (iter % 6 == 5) tau = 0.5 * (ta + tb);
        else {
            tau = tb;   /* the earliest secant root among the crossing guards */
            for (int i = 0; i < NG; i++)
                if (ga[i] >= 0.0 && gb[i] < 0.0) tau = fmin(tau, ta + width * ga[i] / (ga[i] - gb[i]));
        }
        double margin = 1e-3 * fmin(tol, width);
        if (isfinite(tau)) {
            if (tau < ta + margin) tau = ta + margin;
            if (tau > tb - margin) tau = tb - margin;
        } else tau = 0.5 * (ta + tb);
        located_guards(phase, tau, g_tmp);
        int right = 0;
        for (int i = 0; i < NG; i++) if (ga[i] >= 0.0 && g_tmp[i] < 0.0) right = 1;
        if (right) {
            tb = tau;
            for (int i = 0; i < NG; i++) gb[i] = g_tmp[i];
            if (side == 2) for (int i = 0; i < NG; i++) ga[i] *= 0.5;
            side = 2;
        } else {
            ta = tau;
            for (int i = 0; i < NG; i++) ga[i] = g_tmp[i];
            if (side == 1) for (int i = 0; i < NG; i++) gb[i] *= 0.5;
            side = 1;
        }
    }
    *ta_ = ta; *tb_ = tb;
    return crossing_guard(ga, gb);
}

/* After an accepted step to t_end: if a guard went negative, move to the right end of the
 * located bracket and re-derive the modes. Returns 1 when a switch was made. */
static int check_switch(double t_end) {
    static double ga[NGA], gb[NGA];
    guards(t_end, y_new, g_new);
    if (crossing_guard(g_cur, g_new) < 0) return 0;
    double t0 = t_cur, h = t_end - t_cur;
    double tol = fmax(1e-12 * fmax(fabs(t0), 1.0), 1e-9 * h);
    herm_t0 = t0; herm_h = h;
    for (int i = 0; i < NY; i++) { herm_y0[i] = y_cur[i]; herm_f0[i] = K[0][i]; herm_y1[i] = y_new[i]; }
    if (FSAL) for (int i = 0; i < NY; i++) herm_f1[i] = K[NST - 1][i];
    else eval_rhs(t_end, y_new, herm_f1);
    for (int i = 0; i < NG; i++) { ga[i] = g_cur[i]; gb[i] = g_new[i]; }
    double ta = t0, tb = t_end, hints[2];
    int n_hints = 0;
    if (locate(1, &ta, &tb, ga, gb, tol, hints, 0) >= 0) { hints[0] = tb; hints[1] = ta; n_hints = 2; }
    for (int i = 0; i < NG; i++) { ga[i] = g_cur[i]; gb[i] = g_new[i]; }
    ta = t0; tb = t_end;
    if (locate(2, &ta, &tb, ga, gb, tol, hints, n_hints) < 0) return 0;
    rk_step(t0, y_cur, tb - t0);
    t_cur = tb;
    for (int i = 0; i < NY; i++) y_cur[i] = y_new[i];
    k1_valid = 0;
    update_modes(t_cur, y_cur, modes);
    guards(t_cur, y_cur, g_cur);
    if (t_cur - last_switch < 1e-9 * (T1 - T0)) {
        if (++small_switches >= 100)
            fail(t_cur, y_cur, "a term switches back and forth without the solution moving on (sticking is not handled)");
    } else small_switches = 0;
    last_switch = t_cur;
    return 1;
}

/* One step attempt towards target: accepted (t advances, possibly only to a switch) or
 * rejected (the proposal shrinks). */
static void attempt(double target) {
    if (steps + rejected >= MAX_STEPS) fail(t_cur, y_cur, "too many steps");
    double remaining = target - t_cur;
    int landing = remaining <= h_prop * (1.0 + 1e-6);
    double h = landing ? remaining : h_prop;
    if (!landing && too_small(h)) step_too_small(h);
    int clipped = h < h_prop;
    ensure_k1();
    rk_step(t_cur, y_cur, h);
    if (!accept_or_reject(h, clipped)) return;
    steps++;
    double t_end = landing ? target : t_cur + h;
    if (NG > 0 && check_switch(t_end)) return;
    t_cur = t_end;
    for (int i = 0; i < NY; i++) y_cur[i] = y_new[i];
    for (int i = 0; i < NG; i++) g_cur[i] = g_new[i];
    if (FSAL) for (int i = 0; i < NY; i++) K[0][i] = K[NST - 1][i];
    else k1_valid = 0;
}

