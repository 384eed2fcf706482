//! Solving M(q, t)·x = f for the symmetric mass matrix at every right-hand-side evaluation.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, LU};

/// Below this reciprocal condition number the solution is refused as meaningless.
pub const RCOND_MIN: f64 = 1e-13;

/// On the Cholesky path, Hager's estimator runs only when the pivot screen
/// (min Lᵢᵢ / max Lᵢᵢ)², an upper bound of the 2-norm rcond, falls below this. The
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

enum Factor {
    Chol(Cholesky<f64, Dyn>),
    Lu(LU<f64, Dyn, Dyn>),
}

impl Factor {
    fn solve(&self, b: &mut DVector<f64>) -> bool {
        match self {
            Factor::Chol(c) => {
                c.solve_mut(b);
                true
            }
            Factor::Lu(l) => l.solve_mut(b),
        }
    }
}

/// A preallocated solver for one dimension n. On the SPD path (Cholesky) a solve allocates
/// nothing: the matrix buffer is handed to nalgebra and recovered with `Cholesky::unpack`.
/// A matrix that is not positive definite falls back to LU with partial pivoting, which
/// allocates a fresh buffer.
///
/// The condition check uses Hager's 1-norm estimator of ‖M⁻¹‖₁ (with Higham's extra test
/// vector), run on the factorization already computed; being a lower bound of ‖M⁻¹‖₁, it can
/// only over-estimate rcond, by at most a small factor in practice.
pub struct MassSolver {
    n: usize,
    buf: DMatrix<f64>,
    x: DVector<f64>,
    z: DVector<f64>,
    last_rcond: Option<f64>,
}

impl MassSolver {
    /// A solver for n×n mass matrices.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            buf: DMatrix::zeros(n, n),
            x: DVector::zeros(n),
            z: DVector::zeros(n),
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
        if m_upper.iter().chain(f.iter()).any(|v| !v.is_finite()) {
            return Err(LinearError::Singular);
        }
        let mut mat = std::mem::replace(&mut self.buf, DMatrix::zeros(0, 0));
        if mat.nrows() != n {
            mat = DMatrix::zeros(n, n);
        }
        let norm1 = fill(&mut mat, m_upper, n);
        let factor = match Cholesky::new(mat) {
            Some(c) => Factor::Chol(c),
            None => {
                let mut m = DMatrix::zeros(n, n);
                fill(&mut m, m_upper, n);
                let lu = LU::new(m);
                if !lu.is_invertible() {
                    return Err(LinearError::Singular);
                }
                Factor::Lu(lu)
            }
        };
        let result = self.check_and_solve(&factor, norm1, f);
        if let Factor::Chol(c) = factor {
            self.buf = c.unpack_dirty();
        }
        result
    }

    fn check_and_solve(
        &mut self,
        factor: &Factor,
        norm1: f64,
        f: &mut [f64],
    ) -> Result<(), LinearError> {
        let screened = match factor {
            Factor::Chol(c) => {
                let l = c.l_dirty();
                let (lo, hi) = (0..self.n).fold((f64::INFINITY, 0.0_f64), |(lo, hi), i| {
                    (lo.min(l[(i, i)]), hi.max(l[(i, i)]))
                });
                let screen = (lo / hi).powi(2);
                (screen >= SCREEN_RCOND).then_some(screen)
            }
            Factor::Lu(_) => None,
        };
        let rcond = match screened {
            Some(screen) => screen,
            None => {
                let inv_norm = self.inverse_norm1(factor).ok_or(LinearError::Singular)?;
                1.0 / (norm1 * inv_norm)
            }
        };
        if !rcond.is_finite() || rcond == 0.0 {
            return Err(LinearError::Singular);
        }
        if rcond < RCOND_MIN {
            return Err(LinearError::IllConditioned { rcond });
        }
        self.x.as_mut_slice().copy_from_slice(f);
        if !factor.solve(&mut self.x) || self.x.iter().any(|v| !v.is_finite()) {
            return Err(LinearError::Singular);
        }
        f.copy_from_slice(self.x.as_slice());
        self.last_rcond = Some(rcond);
        Ok(())
    }

    /// Hager's estimate of ‖M⁻¹‖₁ (M symmetric, so M⁻ᵀ = M⁻¹ and one factorization serves).
    fn inverse_norm1(&mut self, factor: &Factor) -> Option<f64> {
        let n = self.n;
        self.x.fill(1.0 / n as f64);
        let mut est = 0.0_f64;
        let mut j_prev: Option<usize> = None;
        for _ in 0..5 {
            if !factor.solve(&mut self.x) {
                return None;
            }
            let y_norm: f64 = self.x.iter().map(|v| v.abs()).sum();
            if j_prev.is_some() && y_norm <= est {
                break;
            }
            est = y_norm;
            for (zi, yi) in self.z.iter_mut().zip(self.x.iter()) {
                *zi = if *yi >= 0.0 { 1.0 } else { -1.0 };
            }
            if !factor.solve(&mut self.z) {
                return None;
            }
            let j = self.z.iamax();
            // The previous x was e_{j_prev}, so zᵀx = z[j_prev]: no ascent direction left.
            if let Some(jp) = j_prev {
                if self.z[j].abs() <= self.z[jp] {
                    break;
                }
            }
            self.x.fill(0.0);
            self.x[j] = 1.0;
            j_prev = Some(j);
        }
        // Higham's alternating vector catches matrices that fool the basic iteration.
        for i in 0..n {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let ramp = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            self.x[i] = sign * (1.0 + ramp);
        }
        if !factor.solve(&mut self.x) {
            return None;
        }
        let alt = 2.0 * self.x.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * n as f64);
        Some(est.max(alt))
    }
}

/// Fills the full symmetric matrix from the packed upper triangle; returns its 1-norm.
fn fill(mat: &mut DMatrix<f64>, m_upper: &[f64], n: usize) -> f64 {
    let mut k = 0;
    for i in 0..n {
        for j in i..n {
            mat[(i, j)] = m_upper[k];
            mat[(j, i)] = m_upper[k];
            k += 1;
        }
    }
    (0..n)
        .map(|j| mat.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
