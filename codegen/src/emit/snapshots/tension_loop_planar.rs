// Snapshot of what `tension_loop` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// Section III-B: l̇_cmd = −Wᵀ ẋ_MPC − k_p e − k_i ∫e (e = τ_d − τ, anti-windup
/// on ∫e), turned into motor velocities q̇_d = l̇_cmd · G / r within ±MAX_MOTOR_VELOCITY.
fn tension_loop(
    integral: &mut [f64; CABLES],
    setpoints: &[f64; CABLES],
    measured: &[f64; CABLES],
    w: &[[f64; CABLES]; DOF],
    twist: &[f64; DOF],
) -> [f64; CABLES] {
    let mut commands = [0.0; CABLES];
    let feed_forward = -(w[0][0] * twist[0] + w[1][0] * twist[1] + w[2][0] * twist[2]);
    let error = setpoints[0] - measured[0];
    integral[0] = clamp(
        integral[0] + error * DT,
        -TENSION_INTEGRAL_LIMIT,
        TENSION_INTEGRAL_LIMIT,
    );
    let rate = feed_forward - TENSION_KP * error - TENSION_KI * integral[0];
    commands[0] = clamp(
        rate * MOTOR_RADIANS_PER_LENGTH,
        -MAX_MOTOR_VELOCITY,
        MAX_MOTOR_VELOCITY,
    );
    let feed_forward = -(w[0][1] * twist[0] + w[1][1] * twist[1] + w[2][1] * twist[2]);
    let error = setpoints[1] - measured[1];
    integral[1] = clamp(
        integral[1] + error * DT,
        -TENSION_INTEGRAL_LIMIT,
        TENSION_INTEGRAL_LIMIT,
    );
    let rate = feed_forward - TENSION_KP * error - TENSION_KI * integral[1];
    commands[1] = clamp(
        rate * MOTOR_RADIANS_PER_LENGTH,
        -MAX_MOTOR_VELOCITY,
        MAX_MOTOR_VELOCITY,
    );
    let feed_forward = -(w[0][2] * twist[0] + w[1][2] * twist[1] + w[2][2] * twist[2]);
    let error = setpoints[2] - measured[2];
    integral[2] = clamp(
        integral[2] + error * DT,
        -TENSION_INTEGRAL_LIMIT,
        TENSION_INTEGRAL_LIMIT,
    );
    let rate = feed_forward - TENSION_KP * error - TENSION_KI * integral[2];
    commands[2] = clamp(
        rate * MOTOR_RADIANS_PER_LENGTH,
        -MAX_MOTOR_VELOCITY,
        MAX_MOTOR_VELOCITY,
    );
    let feed_forward = -(w[0][3] * twist[0] + w[1][3] * twist[1] + w[2][3] * twist[2]);
    let error = setpoints[3] - measured[3];
    integral[3] = clamp(
        integral[3] + error * DT,
        -TENSION_INTEGRAL_LIMIT,
        TENSION_INTEGRAL_LIMIT,
    );
    let rate = feed_forward - TENSION_KP * error - TENSION_KI * integral[3];
    commands[3] = clamp(
        rate * MOTOR_RADIANS_PER_LENGTH,
        -MAX_MOTOR_VELOCITY,
        MAX_MOTOR_VELOCITY,
    );
    commands
}
