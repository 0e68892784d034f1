//! Orientation: the Euler-angle convention and the map S(ψ) (the paper's footnote 1).
//!
//! **Convention (roll-pitch-yaw, fixed axes x-y-z).** The orientation vector
//! ψ = [φ, θ, ψ] gives
//!
//! ```text
//! R(ψ) = Rz(ψ₃) · Ry(ψ₂) · Rx(ψ₁)
//! ```
//!
//! i.e. rotate about the base x axis by φ, then about the base y axis by θ,
//! then about the base z axis by ψ. Planar robots use ψ₁ = ψ₂ = 0, so their
//! angle is the rotation about z.
//!
//! **Angle rates.** The angular velocity ω (base frame) and the angle rates
//! are related by ω = S(ψ) dψ/dt, with
//!
//! ```text
//!        ⎡ cψ₃ cψ₂   −sψ₃   0 ⎤
//! S(ψ) = ⎢ sψ₃ cψ₂    cψ₃   0 ⎥      (columns: Rz Ry e_x, Rz e_y, e_z)
//!        ⎣  −sψ₂       0    1 ⎦
//! ```
//!
//! det S = cos ψ₂: the convention is singular at pitch ±90°, which the
//! validator keeps away from the home pose.

use nalgebra::{Matrix3, Vector3};

/// R(ψ) = Rz(ψ₃) Ry(ψ₂) Rx(ψ₁).
pub fn rotation_matrix(angles: &Vector3<f64>) -> Matrix3<f64> {
    let (s1, c1) = angles[0].sin_cos();
    let (s2, c2) = angles[1].sin_cos();
    let (s3, c3) = angles[2].sin_cos();
    Matrix3::new(
        c3 * c2,
        c3 * s2 * s1 - s3 * c1,
        c3 * s2 * c1 + s3 * s1,
        s3 * c2,
        s3 * s2 * s1 + c3 * c1,
        s3 * s2 * c1 - c3 * s1,
        -s2,
        c2 * s1,
        c2 * c1,
    )
}

/// S(ψ): ω = S(ψ) dψ/dt.
pub fn angle_rate_map(angles: &Vector3<f64>) -> Matrix3<f64> {
    let (s2, c2) = angles[1].sin_cos();
    let (s3, c3) = angles[2].sin_cos();
    Matrix3::new(c3 * c2, -s3, 0.0, s3 * c2, c3, 0.0, -s2, 0.0, 1.0)
}

/// The skew-symmetric matrix â with â b = a × b.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
}

/// Recover the angles of a rotation matrix in this convention (θ in [-π/2, π/2]).
pub fn angles_from_matrix(r: &Matrix3<f64>) -> Vector3<f64> {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    Vector3::new(roll, pitch, yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_orthonormal_and_round_trips() {
        let a = Vector3::new(0.3, -0.4, 1.1);
        let r = rotation_matrix(&a);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        assert!((angles_from_matrix(&r) - a).norm() < 1e-14);
    }

    #[test]
    fn angle_rate_map_matches_finite_differences_of_r() {
        // Ṙ Rᵀ = ω̂ with ω = S(ψ) ψ̇.
        let a = Vector3::new(0.2, 0.5, -0.7);
        let rate = Vector3::new(0.3, -1.2, 0.8);
        let h = 1e-6;
        let rp = rotation_matrix(&(a + rate * h));
        let rm = rotation_matrix(&(a - rate * h));
        let rdot = (rp - rm) / (2.0 * h);
        let omega_hat = rdot * rotation_matrix(&a).transpose();
        let omega = Vector3::new(omega_hat[(2, 1)], omega_hat[(0, 2)], omega_hat[(1, 0)]);
        assert!((omega - angle_rate_map(&a) * rate).norm() < 1e-8);
    }
}
