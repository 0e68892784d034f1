//! Inverse kinematics and the wrench matrix.
//!
//! For a pose x = [p; ψ] with rotation R = R(ψ), cable i runs from its
//! attachment point B_i = p + R b_i to its drawing point A_i:
//!
//! ```text
//! L_i = A_i − p − R b_i,    l_i = ‖L_i‖,    u_i = L_i / l_i
//! ```
//!
//! A tension τ_i pulls the platform along u_i. Column i of the wrench matrix
//! W(x) is the force and the moment about the platform's reference point p of
//! a unit tension (f = W τ, the paper's section II):
//!
//! ```text
//! W_i = [ u_i ; (R b_i) × u_i ]
//! ```
//!
//! With the twist ẋ = [v; ω] (linear velocity of p, angular velocity), the
//! cable length rates are l̇ = −Wᵀ ẋ. The twist and the pose rates are
//! related by ẋ = S_x(ψ) dx/dt, S_x = diag(I₃, S(ψ)) (footnote 1), so the
//! Jacobian of the lengths with respect to the pose coordinates is
//! ∂l/∂x = −Wᵀ S_x.
//!
//! Planar robots (n = 3) are the spatial model restricted to the plane: all
//! points have z = 0, the pose [x, y, θ] is the spatial pose [x, y, 0, 0, 0, θ]
//! and the kept rows of W are those of fx, fy and mz.

use crate::robot::{Motion, Robot};
use crate::rotation::{angle_rate_map, rotation_matrix};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The spatial position p and angles ψ of an n-D pose.
pub fn spatial_pose(motion: Motion, pose: &DVector<f64>) -> (Vector3<f64>, Vector3<f64>) {
    match motion {
        Motion::Planar => (
            Vector3::new(pose[0], pose[1], 0.0),
            Vector3::new(0.0, 0.0, pose[2]),
        ),
        Motion::Spatial => (
            Vector3::new(pose[0], pose[1], pose[2]),
            Vector3::new(pose[3], pose[4], pose[5]),
        ),
    }
}

/// The n-D part `P · w` of a 6-D spatial vector.
pub fn reduce(motion: Motion, spatial: &[f64; 6]) -> DVector<f64> {
    DVector::from_iterator(
        motion.dof(),
        motion.spatial_rows().iter().map(|&r| spatial[r]),
    )
}

/// The 6-D spatial vector `Pᵀ v` of an n-D vector (zeros elsewhere).
pub fn expand(motion: Motion, reduced: &DVector<f64>) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (k, &r) in motion.spatial_rows().iter().enumerate() {
        out[r] = reduced[k];
    }
    out
}

/// Everything inverse kinematics gives at one pose.
#[derive(Clone, Debug)]
pub struct CableGeometry {
    /// Rotation R(ψ).
    pub rotation: Matrix3<f64>,
    /// Cable vectors L_i = A_i − B_i (base frame), one per column.
    pub cable_vectors: Vec<Vector3<f64>>,
    /// Lengths l_i, m.
    pub lengths: DVector<f64>,
    /// Unit vectors u_i, pointing from the platform to the frame.
    pub unit_vectors: Vec<Vector3<f64>>,
    /// Attachment points relative to p in the base frame, R b_i.
    pub lever_arms: Vec<Vector3<f64>>,
    /// The n × m wrench matrix W(x).
    pub wrench_matrix: DMatrix<f64>,
}

/// Inverse kinematics at `pose` (n values).
pub fn cable_geometry(robot: &Robot, pose: &DVector<f64>) -> CableGeometry {
    let (p, angles) = spatial_pose(robot.motion, pose);
    let rotation = rotation_matrix(&angles);
    let m = robot.cable_count();
    let n = robot.dof();
    let mut cable_vectors = Vec::with_capacity(m);
    let mut unit_vectors = Vec::with_capacity(m);
    let mut lever_arms = Vec::with_capacity(m);
    let mut lengths = DVector::zeros(m);
    let mut wrench_matrix = DMatrix::zeros(n, m);
    for (i, cable) in robot.cables.iter().enumerate() {
        let arm = rotation * cable.platform;
        let vector = cable.frame - p - arm;
        let length = vector.norm();
        let unit = vector / length;
        let moment = arm.cross(&unit);
        let column = [unit[0], unit[1], unit[2], moment[0], moment[1], moment[2]];
        for (k, &r) in robot.motion.spatial_rows().iter().enumerate() {
            wrench_matrix[(k, i)] = column[r];
        }
        lengths[i] = length;
        cable_vectors.push(vector);
        unit_vectors.push(unit);
        lever_arms.push(arm);
    }
    CableGeometry {
        rotation,
        cable_vectors,
        lengths,
        unit_vectors,
        lever_arms,
        wrench_matrix,
    }
}

/// Cable lengths l(x).
pub fn cable_lengths(robot: &Robot, pose: &DVector<f64>) -> DVector<f64> {
    cable_geometry(robot, pose).lengths
}

/// The wrench matrix W(x) (n × m).
pub fn wrench_matrix(robot: &Robot, pose: &DVector<f64>) -> DMatrix<f64> {
    cable_geometry(robot, pose).wrench_matrix
}

/// S_x(ψ) (n × n): twist = S_x · d(pose)/dt. Identity for planar robots.
pub fn pose_rate_map(robot: &Robot, pose: &DVector<f64>) -> DMatrix<f64> {
    let n = robot.dof();
    let mut s = DMatrix::identity(n, n);
    if robot.motion == Motion::Spatial {
        let (_, angles) = spatial_pose(robot.motion, pose);
        s.view_mut((3, 3), (3, 3))
            .copy_from(&angle_rate_map(&angles));
    }
    s
}

/// ∂l/∂x = −Wᵀ S_x (m × n), the Jacobian used by forward kinematics.
pub fn length_jacobian(robot: &Robot, pose: &DVector<f64>) -> DMatrix<f64> {
    let w = wrench_matrix(robot, pose);
    -(w.transpose() * pose_rate_map(robot, pose))
}
