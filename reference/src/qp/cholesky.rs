//! Dense Cholesky factorisation H = L Lᵀ and the two triangular solves
//! (the appendix: L s = r, then Lᵀ U = s).

use nalgebra::{DMatrix, DVector};

/// The factorisation failed: H is not (numerically) positive definite.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("Cholesky factorisation failed at pivot {pivot}: value {value:e} is not positive")]
pub struct CholeskyError {
    /// Row/column (0-based) at which the pivot was not positive.
    pub pivot: usize,
    /// The pivot's value, H_kk − Σ L_kj².
    pub value: f64,
}

/// Lower-triangular L with H = L Lᵀ (the upper triangle of the result is zero).
///
/// Pivots must exceed `1e-14 · max_k H_kk` so that a barely singular matrix
/// fails here rather than producing a wild solution.
pub fn cholesky(h: &DMatrix<f64>) -> Result<DMatrix<f64>, CholeskyError> {
    let n = h.nrows();
    let diag_max = (0..n).map(|k| h[(k, k)].abs()).fold(0.0, f64::max);
    let floor = 1e-14 * diag_max;
    let mut l = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut pivot = h[(j, j)];
        for k in 0..j {
            pivot -= l[(j, k)] * l[(j, k)];
        }
        // `!(pivot > floor)` also rejects NaN.
        if !(pivot > floor) {
            return Err(CholeskyError {
                pivot: j,
                value: pivot,
            });
        }
        let ljj = pivot.sqrt();
        l[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = h[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    Ok(l)
}

/// Solve L Lᵀ x = r given L.
pub fn cholesky_solve(l: &DMatrix<f64>, r: &DVector<f64>) -> DVector<f64> {
    let n = l.nrows();
    let mut s = r.clone();
    for i in 0..n {
        for k in 0..i {
            s[i] -= l[(i, k)] * s[k];
        }
        s[i] /= l[(i, i)];
    }
    for i in (0..n).rev() {
        for k in (i + 1)..n {
            s[i] -= l[(k, i)] * s[k];
        }
        s[i] /= l[(i, i)];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_positive_definite_system() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let l = cholesky(&a).unwrap();
        assert!((&l * l.transpose() - &a).norm() < 1e-14);
        let b = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let x = cholesky_solve(&l, &b);
        assert!((&a * x - b).norm() < 1e-14);
    }

    #[test]
    fn names_the_failing_pivot() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0]);
        let err = cholesky(&a).unwrap_err();
        assert_eq!(err.pivot, 2);
        assert_eq!(
            err.to_string(),
            "Cholesky factorisation failed at pivot 2: value 0e0 is not positive"
        );
    }
}
