//! A dense two-phase simplex for the small linear programs of tension
//! distribution (at most a few dozen variables).
//!
//! ```text
//! min cᵀ x   s.t.   A x = b,   x ≥ 0
//! ```
//!
//! Phase 1 minimises the sum of one artificial variable per row (rows with
//! b_i < 0 negated first); a positive optimum means A x = b, x ≥ 0 has no
//! solution. Phase 2 starts from that basis and minimises cᵀ x over the
//! original columns only. Pivots follow Bland's rule (the lowest-index
//! improving column, ties in the ratio test by the lowest basic index), which
//! cannot cycle, so the number of pivots is finite; [`solve`] also caps it.
//!
//! It lets the generator check a description (the holding margin of
//! `crate::distribution`) without an interior-point solver in a firmware's
//! build tree; Clarabel checks it in the tests.
//!
//! ```
//! use cdpr_reference::linear_program::solve;
//! use nalgebra::{DMatrix, DVector};
//! // min −x₀ − x₁  s.t.  x₀ + 2 x₁ + x₂ = 4,  3 x₀ + x₁ + x₃ = 6
//! let x = solve(
//!     &DMatrix::from_row_slice(2, 4, &[1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0]),
//!     &DVector::from_vec(vec![4.0, 6.0]),
//!     &DVector::from_vec(vec![-1.0, -1.0, 0.0, 0.0]),
//! )
//! .unwrap();
//! assert!((x[0] - 1.6).abs() < 1e-12 && (x[1] - 1.2).abs() < 1e-12);
//! ```

use nalgebra::{DMatrix, DVector};

/// Why [`solve`] has no solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LpError {
    /// A x = b, x ≥ 0 has no solution.
    #[error("the constraints have no solution with x ≥ 0")]
    Infeasible,
    /// cᵀ x is unbounded below on the feasible set.
    #[error("the objective is unbounded below")]
    Unbounded,
    /// More pivots than the cap (not expected: Bland's rule terminates).
    #[error("the simplex did not finish within its pivot budget")]
    PivotLimit,
}

/// A pivot element or reduced cost smaller than this (relative to the
/// scaled tableau, whose entries are O(1)) counts as zero.
const PIVOT_TOLERANCE: f64 = 1e-11;

/// After phase 1, a row whose real entries are all below this is redundant.
const REDUNDANT_TOLERANCE: f64 = 1e-9;

/// A phase-1 optimum above this (relative to max(‖b‖∞, 1)) means infeasible.
const FEASIBILITY_TOLERANCE: f64 = 1e-9;

/// The tableau: `rows` constraint rows then the reduced-cost row, columns
/// `[x | artificials | rhs]`; `basis[i]` is the column basic in row i.
struct Tableau {
    t: DMatrix<f64>,
    basis: Vec<usize>,
    rows: usize,
}

impl Tableau {
    fn rhs(&self) -> usize {
        self.t.ncols() - 1
    }

    fn pivot(&mut self, row: usize, col: usize) {
        let p = self.t[(row, col)];
        for j in 0..self.t.ncols() {
            self.t[(row, j)] /= p;
        }
        for i in 0..self.t.nrows() {
            let f = self.t[(i, col)];
            if i != row && f != 0.0 {
                for j in 0..self.t.ncols() {
                    let v = self.t[(row, j)];
                    self.t[(i, j)] -= f * v;
                }
            }
        }
        self.basis[row] = col;
    }

    /// Pivots with Bland's rule over the columns `0..columns` until no reduced
    /// cost is negative; `budget` counts pivots across both phases.
    fn optimise(&mut self, columns: usize, budget: &mut usize) -> Result<(), LpError> {
        let cost = self.rows;
        let rhs = self.rhs();
        loop {
            let Some(col) = (0..columns).find(|&j| self.t[(cost, j)] < -PIVOT_TOLERANCE) else {
                return Ok(());
            };
            let mut best: Option<(f64, usize, usize)> = None;
            for i in 0..self.rows {
                let a = self.t[(i, col)];
                if a > PIVOT_TOLERANCE {
                    let ratio = self.t[(i, rhs)] / a;
                    let better = match best {
                        None => true,
                        Some((r, _, basic)) => {
                            ratio < r - PIVOT_TOLERANCE
                                || (ratio <= r + PIVOT_TOLERANCE && self.basis[i] < basic)
                        }
                    };
                    if better {
                        best = Some((ratio, i, self.basis[i]));
                    }
                }
            }
            let Some((_, row, _)) = best else {
                return Err(LpError::Unbounded);
            };
            if *budget == 0 {
                return Err(LpError::PivotLimit);
            }
            *budget -= 1;
            self.pivot(row, col);
        }
    }
}

/// min cᵀ x s.t. A x = b, x ≥ 0; returns an optimal vertex.
///
/// Scale A's rows to O(1) before calling: the tolerances are absolute.
pub fn solve(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DVector<f64>,
) -> Result<DVector<f64>, LpError> {
    let (rows, vars) = a.shape();
    assert!(
        b.len() == rows && c.len() == vars,
        "A, b and c disagree in size"
    );
    let rhs = vars + rows;
    let mut t = DMatrix::zeros(rows + 1, rhs + 1);
    for i in 0..rows {
        let sign = if b[i] < 0.0 { -1.0 } else { 1.0 };
        for j in 0..vars {
            t[(i, j)] = sign * a[(i, j)];
        }
        t[(i, vars + i)] = 1.0;
        t[(i, rhs)] = sign * b[i];
    }
    // Phase 1 reduced costs: of Σ artificials, priced out of the artificial basis.
    for j in (0..vars).chain([rhs]) {
        t[(rows, j)] = -(0..rows).map(|i| t[(i, j)]).sum::<f64>();
    }
    let mut tableau = Tableau {
        t,
        basis: (vars..vars + rows).collect(),
        rows,
    };
    let mut budget = 50 * (vars + rows) + 50;
    tableau.optimise(vars, &mut budget)?;
    if -tableau.t[(rows, rhs)] > FEASIBILITY_TOLERANCE * b.amax().max(1.0) {
        return Err(LpError::Infeasible);
    }
    // Drive the artificials, zero up to the feasibility tolerance, out of the
    // basis, each on its row's largest real entry (a tiny pivot would scale
    // the tableau by its inverse); a row without a usable entry is a
    // combination of the others and is dropped, so that later pivots cannot
    // grow its remnants into pivots.
    let mut redundant = Vec::new();
    for i in 0..rows {
        if tableau.basis[i] >= vars {
            tableau.t[(i, rhs)] = 0.0;
            let best = (0..vars)
                .map(|j| (tableau.t[(i, j)].abs(), j))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            match best {
                Some((size, j)) if size > REDUNDANT_TOLERANCE => tableau.pivot(i, j),
                _ => redundant.push(i),
            }
        }
    }
    if !redundant.is_empty() {
        let kept: Vec<usize> = (0..=rows).filter(|i| !redundant.contains(i)).collect();
        tableau.t = tableau.t.select_rows(&kept);
        tableau.basis = kept[..kept.len() - 1]
            .iter()
            .map(|&i| tableau.basis[i])
            .collect();
        tableau.rows = kept.len() - 1;
    }
    let rows = tableau.rows;
    // Phase 2 reduced costs: c − c_Bᵀ B⁻¹ A, with the objective value in the rhs column.
    for j in 0..=rhs {
        let basic: f64 = (0..rows)
            .map(|i| {
                let cb = tableau.basis[i];
                if cb < vars {
                    c[cb] * tableau.t[(i, j)]
                } else {
                    0.0
                }
            })
            .sum();
        tableau.t[(rows, j)] = if j < vars { c[j] } else { 0.0 } - basic;
    }
    tableau.optimise(vars, &mut budget)?;
    let mut x = DVector::zeros(vars);
    for i in 0..rows {
        if tableau.basis[i] < vars {
            x[tableau.basis[i]] = tableau.t[(i, rhs)].max(0.0);
        }
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(rows: usize, values: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, values.len() / rows, values)
    }

    fn vector(values: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(values)
    }

    #[test]
    fn detects_infeasible_and_unbounded_programs() {
        // x₀ + x₁ = −1 with x ≥ 0
        assert_eq!(
            solve(
                &matrix(1, &[1.0, 1.0]),
                &vector(&[-1.0]),
                &vector(&[0.0, 0.0])
            ),
            Err(LpError::Infeasible)
        );
        // min −x₀ s.t. x₀ − x₁ = 1
        assert_eq!(
            solve(
                &matrix(1, &[1.0, -1.0]),
                &vector(&[1.0]),
                &vector(&[-1.0, 0.0])
            ),
            Err(LpError::Unbounded)
        );
    }

    #[test]
    fn keeps_a_redundant_row_and_finds_the_optimum() {
        // The second row is twice the first.
        let x = solve(
            &matrix(2, &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0]),
            &vector(&[3.0, 6.0]),
            &vector(&[1.0, 2.0, 0.5]),
        )
        .unwrap();
        assert!((x - vector(&[0.0, 0.0, 3.0])).amax() < 1e-12);
    }

    #[test]
    fn a_degenerate_vertex_does_not_cycle() {
        // Beale's example, which cycles under the largest-coefficient rule.
        let a = matrix(
            3,
            &[
                0.25, -8.0, -1.0, 9.0, 1.0, 0.0, 0.0, 0.5, -12.0, -0.5, 3.0, 0.0, 1.0, 0.0, 0.0,
                0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
            ],
        );
        let x = solve(
            &a,
            &vector(&[0.0, 0.0, 1.0]),
            &vector(&[-0.75, 20.0, -0.5, 6.0, 0.0, 0.0, 0.0]),
        )
        .unwrap();
        let c = vector(&[-0.75, 20.0, -0.5, 6.0, 0.0, 0.0, 0.0]);
        assert!((c.dot(&x) + 1.25).abs() < 1e-12, "{x}");
        assert!((&a * &x - vector(&[0.0, 0.0, 1.0])).amax() < 1e-12);
    }
}
