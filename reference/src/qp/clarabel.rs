//! Clarabel, the independent interior-point solver. The only module that
//! touches the `clarabel` crate.
//!
//! A general problem `min ½ xᵀ P x + qᵀ x  s.t.  A_eq x = b_eq,  G x ≤ h` is
//! passed to Clarabel as `[A_eq; G] x + s = [b_eq; h]`, s ∈ {0}ᵖ × ℝ₊ʳ.

use super::{active_set_of, Bound, BoxQp, BoxQpSolver, QpSolution, QpStatus};
use ::clarabel::algebra::CscMatrix;
use ::clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

/// Clarabel's answer to a general problem.
#[derive(Clone, Debug)]
pub struct ConicSolution {
    /// Primal solution.
    pub x: DVector<f64>,
    /// Interior-point iterations.
    pub iterations: usize,
}

/// Why Clarabel gave no solution.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("Clarabel did not solve the problem: {0}")]
pub struct ClarabelError(pub String);

/// Tolerances tight enough to compare with an exact active-set solution.
const TOLERANCE: f64 = 1e-12;

fn csc(m: &DMatrix<f64>, upper_triangle_only: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..cols {
        for i in 0..rows {
            if upper_triangle_only && i > j {
                break;
            }
            let v = m[(i, j)];
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Solve `min ½ xᵀ P x + qᵀ x s.t. A_eq x = b_eq, G x ≤ h` (P symmetric PSD; may be zero: an LP).
pub fn solve_conic(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a_eq: &DMatrix<f64>,
    b_eq: &DVector<f64>,
    g: &DMatrix<f64>,
    h: &DVector<f64>,
) -> Result<ConicSolution, ClarabelError> {
    let n = q.len();
    let (p_eq, r) = (a_eq.nrows(), g.nrows());
    let mut a = DMatrix::zeros(p_eq + r, n);
    a.rows_mut(0, p_eq).copy_from(a_eq);
    a.rows_mut(p_eq, r).copy_from(g);
    let mut b: Vec<f64> = b_eq.iter().copied().collect();
    b.extend(h.iter().copied());
    let mut cones = Vec::new();
    if p_eq > 0 {
        cones.push(SupportedConeT::ZeroConeT(p_eq));
    }
    if r > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(r));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(400)
        .tol_gap_abs(TOLERANCE)
        .tol_gap_rel(TOLERANCE)
        .tol_feas(TOLERANCE)
        .tol_ktratio(1e-9)
        .iterative_refinement_reltol(1e-15)
        .iterative_refinement_abstol(1e-15)
        .iterative_refinement_max_iter(30)
        .build()
        .map_err(|e| ClarabelError(e.to_string()))?;
    let q_vec: Vec<f64> = q.iter().copied().collect();
    let mut solver =
        DefaultSolver::new(&csc(p, true), &q_vec, &csc(&a, false), &b, &cones, settings)
            .map_err(|e| ClarabelError(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(ConicSolution {
            x: DVector::from_vec(solver.solution.x.clone()),
            iterations: solver.solution.iterations as usize,
        }),
        other => Err(ClarabelError(format!("{other:?}"))),
    }
}

/// Clarabel as a [`BoxQpSolver`] (the warm start is ignored: interior-point methods do not use one).
#[derive(Clone, Copy, Debug, Default)]
pub struct ClarabelSolver;

impl BoxQpSolver for ClarabelSolver {
    type Error = ClarabelError;

    /// The box is mapped to [-1, 1] first (U = c + r ∘ Ũ, c the centre, r the
    /// half-widths): a centred, unit-scaled problem lets the interior-point
    /// method reach a far smaller relative error on tensions of hundreds of newtons.
    fn solve_box_qp(
        &mut self,
        qp: &BoxQp,
        _warm_start: Option<&[Bound]>,
    ) -> Result<QpSolution, ClarabelError> {
        let n = qp.size();
        let centre = (&qp.lower + &qp.upper) * 0.5;
        let half = (&qp.upper - &qp.lower) * 0.5;
        let scaled_h = DMatrix::from_fn(n, n, |i, j| half[i] * qp.hessian[(i, j)] * half[j]);
        let scaled_d = (&qp.hessian * &centre + &qp.gradient).component_mul(&half);
        let mut g = DMatrix::zeros(2 * n, n);
        let mut h = DVector::zeros(2 * n);
        for i in 0..n {
            g[(i, i)] = 1.0;
            h[i] = 1.0;
            g[(n + i, i)] = -1.0;
            h[n + i] = 1.0;
        }
        let none = DMatrix::zeros(0, n);
        let sol = solve_conic(&scaled_h, &scaled_d, &none, &DVector::zeros(0), &g, &h)?;
        let x = (&centre + sol.x.component_mul(&half)).zip_zip_map(
            &qp.lower,
            &qp.upper,
            |x, lo, hi| x.clamp(lo, hi),
        );
        Ok(QpSolution {
            active_set: active_set_of(qp, &x),
            x,
            iterations: sol.iterations,
            status: QpStatus::Optimal,
        })
    }
}
