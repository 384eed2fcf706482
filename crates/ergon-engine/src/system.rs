//! The compiled equations of motion as an [`OdeSystem`]: one call of the compiled program
//! gives `M` and `f`, a mass-matrix solve gives `q''`.

use ergon_solve::{LinearError, MassSolver, OdeSystem, SystemError};
use ergon_tape::Evaluate;

use crate::lower::Disc;

/// First-order form of `M(q, q', t)·q'' = f(q, q', t)`: the state is `[q, q']`.
pub struct MechSystem {
    n: usize,
    eval: Box<dyn Evaluate>,
    inputs: Vec<f64>,
    outputs: Vec<f64>,
    solver: MassSolver,
    discs: Vec<Disc>,
    /// Index of the first parameter input; modes follow the parameters.
    mode_base: usize,
    n_mass: usize,
    names: Vec<String>,
    /// Evaluations of the compiled right-hand side.
    pub evals: u64,
}

impl MechSystem {
    /// `eval` computes `[M upper triangle, f, guards]` from `[t, q, q', params, modes]`.
    pub fn new(
        names: Vec<String>,
        eval: Box<dyn Evaluate>,
        params: &[f64],
        discs: Vec<Disc>,
    ) -> Self {
        let n = names.len();
        let mode_base = 1 + 2 * n + params.len();
        let mut inputs = vec![0.0; mode_base + discs.len()];
        inputs[1 + 2 * n..mode_base].copy_from_slice(params);
        let n_mass = n * (n + 1) / 2;
        let outputs = vec![0.0; n_mass + n + discs.len()];
        MechSystem {
            n,
            eval,
            inputs,
            outputs,
            solver: MassSolver::new(n),
            discs,
            mode_base,
            n_mass,
            names,
            evals: 0,
        }
    }

    fn run(&mut self, t: f64, y: &[f64]) {
        self.inputs[0] = t;
        self.inputs[1..1 + 2 * self.n].copy_from_slice(y);
        self.eval.eval(&self.inputs, &mut self.outputs);
        self.evals += 1;
    }

    /// The current modes of the frozen discontinuities.
    pub fn modes(&self) -> &[f64] {
        &self.inputs[self.mode_base..]
    }

    /// Describe the `i`-th guard, for messages.
    pub fn guard_name(&self, i: usize) -> &str {
        &self.discs[i].what
    }

    /// The mass matrix at a state (upper triangle, row-major packed), for diagnostics.
    pub fn mass_upper(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        self.run(t, y);
        self.outputs[..self.n_mass].to_vec()
    }
}

impl MechSystem {
    /// Name the first non-finite entry of M or f, so the user learns which equation broke.
    fn check_finite(&self) -> Result<(), SystemError> {
        let n = self.n;
        if let Some(k) = self.outputs[..self.n_mass]
            .iter()
            .position(|x| !x.is_finite())
        {
            // Row-major packed upper triangle: find (i, j) of entry k.
            let (mut i, mut start) = (0, 0);
            while start + (n - i) <= k {
                start += n - i;
                i += 1;
            }
            let j = i + (k - start);
            return Err(SystemError {
                message: format!(
                    "the mass matrix entry M[{}, {}] is {}",
                    self.names[i], self.names[j], self.outputs[k]
                ),
            });
        }
        let f = &self.outputs[self.n_mass..self.n_mass + n];
        if let Some(i) = f.iter().position(|x| !x.is_finite()) {
            return Err(SystemError {
                message: format!(
                    "the right-hand side of the equation of `{}` (forces and velocity terms) is {}",
                    self.names[i], f[i]
                ),
            });
        }
        Ok(())
    }
}

impl OdeSystem for MechSystem {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SystemError> {
        let n = self.n;
        self.run(t, y);
        dy[..n].copy_from_slice(&y[n..]);
        dy[n..].copy_from_slice(&self.outputs[self.n_mass..self.n_mass + n]);
        self.check_finite()?;
        self.solver.solve(&self.outputs[..self.n_mass], &mut dy[n..]).map_err(|e| SystemError {
            message: match e {
                LinearError::Singular => "the mass matrix is singular".to_string(),
                LinearError::IllConditioned { rcond } => {
                    format!("the mass matrix is badly conditioned (reciprocal condition number {rcond:.1e})")
                }
            },
        })
    }

    fn n_guards(&self) -> usize {
        self.discs.len()
    }

    fn guards(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SystemError> {
        self.run(t, y);
        let base = self.n_mass + self.n;
        for (i, d) in self.discs.iter().enumerate() {
            g[i] = d
                .kind
                .distance(self.inputs[self.mode_base + i], self.outputs[base + i]);
        }
        Ok(())
    }

    fn update_modes(&mut self, t: f64, y: &[f64]) -> Result<(), SystemError> {
        // A guard may depend on the modes of terms nested inside it, so settle them in turn.
        let base = self.n_mass + self.n;
        for _ in 0..=self.discs.len().min(8) {
            self.run(t, y);
            let mut changed = false;
            for (i, d) in self.discs.iter().enumerate() {
                let m = d.kind.mode_of(self.outputs[base + i]);
                if self.inputs[self.mode_base + i] != m {
                    self.inputs[self.mode_base + i] = m;
                    changed = true;
                }
            }
            if !changed {
                return Ok(());
            }
        }
        Ok(())
    }
}
