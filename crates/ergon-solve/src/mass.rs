//! Solving M(q, t)·x = f for the symmetric mass matrix at every right-hand-side evaluation.

use nalgebra::{DMatrix, DVector, Dyn, LU};

/// Below this reciprocal condition number the solution is refused as meaningless.
pub const RCOND_MIN: f64 = 1e-13;

/// On the factored (SPD) path, Hager's estimator runs only when the pivot screen
/// min Dᵢ / max Dᵢ of `M = UᵀDU`, an upper bound of the 2-norm rcond, falls below this. The
/// estimator costs about a dozen triangular solve pairs, several times the factorization,
/// and is paid at every right-hand-side evaluation; a well-conditioned mass matrix passes
/// the screen at the cost of n comparisons. Near-singular mass matrices of mechanical
/// systems (a vanishing inertia, a singular configuration) show up as a collapsing pivot,
/// which the screen catches far above `RCOND_MIN`.
pub const SCREEN_RCOND: f64 = 1e-6;

/// Why a mass-matrix solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// The matrix has an exactly zero pivot, or a NaN/infinite entry (in M or f), or the
    /// slices do not have the solver's dimension (a caller bug, also caught by a debug
    /// assertion).
    #[error("mass matrix is singular")]
    Singular,
    /// The estimated reciprocal 1-norm condition number is below [`RCOND_MIN`].
    #[error("mass matrix is ill-conditioned (rcond = {rcond:e})")]
    IllConditioned {
        /// Estimated 1/(‖M‖₁‖M⁻¹‖₁).
        rcond: f64,
    },
}

/// The factorization of the last matrix: our packed `UᵀDU` (the common, SPD case) or
/// nalgebra's LU with partial pivoting.
enum Factor {
    Chol,
    Lu(LU<f64, Dyn, Dyn>),
}

/// A preallocated solver for one dimension n. On the SPD path a solve allocates nothing.
///
/// The (square-root-free Cholesky) factorization is written here, on the packed upper triangle the compiled
/// code produces, because nalgebra's dynamically sized Cholesky spends most of its time on
/// bookkeeping at the sizes of mass matrices (it took 0.6 µs for a 10×10 matrix), and the
/// solve runs at every right-hand-side evaluation. It factors `M = UᵀDU` in the packed layout
/// itself, by rows (outer products), so every inner loop runs over contiguous memory and the
/// divisions are one reciprocal per pivot. A matrix that is not positive definite falls back
/// to nalgebra's LU with partial pivoting, which allocates.
///
/// The condition check uses Hager's 1-norm estimator of ‖M⁻¹‖₁ (with Higham's extra test
/// vector), run on the factorization already computed, when the pivot screen
/// ([`SCREEN_RCOND`]) asks for it; being a lower bound of ‖M⁻¹‖₁, it can only over-estimate
/// rcond, by at most a small factor in practice.
pub struct MassSolver {
    n: usize,
    /// The factor U of M = UᵀDU, packed like M (row i holds D[i], then U[i][i+1..n]).
    u: Vec<f64>,
    /// 1 / D[i].
    inv_diag: Vec<f64>,
    x: Vec<f64>,
    z: Vec<f64>,
    last_rcond: Option<f64>,
}

impl MassSolver {
    /// A solver for n×n mass matrices.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            u: vec![0.0; n * (n + 1) / 2],
            inv_diag: vec![0.0; n],
            x: vec![0.0; n],
            z: vec![0.0; n],
            last_rcond: None,
        }
    }

    /// The estimated rcond of the matrix of the last successful solve (`None` before one,
    /// and for n = 0): Hager's 1-norm estimate, or the pivot screen when the matrix passed
    /// it (see [`SCREEN_RCOND`]).
    pub fn last_rcond(&self) -> Option<f64> {
        self.last_rcond
    }

    /// The dimension n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Solve M x = f in place. `m_upper` is the upper triangle of the symmetric M, row-major
    /// packed (n(n+1)/2 entries: (0,0),(0,1)..(0,n-1),(1,1),..). Cholesky when SPD, otherwise
    /// LU with partial pivoting; an error when M is singular or its estimated rcond is below
    /// [`RCOND_MIN`]. On error `f` is left unchanged.
    pub fn solve(&mut self, m_upper: &[f64], f: &mut [f64]) -> Result<(), LinearError> {
        let n = self.n;
        let packed = n * (n + 1) / 2;
        debug_assert!(
            m_upper.len() == packed && f.len() == n,
            "MassSolver::solve: dimension {n} needs {packed} and {n} entries, got {} and {}",
            m_upper.len(),
            f.len()
        );
        if m_upper.len() != packed || f.len() != n {
            return Err(LinearError::Singular);
        }
        if n == 0 {
            return Ok(());
        }
        if !all_finite(m_upper) || !all_finite(f) {
            return Err(LinearError::Singular);
        }
        let factor = if factor_packed(m_upper, n, &mut self.u, &mut self.inv_diag) {
            Factor::Chol
        } else {
            let mut m = DMatrix::zeros(n, n);
            let mut k = 0;
            for i in 0..n {
                for j in i..n {
                    m[(i, j)] = m_upper[k];
                    m[(j, i)] = m_upper[k];
                    k += 1;
                }
            }
            let lu = LU::new(m);
            if !lu.is_invertible() {
                return Err(LinearError::Singular);
            }
            Factor::Lu(lu)
        };
        self.check_and_solve(&factor, m_upper, f)
    }

    /// Solves with the factorization in place of `b`; false when LU finds it singular.
    fn apply(&self, factor: &Factor, b: &mut [f64]) -> bool {
        match factor {
            Factor::Chol => {
                factor_solve(&self.u, &self.inv_diag, self.n, b);
                true
            }
            Factor::Lu(lu) => {
                let mut v = DVector::from_column_slice(b);
                let ok = lu.solve_mut(&mut v);
                b.copy_from_slice(v.as_slice());
                ok
            }
        }
    }

    fn check_and_solve(
        &mut self,
        factor: &Factor,
        m_upper: &[f64],
        f: &mut [f64],
    ) -> Result<(), LinearError> {
        let screened = match factor {
            Factor::Chol => {
                // The pivots are D[i] = 1 / inv_diag[i]: the ratio is the same.
                let (lo, hi) = self
                    .inv_diag
                    .iter()
                    .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &r| {
                        (lo.min(r), hi.max(r))
                    });
                let screen = lo / hi;
                (screen >= SCREEN_RCOND).then_some(screen)
            }
            Factor::Lu(_) => None,
        };
        let rcond = match screened {
            Some(screen) => screen,
            None => {
                let inv_norm = self.inverse_norm1(factor).ok_or(LinearError::Singular)?;
                1.0 / (norm1_packed(m_upper, self.n) * inv_norm)
            }
        };
        if !rcond.is_finite() || rcond == 0.0 {
            return Err(LinearError::Singular);
        }
        if rcond < RCOND_MIN {
            return Err(LinearError::IllConditioned { rcond });
        }
        let mut x = std::mem::take(&mut self.x);
        x.copy_from_slice(f);
        let ok = self.apply(factor, &mut x) && all_finite(&x);
        if ok {
            f.copy_from_slice(&x);
            self.last_rcond = Some(rcond);
        }
        self.x = x;
        if ok {
            Ok(())
        } else {
            Err(LinearError::Singular)
        }
    }

    /// Hager's estimate of ‖M⁻¹‖₁ (M symmetric, so M⁻ᵀ = M⁻¹ and one factorization serves).
    fn inverse_norm1(&mut self, factor: &Factor) -> Option<f64> {
        let n = self.n;
        let mut x = std::mem::take(&mut self.x);
        let mut z = std::mem::take(&mut self.z);
        let est = self.hager(factor, &mut x, &mut z, n);
        self.x = x;
        self.z = z;
        est
    }

    fn hager(&self, factor: &Factor, x: &mut [f64], z: &mut [f64], n: usize) -> Option<f64> {
        x.fill(1.0 / n as f64);
        let mut est = 0.0_f64;
        let mut j_prev: Option<usize> = None;
        for _ in 0..5 {
            if !self.apply(factor, x) {
                return None;
            }
            let y_norm: f64 = x.iter().map(|v| v.abs()).sum();
            if j_prev.is_some() && y_norm <= est {
                break;
            }
            est = y_norm;
            for (zi, yi) in z.iter_mut().zip(x.iter()) {
                *zi = if *yi >= 0.0 { 1.0 } else { -1.0 };
            }
            if !self.apply(factor, z) {
                return None;
            }
            let j = (0..n)
                .max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
                .unwrap_or(0);
            // The previous x was e_{j_prev}, so zᵀx = z[j_prev]: no ascent direction left.
            if let Some(jp) = j_prev {
                if z[j].abs() <= z[jp] {
                    break;
                }
            }
            x.fill(0.0);
            x[j] = 1.0;
            j_prev = Some(j);
        }
        // Higham's alternating vector catches matrices that fool the basic iteration.
        for (i, xi) in x.iter_mut().enumerate() {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let ramp = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            *xi = sign * (1.0 + ramp);
        }
        if !self.apply(factor, x) {
            return None;
        }
        let alt = 2.0 * x.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * n as f64);
        Some(est.max(alt))
    }
}

/// Whether every entry is finite; without an early exit, so that it compiles to a few vector
/// instructions (it runs at every solve).
fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// The factorization `M = UᵀDU` (U unit upper triangular, D diagonal) of the packed upper
/// triangle into `u` (the same packed layout; its diagonal holds the pivots D) and the
/// pivots' reciprocals into `inv_diag`. False when M is not (numerically) positive definite.
///
/// Row k of what is left of M is the pivot d and the row r; the rest is updated by the outer
/// product `W[i][j] -= (r_i/d)·r_j` for `k < i <= j`, one contiguous `axpy` per row i, and
/// row k of U is r/d. Unlike `UᵀU` with U's diagonal √d, no square root lies on the chain
/// of dependent pivots (one division each), which is most of the latency at these sizes.
/// The sizes of mechanical models get a copy compiled for their fixed n, whose loops the
/// compiler unrolls.
fn factor_packed(m_upper: &[f64], n: usize, u: &mut [f64], inv_diag: &mut [f64]) -> bool {
    macro_rules! fixed {
        ($($k:literal)*) => {
            match n {
                $($k => ldl_packed::<$k>(m_upper, u, inv_diag),)*
                _ => ldl_packed_dyn(m_upper, n, u, inv_diag),
            }
        };
    }
    fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20)
}

/// A square work array on a cache-line boundary.
#[repr(C, align(64))]
struct Aligned<const N: usize>([[f64; N]; N]);

/// [`ldl_packed_dyn`] for a fixed n, on a square array: every index is then provably in
/// bounds and every loop bound a constant, so the compiler drops the checks and unrolls.
fn ldl_packed<const N: usize>(m_upper: &[f64], u: &mut [f64], inv_diag: &mut [f64]) -> bool {
    let (Some(m_upper), Some(u), Some(inv_diag)) = (
        m_upper.get(..N * (N + 1) / 2),
        u.get_mut(..N * (N + 1) / 2),
        inv_diag.get_mut(..N),
    ) else {
        return false;
    };
    // On a cache-line boundary: where the stack put it decided the speed of the row updates
    // (vector loads and stores that straddle two lines), so the same binary ran 50 % slower
    // in one process than in the next.
    let mut cell = Aligned([[0.0_f64; N]; N]);
    let w = &mut cell.0;
    let mut at = 0;
    for (i, wi) in w.iter_mut().enumerate() {
        wi[i..].copy_from_slice(&m_upper[at..at + N - i]);
        at += N - i;
    }
    for k in 0..N {
        let d = w[k][k];
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let r = 1.0 / d;
        inv_diag[k] = r;
        let row = w[k];
        for i in k + 1..N {
            let a = row[i] * r;
            for j in i..N {
                w[i][j] -= a * row[j];
            }
        }
        for j in k + 1..N {
            w[k][j] = row[j] * r;
        }
    }
    let mut at = 0;
    for (i, wi) in w.iter().enumerate() {
        u[at..at + N - i].copy_from_slice(&wi[i..]);
        at += N - i;
    }
    true
}

#[inline(always)]
fn ldl_packed_dyn(m_upper: &[f64], n: usize, u: &mut [f64], inv_diag: &mut [f64]) -> bool {
    u.copy_from_slice(m_upper);
    let mut start = 0;
    for (k, inv) in inv_diag.iter_mut().enumerate().take(n) {
        let len = n - k;
        let (done, rest) = u.split_at_mut(start + len);
        let row = &mut done[start..];
        let d = row[0];
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let r = 1.0 / d;
        *inv = r;
        // Rows k+1.. of the remainder, each starting at its diagonal. Index loops over
        // equal-length slices: fewer instructions than iterator adaptors at these lengths.
        let mut at = 0;
        for i in 1..len {
            let a = row[i] * r;
            let m = len - i;
            let (target, src) = (&mut rest[at..at + m], &row[i..i + m]);
            for j in 0..m {
                target[j] -= a * src[j];
            }
            at += m;
        }
        for v in &mut row[1..] {
            *v *= r;
        }
        start += len;
    }
    true
}

/// Solves `UᵀDU x = b` in place (`u` packed by rows, as [`factor_packed`] leaves it).
fn factor_solve(u: &[f64], inv_diag: &[f64], n: usize, b: &mut [f64]) {
    macro_rules! fixed {
        ($($k:literal)*) => {
            match n {
                $($k => ldl_solve::<$k>(u, inv_diag, b),)*
                _ => ldl_solve_dyn(u, inv_diag, n, b),
            }
        };
    }
    fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20)
}

fn ldl_solve<const N: usize>(u: &[f64], inv_diag: &[f64], b: &mut [f64]) {
    ldl_solve_dyn(u, inv_diag, N, b)
}

#[inline(always)]
fn ldl_solve_dyn(u: &[f64], inv_diag: &[f64], n: usize, b: &mut [f64]) {
    // Uᵀ z = b, by columns of Uᵀ (rows of U): contiguous.
    let mut start = 0;
    for k in 0..n {
        let len = n - k;
        let row = &u[start..start + len];
        let z = b[k];
        let (tail, urow) = (&mut b[k + 1..n], &row[1..len]);
        for j in 0..len - 1 {
            tail[j] -= urow[j] * z;
        }
        start += len;
    }
    // D w = z, then U x = w, by rows of U: contiguous dot products.
    for k in (0..n).rev() {
        let len = n - k;
        start -= len;
        let row = &u[start..start + len];
        let (urow, tail) = (&row[1..len], &b[k + 1..n]);
        let mut dot = 0.0;
        for j in 0..len - 1 {
            dot += urow[j] * tail[j];
        }
        b[k] = b[k] * inv_diag[k] - dot;
    }
}

/// The 1-norm (largest column sum of magnitudes) of the symmetric matrix from its packed
/// upper triangle.
fn norm1_packed(m_upper: &[f64], n: usize) -> f64 {
    let row_start = |i: usize| i * n - i * i.saturating_sub(1) / 2;
    (0..n)
        .map(|j| {
            (0..n)
                .map(|i| {
                    let (a, b) = if i <= j { (i, j) } else { (j, i) };
                    m_upper[row_start(a) + (b - a)].abs()
                })
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}
