//! Sticking of Coulomb friction (Filippov's sliding mode) for `sign(a, q')` terms whose
//! switching quantity is a velocity.
//!
//! Frozen, such a term flips at `q' = 0`; when both of its modes push the velocity back
//! toward zero, the solver would chatter there. Instead the coordinate *sticks*: its
//! velocity is held at exactly 0 and the term's mode input becomes a number `μ` in
//! `[-1, 1]` chosen so that the acceleration is 0. The right-hand side is affine in the mode
//! input (the term is `μ·|a|`), so `μ` follows from evaluations at two mode values. The
//! guard of a stuck coordinate is `1 - |μ|`: it crosses when the applied force exceeds
//! what the friction can hold, and the coordinate breaks away in the direction in which
//! its acceleration agrees with its new mode.

use ergon_solve::SystemError;

use super::MechSystem;

/// Relative mismatch above which the right-hand side does not count as affine in a mode.
const AFFINE_TOL: f64 = 1e-8;

/// The sticking bookkeeping of a system.
#[derive(Default)]
pub(crate) struct Stiction {
    /// For each coordinate, the dynamics discs that are signs of its velocity.
    by_coord: Vec<Vec<usize>>,
    /// Stuck coordinates with their current mode value `μ`.
    stuck: Vec<(usize, f64)>,
    /// The dynamics modes before the last re-derivation, to see which flipped.
    prev: Vec<f64>,
    /// Modes that the re-derivation must leave alone (stuck, or chosen at rest).
    pub fixed: Vec<Option<f64>>,
}

/// What a coordinate at rest does.
enum Rest {
    /// Both modes push the velocity back to zero: it sticks.
    Stick,
    /// It moves off in the direction of this mode.
    Move(f64),
    /// The right-hand side is not affine in the mode: nothing is decided.
    Unknown,
}

impl Stiction {
    /// Bookkeeping for a system with `n` coordinates whose dynamics disc `k` is a sign of
    /// the velocity of coordinate `velocity_of[k]` (or of something else: `None`).
    pub fn new(n: usize, velocity_of: &[Option<usize>]) -> Self {
        let mut by_coord = vec![Vec::new(); n];
        for (k, v) in velocity_of.iter().enumerate() {
            if let Some(j) = v {
                by_coord[*j].push(k);
            }
        }
        Stiction {
            by_coord,
            stuck: Vec::new(),
            prev: Vec::new(),
            fixed: vec![None; velocity_of.len()],
        }
    }

    fn active(&self) -> bool {
        self.by_coord.iter().any(|d| !d.is_empty())
    }

    /// Whether any coordinate is stuck.
    pub fn any_stuck(&self) -> bool {
        !self.stuck.is_empty()
    }

    /// The guard of disc `k` if it belongs to a stuck coordinate: `1 - |μ|`.
    pub fn stuck_guard(&self, k: usize) -> Option<f64> {
        self.stuck
            .iter()
            .find(|(j, _)| self.by_coord[*j].contains(&k))
            .map(|&(_, mu)| 1.0 - mu.abs())
    }
}

impl MechSystem {
    fn set_sign_modes(&mut self, j: usize, m: f64) {
        for &d in &self.stiction.by_coord[j] {
            self.inputs[self.mode_base + d] = m;
        }
    }

    /// `M` and `f` at `(t, y)` and the accelerations into `self.qdd`; a stuck coordinate's
    /// friction is solved for so that its acceleration is 0 (set exactly).
    pub(super) fn dynamics(&mut self, t: f64, y: &[f64]) -> Result<(), SystemError> {
        if self.stiction.stuck.is_empty() {
            self.run(t, y);
            return self.solve();
        }
        let coords: Vec<usize> = self.stiction.stuck.iter().map(|s| s.0).collect();
        let k = coords.len();
        for &j in &coords {
            self.set_sign_modes(j, 0.0);
        }
        self.run(t, y);
        self.solve()?;
        let a0: Vec<f64> = coords.iter().map(|&j| self.qdd[j]).collect();
        // b[r][c] = ∂(q_r'')/∂μ_c: exact differences, the right-hand side being affine in μ.
        let mut b = vec![0.0; k * k];
        for (c, &jc) in coords.iter().enumerate() {
            self.set_sign_modes(jc, 1.0);
            self.run(t, y);
            self.solve()?;
            for (r, &jr) in coords.iter().enumerate() {
                b[r * k + c] = self.qdd[jr] - a0[r];
            }
            self.set_sign_modes(jc, 0.0);
        }
        let rhs: Vec<f64> = a0.iter().map(|a| -a).collect();
        let mu = solve_small(&mut b, rhs, k).ok_or_else(|| {
            SystemError::new("the friction of a stuck coordinate does not act on its acceleration")
        })?;
        for (c, &j) in coords.iter().enumerate() {
            self.set_sign_modes(j, mu[c]);
            self.stiction.stuck[c].1 = mu[c];
        }
        self.run(t, y);
        self.solve()?;
        for &j in &coords {
            self.qdd[j] = 0.0;
        }
        // `qdd` is no longer the plain solve of the outputs.
        self.solved = false;
        Ok(())
    }

    /// The acceleration of coordinate `j` with its velocity's sign terms at mode `m`.
    fn accel_with(&mut self, t: f64, y: &[f64], j: usize, m: f64) -> Result<f64, SystemError> {
        let saved: Vec<f64> = self.stiction.by_coord[j]
            .iter()
            .map(|&d| self.inputs[self.mode_base + d])
            .collect();
        self.set_sign_modes(j, m);
        self.run(t, y);
        let a = self.solve().map(|_| self.qdd[j]);
        for (&d, v) in self.stiction.by_coord[j].iter().zip(saved) {
            self.inputs[self.mode_base + d] = v;
        }
        a
    }

    /// Whether coordinate `j`, at rest, sticks or moves off. An evaluation that fails
    /// decides nothing: the ordinary switching then reports it.
    fn at_rest(&mut self, t: f64, y: &[f64], j: usize) -> Rest {
        let mut a = [0.0; 3];
        for (slot, m) in a.iter_mut().zip([1.0, -1.0, 0.0]) {
            match self.accel_with(t, y, j, m) {
                Ok(v) if v.is_finite() => *slot = v,
                _ => return Rest::Unknown,
            }
        }
        let [ap, am, a0] = a;
        let scale = ap.abs().max(am.abs()).max(f64::MIN_POSITIVE);
        if (a0 - 0.5 * (ap + am)).abs() > AFFINE_TOL * scale {
            return Rest::Unknown;
        }
        if ap <= 0.0 && am >= 0.0 {
            Rest::Stick
        } else if ap > 0.0 && (am >= 0.0 || ap >= -am) {
            Rest::Move(1.0)
        } else {
            Rest::Move(-1.0)
        }
    }

    /// Before the modes are re-derived: remembers them (to see later which flipped) and
    /// keeps the stuck coordinates whose velocity is still exactly 0 (a reset that moved one
    /// frees it).
    pub(super) fn stiction_hold(&mut self, y: &[f64]) {
        if !self.stiction.active() {
            return;
        }
        let n = self.n;
        self.stiction.prev = self.inputs[self.mode_base..].to_vec();
        self.stiction.fixed.fill(None);
        let mut kept = std::mem::take(&mut self.stiction.stuck);
        kept.retain(|&(j, _)| y[n + j] == 0.0);
        for &(j, mu) in &kept {
            for &d in &self.stiction.by_coord[j] {
                self.stiction.fixed[d] = Some(mu);
            }
        }
        self.stiction.stuck = kept;
    }

    /// After the modes were re-derived: releases the stuck coordinates whose friction can
    /// no longer hold them, and decides the coordinates that are exactly at rest (at the
    /// start, after a reset, at breakaway). True when a mode was changed, so that the
    /// modes that depend on it are derived again.
    pub(super) fn stiction_decide(&mut self, t: f64, y: &[f64]) -> Result<bool, SystemError> {
        if !self.stiction.active() {
            return Ok(false);
        }
        let n = self.n;
        let mut changed = false;
        let mut released = Vec::new();
        if self.stiction.any_stuck() {
            self.dynamics(t, y)?;
            let (hold, go): (Vec<_>, Vec<_>) = self
                .stiction
                .stuck
                .iter()
                .partition(|&&(_, mu)| mu.abs() <= 1.0);
            released = go.iter().map(|&(j, mu)| (j, mu.signum())).collect();
            self.stiction.stuck = hold;
        }
        for (j, m) in released {
            let m = match self.at_rest(t, y, j) {
                Rest::Move(m) => m,
                _ => m,
            };
            self.fix_sign_modes(j, m);
            changed = true;
        }
        for j in 0..n {
            let decided = self.stiction.by_coord[j]
                .iter()
                .any(|&d| self.stiction.fixed[d].is_some());
            if decided || self.stiction.by_coord[j].is_empty() || y[n + j] != 0.0 {
                continue;
            }
            match self.at_rest(t, y, j) {
                Rest::Stick => {
                    self.stiction.stuck.push((j, 0.0));
                    self.fix_sign_modes(j, 0.0);
                    changed = true;
                }
                Rest::Move(m) => {
                    changed |= self.inputs[self.mode_base + self.stiction.by_coord[j][0]] != m;
                    self.fix_sign_modes(j, m);
                }
                Rest::Unknown => {}
            }
        }
        if self.stiction.any_stuck() {
            self.dynamics(t, y)?;
            for i in 0..self.stiction.stuck.len() {
                let (j, mu) = self.stiction.stuck[i];
                self.fix_sign_modes(j, mu);
            }
        }
        Ok(changed)
    }

    /// Sets the sign terms of coordinate `j` to `m` and keeps the re-derivation off them.
    fn fix_sign_modes(&mut self, j: usize, m: f64) {
        self.set_sign_modes(j, m);
        for &d in &self.stiction.by_coord[j] {
            self.stiction.fixed[d] = Some(m);
        }
    }

    /// After a located switch: a velocity whose sign terms just flipped, and whose new mode
    /// pushes it straight back, sticks (its velocity is set to exactly 0).
    pub(super) fn stiction_after_switch(
        &mut self,
        t: f64,
        y: &mut [f64],
    ) -> Result<(), SystemError> {
        if !self.stiction.active() || self.stiction.prev.is_empty() {
            return Ok(());
        }
        let n = self.n;
        for j in 0..n {
            let Some(&d0) = self.stiction.by_coord[j].first() else {
                continue;
            };
            if self.stiction.stuck.iter().any(|s| s.0 == j) {
                continue;
            }
            let m_new = self.inputs[self.mode_base + d0];
            if m_new == self.stiction.prev[d0] {
                continue;
            }
            if let Rest::Stick = self.at_rest(t, y, j) {
                y[n + j] = 0.0;
                self.stiction.stuck.push((j, 0.0));
            }
        }
        Ok(())
    }
}

/// Solves the small dense system `a·x = b` (`k × k`, row-major) by Gaussian elimination
/// with partial pivoting; `None` when it is singular.
fn solve_small(a: &mut [f64], mut b: Vec<f64>, k: usize) -> Option<Vec<f64>> {
    for c in 0..k {
        let p = (c..k).max_by(|&i, &j| a[i * k + c].abs().total_cmp(&a[j * k + c].abs()))?;
        if a[p * k + c] == 0.0 || !a[p * k + c].is_finite() {
            return None;
        }
        if p != c {
            for j in 0..k {
                a.swap(p * k + j, c * k + j);
            }
            b.swap(p, c);
        }
        for r in c + 1..k {
            let f = a[r * k + c] / a[c * k + c];
            for j in c..k {
                a[r * k + j] -= f * a[c * k + j];
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..k).rev() {
        let s: f64 = (c + 1..k).map(|j| a[c * k + j] * b[j]).sum();
        b[c] = (b[c] - s) / a[c * k + c];
    }
    Some(b)
}
