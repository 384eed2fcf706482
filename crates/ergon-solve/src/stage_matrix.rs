//! The iteration matrix (1/(hγ))·I − J of a Rosenbrock step: one LU factorization per step
//! size, shared by every stage of the step.

use nalgebra::{DMatrix, DVector, Dyn, LU};

/// An LU factorization of (1/(hγ))·I − J for the Jacobian J of the step's start point.
pub(crate) struct StageMatrix {
    n: usize,
    lu: Option<LU<f64, Dyn, Dyn>>,
    /// The hγ the factorization belongs to; NaN when there is none.
    hg: f64,
    rhs: DVector<f64>,
    /// Factorizations made.
    pub factorizations: u64,
}

impl StageMatrix {
    /// An empty factorization for dimension n.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            lu: None,
            hg: f64::NAN,
            rhs: DVector::zeros(n),
            factorizations: 0,
        }
    }

    /// Forgets the factorization (the Jacobian changed).
    pub fn invalidate(&mut self) {
        self.lu = None;
        self.hg = f64::NAN;
    }

    /// Factors (1/hg)·I − J for the row-major `jac`, unless the factorization for this hg is
    /// already held (a step retaken with the same size, as switch location does). Returns
    /// false when the matrix is singular or not finite.
    pub fn factor(&mut self, jac: &[f64], hg: f64) -> bool {
        if self.lu.is_some() && self.hg == hg {
            return true;
        }
        let n = self.n;
        let inv = 1.0 / hg;
        // LU::new consumes its matrix, so each factorization builds a fresh n×n buffer; at
        // the sizes of mechanical models this is small next to the O(n³) elimination.
        let m = DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j { inv } else { 0.0 };
            d - jac[i * n + j]
        });
        self.factorizations += 1;
        if m.iter().any(|v| !v.is_finite()) {
            self.invalidate();
            return false;
        }
        let lu = LU::new(m);
        if !lu.is_invertible() {
            self.invalidate();
            return false;
        }
        self.lu = Some(lu);
        self.hg = hg;
        true
    }

    /// Overwrites `b` with the solution x of ((1/hg)·I − J)·x = b for the held factorization.
    /// Returns false when there is none or the solve failed.
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        let Some(lu) = self.lu.as_ref() else {
            return false;
        };
        self.rhs.as_mut_slice().copy_from_slice(b);
        if !lu.solve_mut(&mut self.rhs) {
            return false;
        }
        b.copy_from_slice(self.rhs.as_slice());
        true
    }
}

#[cfg(test)]
mod tests {
    use super::StageMatrix;

    #[test]
    fn solves_the_shifted_system_and_reuses_the_factorization() {
        // J = [[-2, 1], [0, -3]], hg = 0.5: the matrix is [[4, -1], [0, 5]].
        let jac = [-2.0, 1.0, 0.0, -3.0];
        let mut m = StageMatrix::new(2);
        assert!(m.factor(&jac, 0.5));
        let mut b = [3.0, 10.0];
        assert!(m.solve(&mut b));
        assert!((b[1] - 2.0).abs() < 1e-15);
        assert!((b[0] - 1.25).abs() < 1e-15);
        assert!(m.factor(&jac, 0.5));
        assert_eq!(m.factorizations, 1);
        assert!(m.factor(&jac, 0.25));
        assert_eq!(m.factorizations, 2);
    }

    #[test]
    fn reports_a_singular_matrix() {
        // 1/hg = 1 and J = I make the matrix zero.
        let jac = [1.0, 0.0, 0.0, 1.0];
        let mut m = StageMatrix::new(2);
        assert!(!m.factor(&jac, 1.0));
        let mut b = [1.0, 1.0];
        assert!(!m.solve(&mut b));
    }
}
