//! The forward-kinematics, tension-limit and tension-loop runtime files on a robot small
//! enough to write by hand: a point of 2 kg in the plane on three cables
//! (DOF 2, h_c 2), with the generated functions they call written out as the
//! emitters would.

pub const CABLES: usize = 3;
pub const DOF: usize = 2;
pub const QP_SIZE: usize = 6;
pub const QP_MAX_ITERATIONS: u32 = 50;
pub const TENSION_MIN: f64 = 1.0;
pub const TENSION_MAX: f64 = 100.0;
const MASS: f64 = 2.0;
pub const FK_MAX_ITERATIONS: u32 = 30;
pub const FK_TOLERANCE: f64 = 1e-10;
pub const FK_RESIDUAL_LIMIT: f64 = 1e-3;
pub const CABLE_COMPLIANCE: f64 = 1e-5;
pub const TENSION_KP: f64 = 2e-3;
pub const TENSION_KI: f64 = 5e-3;
pub const TENSION_INTEGRAL_LIMIT: f64 = 1.5;
pub const LENGTH_PER_MOTOR_RADIAN: f64 = 0.05 / 5.0;
pub const MOTOR_RADIANS_PER_LENGTH: f64 = 5.0 / 0.05;
pub const MAX_MOTOR_VELOCITY: f64 = 20.0;
const ANCHORS: [[f64; 2]; CABLES] = [[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]];

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    pub wrench: [[f64; CABLES]; DOF],
}

pub fn cable_lengths(pose: &[f64; DOF]) -> [f64; CABLES] {
    core::array::from_fn(|i| libm::hypot(ANCHORS[i][0] - pose[0], ANCHORS[i][1] - pose[1]))
}

/// The lengths, and W (the unit vectors from the point to the anchors, as
/// columns) when every cable has a length, in place.
pub fn pose_geometry(
    pose: &[f64; DOF],
    lengths: &mut [f64; CABLES],
    geometry: &mut Option<Geometry>,
) {
    *lengths = cable_lengths(pose);
    if lengths.iter().any(|l| !(*l > 1e-9)) {
        *geometry = None;
        return;
    }
    let mut wrench = [[0.0; CABLES]; DOF];
    for i in 0..CABLES {
        for a in 0..DOF {
            wrench[a][i] = (ANCHORS[i][a] - pose[a]) / lengths[i];
        }
    }
    *geometry = Some(Geometry { wrench });
}

pub fn cable_geometry(pose: &[f64; DOF]) -> Option<Geometry> {
    let (mut lengths, mut geometry) = ([0.0; CABLES], None);
    pose_geometry(pose, &mut lengths, &mut geometry);
    geometry
}

/// ∂l/∂x = −Wᵀ.
pub fn length_jacobian(geometry: &Geometry) -> [[f64; DOF]; CABLES] {
    let w = &geometry.wrench;
    core::array::from_fn(|i| core::array::from_fn(|a| -w[a][i]))
}

/// The point's "factorisation": the matrix, solved by the normal equations
/// (the generated one is QR).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QrFactor {
    a: [[f64; DOF]; CABLES],
}

impl QrFactor {
    pub fn solve(&self, b: [f64; CABLES]) -> [f64; DOF] {
        least_squares(self.a, b).unwrap_or([0.0; DOF])
    }
}

pub fn qr_factor(a: &[[f64; DOF]; CABLES], out: &mut Option<QrFactor>) {
    *out = least_squares(*a, [0.0; CABLES]).map(|_| QrFactor { a: *a });
}

/// min ‖A x − b‖ by the normal equations (the generated one is QR; both
/// are exact on these well-conditioned systems).
pub fn least_squares(a: [[f64; DOF]; CABLES], b: [f64; CABLES]) -> Option<[f64; DOF]> {
    let mut ata = [[0.0; DOF]; DOF];
    let mut atb = [0.0; DOF];
    for i in 0..CABLES {
        for r in 0..DOF {
            atb[r] += a[i][r] * b[i];
            for c in 0..DOF {
                ata[r][c] += a[i][r] * a[i][c];
            }
        }
    }
    let det = ata[0][0] * ata[1][1] - ata[0][1] * ata[1][0];
    if !(det.abs() > 1e-12) {
        return None;
    }
    Some([
        (ata[1][1] * atb[0] - ata[0][1] * atb[1]) / det,
        (ata[0][0] * atb[1] - ata[1][0] * atb[0]) / det,
    ])
}

/// M⁻¹W and M⁻¹g of the point at rest: W/m and gravity.
pub fn accelerations(
    geometry: &Geometry,
    _twist: &[f64; DOF],
) -> Option<([[f64; CABLES]; DOF], [f64; DOF])> {
    let w = &geometry.wrench;
    let a = core::array::from_fn(|r| core::array::from_fn(|i| w[r][i] / MASS));
    Some((a, [0.0, -9.81]))
}

/// The part of the controller the tension limits use.
pub struct Controller {
    pub(crate) tension_limits: (f64, f64),
    pub(crate) last_pose: [f64; DOF],
}

super::runtime! {
    free_factor = "../free_factor.rs",
    active_set = "../active_set.rs",
    tension_limits = "../tension_limits.rs",
    reference = "../reference.rs",
    arrays = "../arrays.rs",
    forward_kinematics = "../forward_kinematics.rs",
    tension_loop = "../tension_loop.rs",
}

/// A planar robot's conversion: the pose rate is the twist.
pub fn twist_of_pose_rate(_pose: &[f64; DOF], rate: &[f64; DOF]) -> [f64; DOF] {
    *rate
}
pub const STATE_DIM: usize = 4;
pub const PREDICTION_HORIZON: usize = 5;
pub const DT: f64 = 0.1;
