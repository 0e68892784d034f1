//! Platform dynamics, eqs. (1)-(2).
//!
//! Newton-Euler about the platform's reference point p, in the base frame:
//!
//! ```text
//! M(x) ẍ + C(x, ẋ) ẋ = g(x) + W(x) τ                                   (1)
//!
//!        ⎡ m_p I₃   −m_p ĉ ⎤              ⎡ m_p ω̂ ω̂ c ⎤
//! M(x) = ⎣ m_p ĉ       H   ⎦ ,  C ẋ =     ⎣  ω̂ H ω    ⎦ ,              (2)
//!
//! H = I_c + m_p ĉ ĉᵀ,   c = R c_p,   I_c = R I Rᵀ,   g(x) = [m_p g⃗ ; c × m_p g⃗]
//! ```
//!
//! where ẋ = [v; ω] is the twist, c the vector from p to the centre of mass
//! and I the inertia about the centre of mass (both given in the platform
//! frame and rotated into the base frame by R). With g⃗ = [0, 0, −g] the
//! gravity term is the paper's m_p g [0 0 −1 −c_y c_x 0]ᵀ. Planar robots use
//! the rows and columns of fx, fy and mz (see [`crate::kinematics`]): for
//! motion confined to the plane this restriction is exact.

use crate::kinematics::{reduce, spatial_pose};
use crate::robot::Robot;
use crate::rotation::{rotation_matrix, skew};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};

/// M(x), C(x, ẋ)ẋ and g(x) at one state, reduced to n dimensions.
#[derive(Clone, Debug)]
pub struct PlatformDynamics {
    /// Mass matrix M(x) (n × n), symmetric positive definite.
    pub mass_matrix: DMatrix<f64>,
    /// Centrifugal and gyroscopic term C(x, ẋ) ẋ (n).
    pub coriolis: DVector<f64>,
    /// Gravity wrench g(x) (n).
    pub gravity: DVector<f64>,
}

/// The 6 × 6 spatial mass matrix, C ẋ and g for angular velocity `omega`.
pub fn spatial_dynamics(
    robot: &Robot,
    rotation: &Matrix3<f64>,
    omega: &Vector3<f64>,
) -> (Matrix6<f64>, [f64; 6], [f64; 6]) {
    let m = robot.mass;
    let c = rotation * robot.center_of_mass;
    let c_hat = skew(&c);
    let inertia = rotation * robot.inertia * rotation.transpose();
    let h = inertia + m * c_hat * c_hat.transpose();
    let mut mass = Matrix6::zeros();
    mass.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    mass.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * c_hat));
    mass.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * c_hat));
    mass.fixed_view_mut::<3, 3>(3, 3).copy_from(&h);
    let w_hat = skew(omega);
    let cf = m * (w_hat * (w_hat * c));
    let cm = w_hat * (h * omega);
    let weight = robot.gravity * m;
    let gm = c.cross(&weight);
    (
        mass,
        [cf[0], cf[1], cf[2], cm[0], cm[1], cm[2]],
        [weight[0], weight[1], weight[2], gm[0], gm[1], gm[2]],
    )
}

/// M, Cẋ and g at pose `pose` and twist `twist` (both n values).
pub fn platform_dynamics(
    robot: &Robot,
    pose: &DVector<f64>,
    twist: &DVector<f64>,
) -> PlatformDynamics {
    let (_, angles) = spatial_pose(robot.motion, pose);
    let rotation = rotation_matrix(&angles);
    let twist6 = crate::kinematics::expand(robot.motion, twist);
    let omega = Vector3::new(twist6[3], twist6[4], twist6[5]);
    let (mass6, coriolis6, gravity6) = spatial_dynamics(robot, &rotation, &omega);
    let rows = robot.motion.spatial_rows();
    let n = rows.len();
    let mass_matrix = DMatrix::from_fn(n, n, |i, j| mass6[(rows[i], rows[j])]);
    PlatformDynamics {
        mass_matrix,
        coriolis: reduce(robot.motion, &coriolis6),
        gravity: reduce(robot.motion, &gravity6),
    }
}

/// M⁻¹W (n × m) and M⁻¹(g − C ẋ) at a state; None when M is singular.
pub fn model_accelerations(
    robot: &Robot,
    pose: &DVector<f64>,
    twist: &DVector<f64>,
) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let dynamics = platform_dynamics(robot, pose, twist);
    let m_inv = dynamics.mass_matrix.clone().try_inverse()?;
    let per_tension = &m_inv * crate::kinematics::wrench_matrix(robot, pose);
    let free = &m_inv * (&dynamics.gravity - &dynamics.coriolis);
    Some((per_tension, free))
}
