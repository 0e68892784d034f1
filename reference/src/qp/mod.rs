//! The box-constrained QP of eq. (11) and the solvers for it.
//!
//! ```text
//! min ½ Uᵀ H U + dᵀ U    s.t.  lower ≤ U ≤ upper,      H symmetric positive definite
//! ```
//!
//! Optimality (KKT) for this problem: with g = H U + d,
//! g_i = 0 where lower_i < U_i < upper_i, g_i ≥ 0 where U_i = lower_i and
//! g_i ≤ 0 where U_i = upper_i (the multipliers of the active bounds are ±g_i).
//!
//! Two solvers implement [`BoxQpSolver`]: the primal active-set method of
//! the paper's appendix ([`active_set`]), which the generated code mirrors,
//! and Clarabel (`clarabel`, with the feature of that name), an
//! interior-point solver kept as an independent check.

pub mod active_set;
pub mod cholesky;
#[cfg(feature = "clarabel")]
pub mod clarabel;

use nalgebra::{DMatrix, DVector};

/// min ½ Uᵀ H U + dᵀ U s.t. lower ≤ U ≤ upper.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxQp {
    /// H (symmetric positive definite).
    pub hessian: DMatrix<f64>,
    /// d.
    pub gradient: DVector<f64>,
    /// Lower bounds.
    pub lower: DVector<f64>,
    /// Upper bounds.
    pub upper: DVector<f64>,
}

impl BoxQp {
    /// Number of variables.
    pub fn size(&self) -> usize {
        self.gradient.len()
    }

    /// ½ Uᵀ H U + dᵀ U.
    pub fn objective(&self, u: &DVector<f64>) -> f64 {
        0.5 * u.dot(&(&self.hessian * u)) + self.gradient.dot(u)
    }

    /// Scale for relative tolerances: max(‖d‖∞, ‖H‖∞ ‖U‖∞, 1).
    pub fn scale(&self, u: &DVector<f64>) -> f64 {
        let h_norm = self
            .hessian
            .row_iter()
            .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        self.gradient.amax().max(h_norm * u.amax()).max(1.0)
    }

    /// Largest violation of the KKT conditions at `u`, relative to [`BoxQp::scale`].
    ///
    /// A variable within `bound_tol` (relative to the bound's magnitude) of a
    /// bound counts as on it.
    pub fn kkt_residual(&self, u: &DVector<f64>) -> f64 {
        let g = &self.hessian * u + &self.gradient;
        let mut worst: f64 = 0.0;
        for i in 0..self.size() {
            let (lo, hi, x) = (self.lower[i], self.upper[i], u[i]);
            let tol = 1e-12 * lo.abs().max(hi.abs()).max(1.0);
            let primal = (lo - x).max(x - hi).max(0.0);
            let dual = if (x - lo).abs() <= tol {
                (-g[i]).max(0.0)
            } else if (x - hi).abs() <= tol {
                g[i].max(0.0)
            } else {
                g[i].abs()
            };
            worst = worst.max(primal).max(dual);
        }
        worst / self.scale(u)
    }
}

// One definition for the reference, the simulator and the generated modules.
pub use cdpr_types::{Bound, QpStatus};

/// A solver's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct QpSolution {
    /// The solution (always inside the bounds).
    pub x: DVector<f64>,
    /// Active set at the solution.
    pub active_set: Vec<Bound>,
    /// Iterations used.
    pub iterations: usize,
    /// How it ended.
    pub status: QpStatus,
}

/// A solver of [`BoxQp`].
pub trait BoxQpSolver {
    /// Why the solver gave no answer at all (an external solver's failure;
    /// a status of [`QpSolution`] is an answer).
    type Error;

    /// Solve `qp`, optionally starting from the active set of a previous solve.
    fn solve_box_qp(
        &mut self,
        qp: &BoxQp,
        warm_start: Option<&[Bound]>,
    ) -> Result<QpSolution, Self::Error>;
}

/// The active set of `x` (bounds within a relative 1e-12 count as active).
pub fn active_set_of(qp: &BoxQp, x: &DVector<f64>) -> Vec<Bound> {
    (0..qp.size())
        .map(|i| {
            let tol = 1e-12 * qp.lower[i].abs().max(qp.upper[i].abs()).max(1.0);
            if x[i] - qp.lower[i] <= tol {
                Bound::Lower
            } else if qp.upper[i] - x[i] <= tol {
                Bound::Upper
            } else {
                Bound::Free
            }
        })
        .collect()
}
