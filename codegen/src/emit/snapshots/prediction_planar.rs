// Snapshot of what `prediction` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// The MPC's QP at one state, and what ẋ_MPC needs. The controller
/// keeps one as scratch that each step overwrites whole, so two
/// compare equal and it prints as `Prediction { .. }`.
#[derive(Clone, Copy)]
struct Prediction {
    /// H_c (eq. 11).
    hessian: [[f64; QP_SIZE]; QP_SIZE],
    /// d (eq. 11).
    gradient: [f64; QP_SIZE],
    /// B_v = Δt M⁻¹W, the velocity rows of B.
    b_v: [[f64; CABLES]; DOF],
    /// ν + b v_v: the velocity rows of A^b y + Σ_{i<b} A^i v, the free velocity at the end of the first control move (b = MOVE_BLOCKING periods; with b = 1, of A y + v).
    free_velocity: [f64; DOF],
}

impl PartialEq for Prediction {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl core::fmt::Debug for Prediction {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Prediction { .. }")
    }
}

impl Prediction {
    /// All zeros: the controller's before its first step.
    const ZERO: Prediction = Prediction {
        hessian: [[0.0; QP_SIZE]; QP_SIZE],
        gradient: [0.0; QP_SIZE],
        b_v: [[0.0; CABLES]; DOF],
        free_velocity: [0.0; DOF],
    };
}

/// Eq. (3) at the state the first set-point acts on: the pose rows of
/// B and v (P = Δt T B_v, v_p = Δt T v_v), the velocity rows' v_v and
/// Tν; B_v itself is written into the `Prediction`.
struct DiscreteModel {
    /// P = Δt T B_v.
    p: [[f64; CABLES]; DOF],
    /// v_p = Δt T v_v.
    v_p: [f64; DOF],
    /// Tν.
    t_nu: [f64; DOF],
    /// v_v = Δt M⁻¹(g − Cẋ).
    v_v: [f64; DOF],
}

/// Eqs. 3-11: the discrete model at y = [pose; twist], the condensed
/// prediction and H_c, d of the QP, in the block structure of A (see the
/// generator's `emit::prediction`), written into `out` in place (the QP
/// is kilobytes): every entry of it, whatever it held (None, at a
/// singular orientation, before any is written).
fn mpc_qp(
    pose: &[f64; DOF],
    twist: &[f64; DOF],
    per_tension: &[[f64; CABLES]; DOF],
    free_accel: &[f64; DOF],
    reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
    previous: &[f64; CABLES],
    out: &mut Prediction,
) -> Option<()> {
    let Prediction { hessian, gradient, b_v, free_velocity } = out;
    let model = discrete_model(twist, per_tension, free_accel, b_v)?;
    condensed_gradient(pose, twist, &model, b_v, reference, previous, gradient);
    condensed_hessian(&model.p, b_v, hessian);
    let v_v = &model.v_v;

    // eq. (3): velocity rows of A y + v, for ẋ_MPC
    free_velocity[0] = twist[0] + v_v[0];
    free_velocity[1] = twist[1] + v_v[1];
    free_velocity[2] = twist[2] + v_v[2];
    Some(())
}

/// Eq. (3): the discrete model at the measured state (advanced over
/// the declared delay, if any). None at a singular orientation.
#[inline(always)]
fn discrete_model(
    twist: &[f64; DOF],
    per_tension: &[[f64; CABLES]; DOF],
    free_accel: &[f64; DOF],
    b_v: &mut [[f64; CABLES]; DOF],
) -> Option<DiscreteModel> {
    let mut v_v = [0.0; DOF];
    let mut p = [[0.0; CABLES]; DOF];
    let mut v_p = [0.0; DOF];
    let mut t_nu = [0.0; DOF];

    // eq. (3): velocity rows of B and v, B_v = Δt M⁻¹W and v_v = Δt M⁻¹(g − Cẋ)
    b_v[0][0] = 0.01 * per_tension[0][0];
    b_v[0][1] = 0.01 * per_tension[0][1];
    b_v[0][2] = 0.01 * per_tension[0][2];
    b_v[0][3] = 0.01 * per_tension[0][3];
    v_v[0] = 0.01 * free_accel[0];
    b_v[1][0] = 0.01 * per_tension[1][0];
    b_v[1][1] = 0.01 * per_tension[1][1];
    b_v[1][2] = 0.01 * per_tension[1][2];
    b_v[1][3] = 0.01 * per_tension[1][3];
    v_v[1] = 0.01 * free_accel[1];
    b_v[2][0] = 0.01 * per_tension[2][0];
    b_v[2][1] = 0.01 * per_tension[2][1];
    b_v[2][2] = 0.01 * per_tension[2][2];
    b_v[2][3] = 0.01 * per_tension[2][3];
    v_v[2] = 0.01 * free_accel[2];

    // eq. (3): pose rows of B and v, P = Δt T B_v and v_p = Δt T v_v, and Tν (T: twist to pose rate)
    p[0][0] = 0.01 * b_v[0][0];
    p[0][1] = 0.01 * b_v[0][1];
    p[0][2] = 0.01 * b_v[0][2];
    p[0][3] = 0.01 * b_v[0][3];
    v_p[0] = 0.01 * v_v[0];
    t_nu[0] = twist[0];
    p[1][0] = 0.01 * b_v[1][0];
    p[1][1] = 0.01 * b_v[1][1];
    p[1][2] = 0.01 * b_v[1][2];
    p[1][3] = 0.01 * b_v[1][3];
    v_p[1] = 0.01 * v_v[1];
    t_nu[1] = twist[1];
    p[2][0] = 0.01 * b_v[2][0];
    p[2][1] = 0.01 * b_v[2][1];
    p[2][2] = 0.01 * b_v[2][2];
    p[2][3] = 0.01 * b_v[2][3];
    v_p[2] = 0.01 * v_v[2];
    t_nu[2] = twist[2];
    Some(DiscreteModel { p, v_p, t_nu, v_v })
}

/// Eqs. (4), (5), (11): the free response's errors against Y_d from
/// the state y = [pose; twist], their weighted sums per input block, and d.
#[inline(always)]
fn condensed_gradient(
    pose: &[f64; DOF],
    twist: &[f64; DOF],
    model: &DiscreteModel,
    b_v: &[[f64; CABLES]; DOF],
    reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
    previous: &[f64; CABLES],
    gradient: &mut [f64; QP_SIZE],
) {
    let DiscreteModel { p, v_p, v_v, t_nu, .. } = model;

    // eq. (4) with U = 0, minus Y_d: the free response's error e_k = D_k y + F_k − y_d,k
    let e_pose_1: [f64; DOF] = [
        pose[0] + 0.01 * t_nu[0] + v_p[0] - reference[0][0],
        pose[1] + 0.01 * t_nu[1] + v_p[1] - reference[0][1],
        pose[2] + 0.01 * t_nu[2] + v_p[2] - reference[0][2],
    ];
    let e_vel_1: [f64; DOF] = [
        twist[0] + v_v[0] - reference[0][3],
        twist[1] + v_v[1] - reference[0][4],
        twist[2] + v_v[2] - reference[0][5],
    ];
    let e_pose_2: [f64; DOF] = [
        pose[0] + 0.02 * t_nu[0] + 3.0 * v_p[0] - reference[1][0],
        pose[1] + 0.02 * t_nu[1] + 3.0 * v_p[1] - reference[1][1],
        pose[2] + 0.02 * t_nu[2] + 3.0 * v_p[2] - reference[1][2],
    ];
    let e_vel_2: [f64; DOF] = [
        twist[0] + 2.0 * v_v[0] - reference[1][3],
        twist[1] + 2.0 * v_v[1] - reference[1][4],
        twist[2] + 2.0 * v_v[2] - reference[1][5],
    ];

    // eqs. (5), (11): K_Y-weighted error sums of each input block j, Σ_k α_kj e_k^p and Σ_k β_kj e_k^v
    let s_pose_0: [f64; DOF] = [
        1865000.0 * (e_pose_1[0] + 3.0 * e_pose_2[0]),
        2345000.0 * (e_pose_1[1] + 3.0 * e_pose_2[1]),
        2091000.0 * (e_pose_1[2] + 3.0 * e_pose_2[2]),
    ];
    let s_vel_0: [f64; DOF] = [
        37300.0 * (e_vel_1[0] + 2.0 * e_vel_2[0]),
        46890.0 * (e_vel_1[1] + 2.0 * e_vel_2[1]),
        41820.0 * (e_vel_1[2] + 2.0 * e_vel_2[2]),
    ];

    // eq. (11): d = Eᵀ K_Y (D y + F − Y_d) − k_Δu Qᵀ z
    gradient[0] = p[0][0] * s_pose_0[0] + b_v[0][0] * s_vel_0[0] + p[1][0] * s_pose_0[1]
        + b_v[1][0] * s_vel_0[1] + p[2][0] * s_pose_0[2] + b_v[2][0] * s_vel_0[2]
        - 0.831 * previous[0];
    gradient[1] = p[0][1] * s_pose_0[0] + b_v[0][1] * s_vel_0[0] + p[1][1] * s_pose_0[1]
        + b_v[1][1] * s_vel_0[1] + p[2][1] * s_pose_0[2] + b_v[2][1] * s_vel_0[2]
        - 0.831 * previous[1];
    gradient[2] = p[0][2] * s_pose_0[0] + b_v[0][2] * s_vel_0[0] + p[1][2] * s_pose_0[1]
        + b_v[1][2] * s_vel_0[1] + p[2][2] * s_pose_0[2] + b_v[2][2] * s_vel_0[2]
        - 0.831 * previous[2];
    gradient[3] = p[0][3] * s_pose_0[0] + b_v[0][3] * s_vel_0[0] + p[1][3] * s_pose_0[1]
        + b_v[1][3] * s_vel_0[1] + p[2][3] * s_pose_0[2] + b_v[2][3] * s_vel_0[2]
        - 0.831 * previous[3];
}

/// Eq. (11): H_c from the Gram matrices of P and B_v, block by block.
#[inline(always)]
fn condensed_hessian(
    p: &[[f64; CABLES]; DOF],
    b_v: &[[f64; CABLES]; DOF],
    hessian: &mut [[f64; QP_SIZE]; QP_SIZE],
) {
    let mut g_p = [[0.0; CABLES]; CABLES];
    let mut g_v = [[0.0; CABLES]; CABLES];

    // eq. (11): Gram matrices G_P = Pᵀ diag(w_p) P and G_V = B_vᵀ diag(w_v) B_v
    g_p[0][0] = 1865000.0 * p[0][0] * p[0][0] + 2345000.0 * p[1][0] * p[1][0]
        + 2091000.0 * p[2][0] * p[2][0];
    g_v[0][0] = 37300.0 * b_v[0][0] * b_v[0][0] + 46890.0 * b_v[1][0] * b_v[1][0]
        + 41820.0 * b_v[2][0] * b_v[2][0];
    g_p[0][1] = 1865000.0 * p[0][0] * p[0][1] + 2345000.0 * p[1][0] * p[1][1]
        + 2091000.0 * p[2][0] * p[2][1];
    g_v[0][1] = 37300.0 * b_v[0][0] * b_v[0][1] + 46890.0 * b_v[1][0] * b_v[1][1]
        + 41820.0 * b_v[2][0] * b_v[2][1];
    g_p[0][2] = 1865000.0 * p[0][0] * p[0][2] + 2345000.0 * p[1][0] * p[1][2]
        + 2091000.0 * p[2][0] * p[2][2];
    g_v[0][2] = 37300.0 * b_v[0][0] * b_v[0][2] + 46890.0 * b_v[1][0] * b_v[1][2]
        + 41820.0 * b_v[2][0] * b_v[2][2];
    g_p[0][3] = 1865000.0 * p[0][0] * p[0][3] + 2345000.0 * p[1][0] * p[1][3]
        + 2091000.0 * p[2][0] * p[2][3];
    g_v[0][3] = 37300.0 * b_v[0][0] * b_v[0][3] + 46890.0 * b_v[1][0] * b_v[1][3]
        + 41820.0 * b_v[2][0] * b_v[2][3];
    g_p[1][1] = 1865000.0 * p[0][1] * p[0][1] + 2345000.0 * p[1][1] * p[1][1]
        + 2091000.0 * p[2][1] * p[2][1];
    g_v[1][1] = 37300.0 * b_v[0][1] * b_v[0][1] + 46890.0 * b_v[1][1] * b_v[1][1]
        + 41820.0 * b_v[2][1] * b_v[2][1];
    g_p[1][2] = 1865000.0 * p[0][1] * p[0][2] + 2345000.0 * p[1][1] * p[1][2]
        + 2091000.0 * p[2][1] * p[2][2];
    g_v[1][2] = 37300.0 * b_v[0][1] * b_v[0][2] + 46890.0 * b_v[1][1] * b_v[1][2]
        + 41820.0 * b_v[2][1] * b_v[2][2];
    g_p[1][3] = 1865000.0 * p[0][1] * p[0][3] + 2345000.0 * p[1][1] * p[1][3]
        + 2091000.0 * p[2][1] * p[2][3];
    g_v[1][3] = 37300.0 * b_v[0][1] * b_v[0][3] + 46890.0 * b_v[1][1] * b_v[1][3]
        + 41820.0 * b_v[2][1] * b_v[2][3];
    g_p[2][2] = 1865000.0 * p[0][2] * p[0][2] + 2345000.0 * p[1][2] * p[1][2]
        + 2091000.0 * p[2][2] * p[2][2];
    g_v[2][2] = 37300.0 * b_v[0][2] * b_v[0][2] + 46890.0 * b_v[1][2] * b_v[1][2]
        + 41820.0 * b_v[2][2] * b_v[2][2];
    g_p[2][3] = 1865000.0 * p[0][2] * p[0][3] + 2345000.0 * p[1][2] * p[1][3]
        + 2091000.0 * p[2][2] * p[2][3];
    g_v[2][3] = 37300.0 * b_v[0][2] * b_v[0][3] + 46890.0 * b_v[1][2] * b_v[1][3]
        + 41820.0 * b_v[2][2] * b_v[2][3];
    g_p[3][3] = 1865000.0 * p[0][3] * p[0][3] + 2345000.0 * p[1][3] * p[1][3]
        + 2091000.0 * p[2][3] * p[2][3];
    g_v[3][3] = 37300.0 * b_v[0][3] * b_v[0][3] + 46890.0 * b_v[1][3] * b_v[1][3]
        + 41820.0 * b_v[2][3] * b_v[2][3];
    // eq. (11): H_c = Eᵀ K_Y E + K_U + k_Δu QᵀQ, block [j, l] = C₁ G_P + C₂ G_V + constant
    // block [0, 0]: C₁ = 10, C₂ = 5, K_U δ_jl + k_Δu (QᵀQ)_jl = 0.8312493 on its diagonal
    hessian[0][0] = 0.8312493 + 10.0 * g_p[0][0] + 5.0 * g_v[0][0];
    set_symmetric(hessian, 0, 1, 10.0 * g_p[0][1] + 5.0 * g_v[0][1]);
    set_symmetric(hessian, 0, 2, 10.0 * g_p[0][2] + 5.0 * g_v[0][2]);
    set_symmetric(hessian, 0, 3, 10.0 * g_p[0][3] + 5.0 * g_v[0][3]);
    hessian[1][1] = 0.8312493 + 10.0 * g_p[1][1] + 5.0 * g_v[1][1];
    set_symmetric(hessian, 1, 2, 10.0 * g_p[1][2] + 5.0 * g_v[1][2]);
    set_symmetric(hessian, 1, 3, 10.0 * g_p[1][3] + 5.0 * g_v[1][3]);
    hessian[2][2] = 0.8312493 + 10.0 * g_p[2][2] + 5.0 * g_v[2][2];
    set_symmetric(hessian, 2, 3, 10.0 * g_p[2][3] + 5.0 * g_v[2][3]);
    hessian[3][3] = 0.8312493 + 10.0 * g_p[3][3] + 5.0 * g_v[3][3];
}
