//! `Controller::set_tension_limits`: tension limits lowered at run time,
//! inside the described ones, refused when they cannot hold the platform at
//! its last pose (`cdpr_reference::tension_limits`, which states the
//! least-squares test and its tolerance; the method: `crate::emit::tension_limits`).
//! The robot enters through `cable_geometry` and `accelerations`.

use super::*;

/// The hold test's allowed residual, as a fraction of ‖f‖∞ + ‖A‖∞ τ_max'.
pub(crate) const HOLD_TOLERANCE: f64 = 1e-3;

/// The hold test's ε, relative to the largest diagonal entry of AᵀA.
pub(crate) const HOLD_REGULARISATION: f64 = 1e-10;

/// Whether some τ in [lower, upper] holds the platform at rest at `pose`:
/// min ½‖A τ + f‖² + ½ε‖τ‖² over the box, A = M⁻¹W, f = M⁻¹g, and its residual.
pub(crate) fn holds(pose: &[f64; DOF], lower: f64, upper: f64) -> bool {
    let Some(geometry) = cable_geometry(pose) else {
        return false;
    };
    let Some((a, f)) = accelerations(&geometry, &[0.0; DOF]) else {
        return false;
    };
    let mut h = [[0.0; QP_SIZE]; QP_SIZE];
    let mut d = [0.0; QP_SIZE];
    let mut warm = [Bound::Lower; QP_SIZE];
    let mut largest = 0.0f64;
    for i in 0..CABLES {
        for j in 0..CABLES {
            h[i][j] = (0..DOF).fold(0.0, |s, r| s + a[r][i] * a[r][j]);
        }
        largest = largest.max(h[i][i]);
        d[i] = (0..DOF).fold(0.0, |s, r| s + a[r][i] * f[r]);
        warm[i] = Bound::Free;
    }
    // The decoupled blocks scaled like the first, so that ‖H‖∞ in the solver's tolerances is the reference's.
    for (i, row) in h.iter_mut().enumerate() {
        row[i] += if i < CABLES {
            HOLD_REGULARISATION * largest
        } else {
            largest
        };
    }
    let solution = solve_qp(&mut QpScratch::new(), &h, &d, &warm, lower, upper);
    if solution.status != QpStatus::Optimal || !all_finite(&solution.x) {
        return false;
    }
    let (mut residual, mut a_norm, mut f_norm) = (0.0f64, 0.0f64, 0.0f64);
    for (row, &fr) in a.iter().zip(f.iter()) {
        let value = row
            .iter()
            .zip(solution.x.iter())
            .fold(fr, |s, (&p, &t)| s + p * t);
        residual = residual.max(libm::fabs(value));
        a_norm = a_norm.max(row.iter().fold(0.0, |s, p| s + libm::fabs(*p)));
        f_norm = f_norm.max(libm::fabs(fr));
    }
    residual <= HOLD_TOLERANCE * (f_norm + a_norm * upper)
}

impl Controller {
    /// The tension limits in force, (τ_min', τ_max') in N.
    pub fn tension_limits(&self) -> (f64, f64) {
        self.tension_limits
    }

    /// Bound the QP's tensions by [`lower`, `upper`] from the next step
    /// on: inside [TENSION_MIN, TENSION_MAX], and only if some tensions
    /// inside them hold the platform at rest at the last pose (a
    /// least-squares test with the QP solver, bounded like a step; not
    /// made for a range containing the limits in force); otherwise the
    /// limits in force stay and the error says why.
    pub fn set_tension_limits(&mut self, lower: f64, upper: f64) -> Result<(), TensionLimitsError> {
        if !(lower.is_finite() && upper.is_finite()) {
            return Err(TensionLimitsError::NotFinite);
        }
        if !(lower < upper) {
            return Err(TensionLimitsError::Empty);
        }
        if lower < TENSION_MIN || upper > TENSION_MAX {
            return Err(TensionLimitsError::OutsideDescription);
        }
        // Widening never makes holding harder: a firmware can always restore its limits.
        let widening = lower <= self.tension_limits.0 && upper >= self.tension_limits.1;
        if !widening && !holds(&self.last_pose, lower, upper) {
            return Err(TensionLimitsError::CannotHold);
        }
        self.tension_limits = (lower, upper);
        Ok(())
    }
}
