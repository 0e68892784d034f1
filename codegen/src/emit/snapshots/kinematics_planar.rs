// Snapshot of what `kinematics` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// Cable vectors L_i = A_i − p − R b_i and lever arms R b_i (section II),
/// R the rotation by the pose angle (s, c its sine and cosine), A_i and
/// b_i as literals.
#[inline(always)]
fn cable_vectors(
    pose: &[f64; DOF],
    s: f64,
    c: f64,
) -> ([[f64; 2]; CABLES], [[f64; 2]; CABLES]) {
    let arm_0 = [-0.15 * c - 0.15 * s, -0.15 * s + 0.15 * c];
    let cable_0 = [-2.0 - pose[0] - arm_0[0], -1.5 - pose[1] - arm_0[1]];
    let arm_1 = [0.15 * c - 0.15 * s, 0.15 * s + 0.15 * c];
    let cable_1 = [2.0 - pose[0] - arm_1[0], -1.5 - pose[1] - arm_1[1]];
    let arm_2 = [0.15 * c + 0.15 * s, 0.15 * s - 0.15 * c];
    let cable_2 = [2.0 - pose[0] - arm_2[0], 1.5 - pose[1] - arm_2[1]];
    let arm_3 = [-0.15 * c + 0.15 * s, -0.15 * s - 0.15 * c];
    let cable_3 = [-2.0 - pose[0] - arm_3[0], 1.5 - pose[1] - arm_3[1]];
    ([cable_0, cable_1, cable_2, cable_3], [arm_0, arm_1, arm_2, arm_3])
}

/// What the step needs at one pose: W(x) and the sine and cosine of the
/// pose angle (for M).
#[derive(Clone, Copy, Debug)]
struct Geometry {
    wrench: [[f64; CABLES]; DOF],
    sin_cos: [f64; 2],
}

/// Inverse kinematics at one pose, into `lengths` and `geometry` (in place:
/// forward kinematics evaluates each iterate into the evaluation it
/// keeps): the lengths l_i = ‖L_i‖, and the wrench matrix W(x) (section II),
/// column i [u_i; (R b_i) × u_i] restricted to fx, fy, mz; no geometry when
/// a cable has no length.
fn pose_geometry(
    pose: &[f64; DOF],
    lengths: &mut [f64; CABLES],
    geometry: &mut Option<Geometry>,
) {
    let (s, c) = (libm::sin(pose[2]), libm::cos(pose[2]));
    let (cable, arm) = cable_vectors(pose, s, c);
    *lengths = [
        libm::sqrt(cable[0][0] * cable[0][0] + cable[0][1] * cable[0][1]),
        libm::sqrt(cable[1][0] * cable[1][0] + cable[1][1] * cable[1][1]),
        libm::sqrt(cable[2][0] * cable[2][0] + cable[2][1] * cable[2][1]),
        libm::sqrt(cable[3][0] * cable[3][0] + cable[3][1] * cable[3][1]),
    ];
    if !lengths.iter().all(|l| *l > MIN_CABLE_LENGTH) {
        *geometry = None;
        return;
    }
    let g = geometry
        .get_or_insert_with(|| Geometry {
            wrench: [[0.0; CABLES]; DOF],
            sin_cos: [0.0; 2],
        });
    let wrench = &mut g.wrench;
    let inv = 1.0 / lengths[0];
    let unit = [cable[0][0] * inv, cable[0][1] * inv];
    wrench[0][0] = unit[0];
    wrench[1][0] = unit[1];
    wrench[2][0] = arm[0][0] * unit[1] - arm[0][1] * unit[0];
    let inv = 1.0 / lengths[1];
    let unit = [cable[1][0] * inv, cable[1][1] * inv];
    wrench[0][1] = unit[0];
    wrench[1][1] = unit[1];
    wrench[2][1] = arm[1][0] * unit[1] - arm[1][1] * unit[0];
    let inv = 1.0 / lengths[2];
    let unit = [cable[2][0] * inv, cable[2][1] * inv];
    wrench[0][2] = unit[0];
    wrench[1][2] = unit[1];
    wrench[2][2] = arm[2][0] * unit[1] - arm[2][1] * unit[0];
    let inv = 1.0 / lengths[3];
    let unit = [cable[3][0] * inv, cable[3][1] * inv];
    wrench[0][3] = unit[0];
    wrench[1][3] = unit[1];
    wrench[2][3] = arm[3][0] * unit[1] - arm[3][1] * unit[0];
    g.sin_cos = [s, c];
}

/// The twist of the pose rates: the same for planar motion (S_x = I).
#[inline(always)]
fn twist_at(_geometry: &Geometry, pose_rates: &[f64; DOF]) -> [f64; DOF] {
    *pose_rates
}

/// ∂l/∂x = −Wᵀ (S_x is the identity for planar motion), m × n.
fn length_jacobian(geometry: &Geometry) -> [[f64; DOF]; CABLES] {
    let w = &geometry.wrench;
    [
        [-w[0][0], -w[1][0], -w[2][0]],
        [-w[0][1], -w[1][1], -w[2][1]],
        [-w[0][2], -w[1][2], -w[2][2]],
        [-w[0][3], -w[1][3], -w[2][3]],
    ]
}

/// Cable lengths l_i = ‖L_i‖ at `pose`, m.
fn cable_lengths(pose: &[f64; DOF]) -> [f64; CABLES] {
    let (mut lengths, mut geometry) = ([0.0; CABLES], None);
    pose_geometry(pose, &mut lengths, &mut geometry);
    lengths
}

/// The geometry at one pose, None when a cable has no length.
fn cable_geometry(pose: &[f64; DOF]) -> Option<Geometry> {
    let (mut lengths, mut geometry) = ([0.0; CABLES], None);
    pose_geometry(pose, &mut lengths, &mut geometry);
    geometry
}
