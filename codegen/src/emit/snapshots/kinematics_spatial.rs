// Snapshot of what `kinematics` emits for snapshots/spatial.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// R(ψ) = Rz(ψ₃)·Ry(ψ₂)·Rx(ψ₁), roll-pitch-yaw about fixed axes, from
/// sᵢ = sin ψᵢ and cᵢ = cos ψᵢ.
#[inline(always)]
fn rotation_of(s1: f64, c1: f64, s2: f64, c2: f64, s3: f64, c3: f64) -> [[f64; 3]; 3] {
    [
        [c3 * c2, c3 * s2 * s1 - s3 * c1, c3 * s2 * c1 + s3 * s1],
        [s3 * c2, s3 * s2 * s1 + c3 * c1, s3 * s2 * c1 - c3 * s1],
        [-s2, c2 * s1, c2 * c1],
    ]
}

/// Cable vectors L_i = A_i − p − R b_i and lever arms R b_i (section II),
/// with A_i and b_i as literals.
#[inline(always)]
fn cable_vectors(
    pose: &[f64; DOF],
    r: &[[f64; 3]; 3],
) -> ([[f64; 3]; CABLES], [[f64; 3]; CABLES]) {
    let arm_0 = [
        -0.0647 * r[0][0] + 0.2415 * r[0][1] + 0.15 * r[0][2],
        -0.0647 * r[1][0] + 0.2415 * r[1][1] + 0.15 * r[1][2],
        -0.0647 * r[2][0] + 0.2415 * r[2][1] + 0.15 * r[2][2],
    ];
    let cable_0 = [
        2.1213 - pose[0] - arm_0[0],
        1.7678 - pose[1] - arm_0[1],
        3.0 - pose[2] - arm_0[2],
    ];
    let arm_1 = [
        -0.2415 * r[0][0] - 0.0647 * r[0][1] + 0.15 * r[0][2],
        -0.2415 * r[1][0] - 0.0647 * r[1][1] + 0.15 * r[1][2],
        -0.2415 * r[2][0] - 0.0647 * r[2][1] + 0.15 * r[2][2],
    ];
    let cable_1 = [
        -2.1213 - pose[0] - arm_1[0],
        1.7678 - pose[1] - arm_1[1],
        3.0 - pose[2] - arm_1[2],
    ];
    let arm_2 = [
        0.0647 * r[0][0] - 0.2415 * r[0][1] + 0.15 * r[0][2],
        0.0647 * r[1][0] - 0.2415 * r[1][1] + 0.15 * r[1][2],
        0.0647 * r[2][0] - 0.2415 * r[2][1] + 0.15 * r[2][2],
    ];
    let cable_2 = [
        -2.1213 - pose[0] - arm_2[0],
        -1.7678 - pose[1] - arm_2[1],
        3.0 - pose[2] - arm_2[2],
    ];
    let arm_3 = [
        0.2415 * r[0][0] + 0.0647 * r[0][1] + 0.15 * r[0][2],
        0.2415 * r[1][0] + 0.0647 * r[1][1] + 0.15 * r[1][2],
        0.2415 * r[2][0] + 0.0647 * r[2][1] + 0.15 * r[2][2],
    ];
    let cable_3 = [
        2.1213 - pose[0] - arm_3[0],
        -1.7678 - pose[1] - arm_3[1],
        3.0 - pose[2] - arm_3[2],
    ];
    let arm_4 = [
        0.2165 * r[0][0] + 0.125 * r[0][1] - 0.15 * r[0][2],
        0.2165 * r[1][0] + 0.125 * r[1][1] - 0.15 * r[1][2],
        0.2165 * r[2][0] + 0.125 * r[2][1] - 0.15 * r[2][2],
    ];
    let cable_4 = [
        -pose[0] - arm_4[0],
        2.5 - pose[1] - arm_4[1],
        0.2 - pose[2] - arm_4[2],
    ];
    let arm_5 = [
        -0.2165 * r[0][0] + 0.125 * r[0][1] - 0.15 * r[0][2],
        -0.2165 * r[1][0] + 0.125 * r[1][1] - 0.15 * r[1][2],
        -0.2165 * r[2][0] + 0.125 * r[2][1] - 0.15 * r[2][2],
    ];
    let cable_5 = [
        -2.5981 - pose[0] - arm_5[0],
        -1.25 - pose[1] - arm_5[1],
        0.2 - pose[2] - arm_5[2],
    ];
    let arm_6 = [
        -0.25 * r[0][1] - 0.15 * r[0][2],
        -0.25 * r[1][1] - 0.15 * r[1][2],
        -0.25 * r[2][1] - 0.15 * r[2][2],
    ];
    let cable_6 = [
        2.5981 - pose[0] - arm_6[0],
        -1.25 - pose[1] - arm_6[1],
        0.2 - pose[2] - arm_6[2],
    ];
    (
        [cable_0, cable_1, cable_2, cable_3, cable_4, cable_5, cable_6],
        [arm_0, arm_1, arm_2, arm_3, arm_4, arm_5, arm_6],
    )
}

/// What the step needs at one pose, from one evaluation of the angles'
/// sines and cosines: W(x), R(ψ) (for M), and [sin ψ₂, cos ψ₂, sin ψ₃,
/// cos ψ₃], of which S(ψ) (for ∂l/∂x and the twist) and S(ψ)⁻¹ (for the
/// prediction's pose rows) are made.
#[derive(Clone, Copy, Debug)]
struct Geometry {
    wrench: [[f64; CABLES]; DOF],
    rotation: [[f64; 3]; 3],
    pitch_yaw: [f64; 4],
}

/// Inverse kinematics at one pose, into `lengths` and `geometry` (in place:
/// forward kinematics evaluates each iterate into the evaluation it
/// keeps): the lengths l_i = ‖L_i‖, and the wrench matrix W(x) (section II),
/// column i [u_i; (R b_i) × u_i], u_i = L_i / l_i, with R and S; no geometry
/// when a cable has no length.
fn pose_geometry(
    pose: &[f64; DOF],
    lengths: &mut [f64; CABLES],
    geometry: &mut Option<Geometry>,
) {
    let (s1, c1) = (libm::sin(pose[3]), libm::cos(pose[3]));
    let (s2, c2) = (libm::sin(pose[4]), libm::cos(pose[4]));
    let (s3, c3) = (libm::sin(pose[5]), libm::cos(pose[5]));
    let r = rotation_of(s1, c1, s2, c2, s3, c3);
    let (cable, arm) = cable_vectors(pose, &r);
    *lengths = [
        libm::sqrt(
            cable[0][0] * cable[0][0] + cable[0][1] * cable[0][1]
                + cable[0][2] * cable[0][2],
        ),
        libm::sqrt(
            cable[1][0] * cable[1][0] + cable[1][1] * cable[1][1]
                + cable[1][2] * cable[1][2],
        ),
        libm::sqrt(
            cable[2][0] * cable[2][0] + cable[2][1] * cable[2][1]
                + cable[2][2] * cable[2][2],
        ),
        libm::sqrt(
            cable[3][0] * cable[3][0] + cable[3][1] * cable[3][1]
                + cable[3][2] * cable[3][2],
        ),
        libm::sqrt(
            cable[4][0] * cable[4][0] + cable[4][1] * cable[4][1]
                + cable[4][2] * cable[4][2],
        ),
        libm::sqrt(
            cable[5][0] * cable[5][0] + cable[5][1] * cable[5][1]
                + cable[5][2] * cable[5][2],
        ),
        libm::sqrt(
            cable[6][0] * cable[6][0] + cable[6][1] * cable[6][1]
                + cable[6][2] * cable[6][2],
        ),
    ];
    if !lengths.iter().all(|l| *l > MIN_CABLE_LENGTH) {
        *geometry = None;
        return;
    }
    let g = geometry
        .get_or_insert_with(|| Geometry {
            wrench: [[0.0; CABLES]; DOF],
            rotation: [[0.0; 3]; 3],
            pitch_yaw: [0.0; 4],
        });
    let wrench = &mut g.wrench;
    let inv = 1.0 / lengths[0];
    let unit = [cable[0][0] * inv, cable[0][1] * inv, cable[0][2] * inv];
    wrench[0][0] = unit[0];
    wrench[1][0] = unit[1];
    wrench[2][0] = unit[2];
    wrench[3][0] = arm[0][1] * unit[2] - arm[0][2] * unit[1];
    wrench[4][0] = arm[0][2] * unit[0] - arm[0][0] * unit[2];
    wrench[5][0] = arm[0][0] * unit[1] - arm[0][1] * unit[0];
    let inv = 1.0 / lengths[1];
    let unit = [cable[1][0] * inv, cable[1][1] * inv, cable[1][2] * inv];
    wrench[0][1] = unit[0];
    wrench[1][1] = unit[1];
    wrench[2][1] = unit[2];
    wrench[3][1] = arm[1][1] * unit[2] - arm[1][2] * unit[1];
    wrench[4][1] = arm[1][2] * unit[0] - arm[1][0] * unit[2];
    wrench[5][1] = arm[1][0] * unit[1] - arm[1][1] * unit[0];
    let inv = 1.0 / lengths[2];
    let unit = [cable[2][0] * inv, cable[2][1] * inv, cable[2][2] * inv];
    wrench[0][2] = unit[0];
    wrench[1][2] = unit[1];
    wrench[2][2] = unit[2];
    wrench[3][2] = arm[2][1] * unit[2] - arm[2][2] * unit[1];
    wrench[4][2] = arm[2][2] * unit[0] - arm[2][0] * unit[2];
    wrench[5][2] = arm[2][0] * unit[1] - arm[2][1] * unit[0];
    let inv = 1.0 / lengths[3];
    let unit = [cable[3][0] * inv, cable[3][1] * inv, cable[3][2] * inv];
    wrench[0][3] = unit[0];
    wrench[1][3] = unit[1];
    wrench[2][3] = unit[2];
    wrench[3][3] = arm[3][1] * unit[2] - arm[3][2] * unit[1];
    wrench[4][3] = arm[3][2] * unit[0] - arm[3][0] * unit[2];
    wrench[5][3] = arm[3][0] * unit[1] - arm[3][1] * unit[0];
    let inv = 1.0 / lengths[4];
    let unit = [cable[4][0] * inv, cable[4][1] * inv, cable[4][2] * inv];
    wrench[0][4] = unit[0];
    wrench[1][4] = unit[1];
    wrench[2][4] = unit[2];
    wrench[3][4] = arm[4][1] * unit[2] - arm[4][2] * unit[1];
    wrench[4][4] = arm[4][2] * unit[0] - arm[4][0] * unit[2];
    wrench[5][4] = arm[4][0] * unit[1] - arm[4][1] * unit[0];
    let inv = 1.0 / lengths[5];
    let unit = [cable[5][0] * inv, cable[5][1] * inv, cable[5][2] * inv];
    wrench[0][5] = unit[0];
    wrench[1][5] = unit[1];
    wrench[2][5] = unit[2];
    wrench[3][5] = arm[5][1] * unit[2] - arm[5][2] * unit[1];
    wrench[4][5] = arm[5][2] * unit[0] - arm[5][0] * unit[2];
    wrench[5][5] = arm[5][0] * unit[1] - arm[5][1] * unit[0];
    let inv = 1.0 / lengths[6];
    let unit = [cable[6][0] * inv, cable[6][1] * inv, cable[6][2] * inv];
    wrench[0][6] = unit[0];
    wrench[1][6] = unit[1];
    wrench[2][6] = unit[2];
    wrench[3][6] = arm[6][1] * unit[2] - arm[6][2] * unit[1];
    wrench[4][6] = arm[6][2] * unit[0] - arm[6][0] * unit[2];
    wrench[5][6] = arm[6][0] * unit[1] - arm[6][1] * unit[0];
    g.rotation = r;
    g.pitch_yaw = [s2, c2, s3, c3];
}

/// S(ψ) (footnote 1): ω = S(ψ) dψ/dt.
#[inline(always)]
fn angle_rate_map(pose: &[f64; DOF]) -> [[f64; 3]; 3] {
    let (s2, c2) = (libm::sin(pose[4]), libm::cos(pose[4]));
    let (s3, c3) = (libm::sin(pose[5]), libm::cos(pose[5]));
    angle_rate_map_of(s2, c2, s3, c3)
}

/// S(ψ) from the sines and cosines of pitch and yaw.
#[inline(always)]
fn angle_rate_map_of(s2: f64, c2: f64, s3: f64, c3: f64) -> [[f64; 3]; 3] {
    [[c3 * c2, -s3, 0.0], [s3 * c2, c3, 0.0], [-s2, 0.0, 1.0]]
}

/// S(ψ)⁻¹: angle rates from the angular velocity. None at pitch ±90°.
#[inline(always)]
fn angle_rate_inverse(pose: &[f64; DOF]) -> Option<[[f64; 3]; 3]> {
    let (s2, c2) = (libm::sin(pose[4]), libm::cos(pose[4]));
    let (s3, c3) = (libm::sin(pose[5]), libm::cos(pose[5]));
    angle_rate_inverse_of(s2, c2, s3, c3)
}

/// S(ψ) at the pose of `geometry`.
#[inline(always)]
fn angle_rate_map_at(geometry: &Geometry) -> [[f64; 3]; 3] {
    let [s2, c2, s3, c3] = geometry.pitch_yaw;
    angle_rate_map_of(s2, c2, s3, c3)
}

/// S(ψ)⁻¹ at the pose of `geometry`. None at pitch ±90°.
#[inline(always)]
fn angle_rate_inverse_at(geometry: &Geometry) -> Option<[[f64; 3]; 3]> {
    let [s2, c2, s3, c3] = geometry.pitch_yaw;
    angle_rate_inverse_of(s2, c2, s3, c3)
}

/// S(ψ)⁻¹ from the sines and cosines of pitch and yaw. None at pitch ±90°.
#[inline(always)]
fn angle_rate_inverse_of(s2: f64, c2: f64, s3: f64, c3: f64) -> Option<[[f64; 3]; 3]> {
    if !(libm::fabs(c2) > 1e-9) {
        return None;
    }
    let k = 1.0 / c2;
    Some([[c3 * k, s3 * k, 0.0], [-s3, c3, 0.0], [c3 * s2 * k, s3 * s2 * k, 1.0]])
}

/// The twist ẋ = S_x ṗ = [ṗ; S(ψ) ψ̇] of the pose rates ṗ at the pose of `geometry`.
#[inline(always)]
fn twist_at(geometry: &Geometry, pose_rates: &[f64; DOF]) -> [f64; DOF] {
    let mut twist = *pose_rates;
    let angle_rates = [pose_rates[3], pose_rates[4], pose_rates[5]];
    for (w, row) in twist.iter_mut().skip(3).zip(angle_rate_map_at(geometry).iter()) {
        *w = row[0] * angle_rates[0] + row[1] * angle_rates[1] + row[2] * angle_rates[2];
    }
    twist
}

/// ∂l/∂x = −Wᵀ S_x with S_x = diag(I₃, S(ψ)) (m × n), using S's zeros.
fn length_jacobian(geometry: &Geometry) -> [[f64; DOF]; CABLES] {
    let (w, s) = (&geometry.wrench, angle_rate_map_at(geometry));
    [
        [
            -w[0][0],
            -w[1][0],
            -w[2][0],
            -(w[3][0] * s[0][0] + w[4][0] * s[1][0] + w[5][0] * s[2][0]),
            -(w[3][0] * s[0][1] + w[4][0] * s[1][1]),
            -w[5][0],
        ],
        [
            -w[0][1],
            -w[1][1],
            -w[2][1],
            -(w[3][1] * s[0][0] + w[4][1] * s[1][0] + w[5][1] * s[2][0]),
            -(w[3][1] * s[0][1] + w[4][1] * s[1][1]),
            -w[5][1],
        ],
        [
            -w[0][2],
            -w[1][2],
            -w[2][2],
            -(w[3][2] * s[0][0] + w[4][2] * s[1][0] + w[5][2] * s[2][0]),
            -(w[3][2] * s[0][1] + w[4][2] * s[1][1]),
            -w[5][2],
        ],
        [
            -w[0][3],
            -w[1][3],
            -w[2][3],
            -(w[3][3] * s[0][0] + w[4][3] * s[1][0] + w[5][3] * s[2][0]),
            -(w[3][3] * s[0][1] + w[4][3] * s[1][1]),
            -w[5][3],
        ],
        [
            -w[0][4],
            -w[1][4],
            -w[2][4],
            -(w[3][4] * s[0][0] + w[4][4] * s[1][0] + w[5][4] * s[2][0]),
            -(w[3][4] * s[0][1] + w[4][4] * s[1][1]),
            -w[5][4],
        ],
        [
            -w[0][5],
            -w[1][5],
            -w[2][5],
            -(w[3][5] * s[0][0] + w[4][5] * s[1][0] + w[5][5] * s[2][0]),
            -(w[3][5] * s[0][1] + w[4][5] * s[1][1]),
            -w[5][5],
        ],
        [
            -w[0][6],
            -w[1][6],
            -w[2][6],
            -(w[3][6] * s[0][0] + w[4][6] * s[1][0] + w[5][6] * s[2][0]),
            -(w[3][6] * s[0][1] + w[4][6] * s[1][1]),
            -w[5][6],
        ],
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
