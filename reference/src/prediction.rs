//! Condensed prediction (eq. 4) and the MPC's quadratic program (eqs. 5-11).
//!
//! Holding A, B, v over the horizon, the recursion of eq. (3) gives
//! Y = D y + E U + F (eq. 4), where block row k = 1..h_p predicts y(t+kΔt).
//! The input of period i (i = 0..h_p−1) is the control move
//! j(i) = min(⌊i / b⌋, h_c − 1): with move blocking b each of the first
//! h_c − 1 moves is held for b periods and the last to the end of the
//! horizon (b = 1 is the paper's τ(t+k) = τ(t+h_c−1) for k ≥ h_c):
//!
//! ```text
//! D_k      = A^k
//! F_k      = Σ_{i=0}^{k−1} A^i v
//! E_{k,j}  = Σ_{i<k, j(i)=j} A^{k−1−i} B
//! ```
//!
//! With b = 1, E_{k,j} = A^{k−1−j} B for j < h_c−1 and j ≤ k−1, and the
//! last block column collects every input held after the control horizon
//! (the "sums of powers" of the paper's E). Blocking is how a sampling
//! time shorter than the one a tuning was made at keeps its horizons in
//! seconds with the same h_c (`crate::tuning`, "sampling time").
//!
//! The cost J = J_Y + J_U + J_D (eqs. 5-7), with ΔU = Q U − z (eq. 9) and
//! K_D = k_Δu I, is, up to terms that do not depend on U and a factor 2,
//! the QP of eq. (11):
//!
//! ```text
//! min ½ Uᵀ H_c U + dᵀ U     s.t.  τ_min ≤ U ≤ τ_max
//! H_c = Eᵀ K_Y E + K_U + Qᵀ K_D Q
//! d   = Eᵀ K_Y (D y + F − Y_d) − Qᵀ K_D z
//! ```
//!
//! This module builds every matrix explicitly and generically, as the
//! readable reference for the generated code (which exploits A's structure).

use crate::discrete::DiscreteModel;
use crate::qp::BoxQp;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// D, E, F of eq. (4).
#[derive(Clone, Debug)]
pub struct CondensedPrediction {
    /// D (2n·h_p × 2n).
    pub d: DMatrix<f64>,
    /// E (2n·h_p × m·h_c).
    pub e: DMatrix<f64>,
    /// F (2n·h_p).
    pub f: DVector<f64>,
}

impl CondensedPrediction {
    /// Y = D y + E U + F.
    pub fn predict(&self, state: &DVector<f64>, inputs: &DVector<f64>) -> DVector<f64> {
        &self.d * state + &self.e * inputs + &self.f
    }
}

/// D, E, F over `prediction_horizon` steps with `control_horizon` free
/// inputs, each but the last held for `move_blocking` periods.
pub fn condensed_prediction(
    model: &DiscreteModel,
    prediction_horizon: usize,
    control_horizon: usize,
    move_blocking: usize,
) -> CondensedPrediction {
    let s = model.a.nrows();
    let m = model.b.ncols();
    let (hp, hc) = (prediction_horizon, control_horizon);
    // powers[i] = A^i, i = 0..=h_p
    let mut powers = vec![DMatrix::identity(s, s)];
    for i in 1..=hp {
        let next = &model.a * &powers[i - 1];
        powers.push(next);
    }
    // partial sums of A^i v: sum_v[k] = Σ_{i<k} A^i v
    let mut sum_v = vec![DVector::zeros(s)];
    for i in 0..hp {
        let nv = &sum_v[i] + &powers[i] * &model.v;
        sum_v.push(nv);
    }
    // powers_b[q] = A^q B, q = 0..h_p−1: each is a term of many blocks of E.
    let powers_b: Vec<DMatrix<f64>> = powers[..hp].iter().map(|p| p * &model.b).collect();
    let blocking = move_blocking.max(1);
    let mut d = DMatrix::zeros(s * hp, s);
    let mut e = DMatrix::zeros(s * hp, m * hc);
    let mut f = DVector::zeros(s * hp);
    for k in 1..=hp {
        let row = (k - 1) * s;
        d.view_mut((row, 0), (s, s)).copy_from(&powers[k]);
        f.rows_mut(row, s).copy_from(&sum_v[k]);
        for i in 0..k {
            let j = (i / blocking).min(hc.saturating_sub(1));
            let mut block = e.view_mut((row, j * m), (s, m));
            block += &powers_b[k - 1 - i];
        }
    }
    CondensedPrediction { d, e, f }
}

/// Q of eq. (9) (m·h_c square): identity blocks on the diagonal, −I below.
pub fn tension_difference_matrix(cables: usize, control_horizon: usize) -> DMatrix<f64> {
    let size = cables * control_horizon;
    DMatrix::from_fn(size, size, |i, j| {
        if i == j {
            1.0
        } else if i == j + cables {
            -1.0
        } else {
            0.0
        }
    })
}

/// The MPC's box QP (eq. 11) at one state.
///
/// * `state`: y(t) = [pose; twist];
/// * `reference`: Y_d, the desired states at t+Δt … t+h_pΔt (2n·h_p values);
/// * `previous_tension`: τ(t−Δt), the z of eq. (9) (m values).
pub fn mpc_qp(
    robot: &Robot,
    prediction: &CondensedPrediction,
    state: &DVector<f64>,
    reference: &DVector<f64>,
    previous_tension: &DVector<f64>,
) -> BoxQp {
    let m = robot.cable_count();
    let hc = robot.mpc.control_horizon;
    let hp = robot.mpc.prediction_horizon;
    let size = m * hc;
    let state_weights = DVector::from_iterator(
        robot.state_dim() * hp,
        (0..hp).flat_map(|_| robot.mpc.state_weights.iter().copied()),
    );
    let k_y = DMatrix::from_diagonal(&state_weights);
    let k_d = robot.mpc.tension_rate_weight;
    let q = tension_difference_matrix(m, hc);
    let mut z = DVector::zeros(size);
    z.rows_mut(0, m).copy_from(previous_tension);

    let e_t_ky = prediction.e.transpose() * &k_y;
    let hessian = &e_t_ky * &prediction.e
        + DMatrix::identity(size, size) * robot.mpc.tension_weight
        + q.transpose() * &q * k_d;
    let free_error = &prediction.d * state + &prediction.f - reference;
    let gradient = &e_t_ky * free_error - q.transpose() * z * k_d;
    BoxQp {
        hessian,
        gradient,
        lower: DVector::from_element(size, robot.tension_min),
        upper: DVector::from_element(size, robot.tension_max),
    }
}

/// Y_d for holding `pose` at rest over the whole prediction horizon.
pub fn hold_reference(robot: &Robot, pose: &DVector<f64>) -> DVector<f64> {
    let n = robot.dof();
    let hp = robot.mpc.prediction_horizon;
    let mut y = DVector::zeros(2 * n * hp);
    for k in 0..hp {
        y.rows_mut(2 * n * k, n).copy_from(pose);
    }
    y
}

/// The MPC's problem of holding `pose` at rest, with `previous_tension` as z.
///
/// Returns None where the model cannot be built (pitch at ±90°).
pub fn holding_qp(
    robot: &Robot,
    pose: &DVector<f64>,
    previous_tension: &DVector<f64>,
) -> Option<BoxQp> {
    let n = robot.dof();
    let mut state = DVector::zeros(2 * n);
    state.rows_mut(0, n).copy_from(pose);
    let model = crate::discrete::discrete_model(robot, &state).ok()?;
    let prediction = condensed_prediction(
        &model,
        robot.mpc.prediction_horizon,
        robot.mpc.control_horizon,
        robot.mpc.move_blocking,
    );
    Some(mpc_qp(
        robot,
        &prediction,
        &state,
        &hold_reference(robot, pose),
        previous_tension,
    ))
}
