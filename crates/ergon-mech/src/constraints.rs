//! Holonomic constraints `g(q, t) = 0`: Lagrange's equations of the first kind,
//! `M·q'' + Gᵀ·λ = f` with `G·q'' = γ`.
//!
//! `G = ∂g/∂q` is differentiated coordinate by coordinate on the DAG. Differentiating
//! `g = 0` twice along the motion gives `G·q'' + d/dt|_{q''=0}(ġ) = 0`, where
//! `ġ = G·q' + ∂g/∂t`; so `γ = −d/dt|_{q''=0}(ġ) = −(∂(G·q')/∂q·q' + 2·∂G/∂t·q' + ∂²g/∂t²)`,
//! computed as two total time derivatives, the second with the accelerations set to zero (as
//! the velocity terms of `f` are), which never forms `∂(G·q')/∂q` as a matrix.

use ergon_sym::{ExprId, Pool, TimeDerivative};

use crate::Coordinate;

/// The constraint part of the equations of motion.
#[derive(Clone, Debug)]
pub struct ConstraintEquations {
    /// The residuals `g` (one per constraint), as given.
    pub residuals: Vec<ExprId>,
    /// `G = ∂g/∂q`, one row per constraint, one column per coordinate.
    pub jacobian: Vec<Vec<ExprId>>,
    /// `ġ = G·q' + ∂g/∂t`: zero on the manifold of consistent velocities.
    pub velocity: Vec<ExprId>,
    /// `γ` with `G·q'' = γ`.
    pub gamma: Vec<ExprId>,
}

impl ConstraintEquations {
    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.residuals.len()
    }

    /// True when there are no constraints.
    pub fn is_empty(&self) -> bool {
        self.residuals.is_empty()
    }
}

/// `G`, `ġ` and `γ` of the constraints `g = 0` on `coords`.
pub fn derive_constraints(
    pool: &mut Pool,
    time: ExprId,
    coords: &[Coordinate],
    residuals: &[ExprId],
) -> ConstraintEquations {
    let zero = pool.zero();
    let mut dt = TimeDerivative::new(
        time,
        coords.iter().flat_map(|c| [(c.q, c.qd), (c.qd, c.qdd)]),
    );
    let mut dt0 = TimeDerivative::new(
        time,
        coords.iter().flat_map(|c| [(c.q, c.qd), (c.qd, zero)]),
    );
    let jacobian = residuals
        .iter()
        .map(|&g| coords.iter().map(|c| pool.diff(g, c.q)).collect())
        .collect();
    let velocity: Vec<ExprId> = residuals.iter().map(|&g| dt.apply(pool, g)).collect();
    let gamma = velocity
        .iter()
        .map(|&v| {
            let d = dt0.apply(pool, v);
            pool.neg(d)
        })
        .collect();
    ConstraintEquations {
        residuals: residuals.to_vec(),
        jacobian,
        velocity,
        gamma,
    }
}
