//! What each field of a description may hold, as the messages' "expected …".

/// A dotted path with its indices dropped: `cables[3].frame` → `cables[].frame`.
pub fn generic_path(path: &str) -> String {
    let mut normal = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                normal.push('[');
            }
            ']' => {
                in_index = false;
                normal.push(']');
            }
            _ if in_index => {}
            _ => normal.push(c),
        }
    }
    normal
}

/// What a field may hold, for messages ("expected …"). Indices are ignored: `cables[3].frame` → `cables[].frame`.
pub fn help(path: &str) -> &'static str {
    let normal = generic_path(path);
    match normal.as_str() {
        "" => "a mapping with name, motion, gravity, platform, cables, tension and home (and optionally mpc, drives, tension_loop, forward_kinematics, plant, generator)",
        "name" => "an identifier: ASCII letters, digits and _, not starting with a digit, at most 64 characters, not a Rust keyword",
        "motion" => "`spatial` (n = 6) or `planar` (n = 3)",
        "gravity" => "[gx, gy, gz] in m/s² ([gx, gy] for planar motion)",
        "platform" => "a mapping with mass, inertia and optionally center_of_mass",
        "platform.mass" => "the platform mass in kg, a number > 0",
        "platform.center_of_mass" => "[x, y, z] in m, platform frame ([x, y] for planar motion)",
        "platform.inertia" | "platform.inertia[]" => "the inertia about the centre of mass in kg m²: [ixx, iyy, izz] or a symmetric positive definite 3x3 [[..], [..], [..]] (planar motion: also izz alone)",
        "cables" => "a list of cables, each a mapping {frame: [..], platform: [..]}",
        "cables[]" => "a mapping {frame: [..], platform: [..]}",
        "cables[].frame" => "the drawing point A_i: [x, y, z] in m, base frame ([x, y] for planar motion)",
        "cables[].platform" => "the attachment point B_i: [x, y, z] in m, platform frame ([x, y] for planar motion)",
        "tension" => "a mapping {min: N, max: N}",
        "tension.min" => "the minimum cable tension in N, a number >= 0 and below tension.max",
        "tension.max" => "the maximum cable tension in N, a number above tension.min",
        "home" => "the home pose: [x, y, z, roll, pitch, yaw] in m and rad ([x, y, angle] for planar motion)",
        "mpc" => "a mapping with optional dt, prediction_horizon, control_horizon, move_blocking, weights, qp_max_iterations, previous_tension and disturbance_gain (each derived from the robot when absent: `cdpr check` prints them)",
        "mpc.dt" => "the MPC sampling time in s, a number > 0 (default 0.01)",
        "mpc.prediction_horizon" => "h_p, a whole number from 1 to 100 (default 6 · move_blocking, or more to fit h_c's moves)",
        "mpc.control_horizon" => "h_c, a whole number from 1 to h_p (default 3, or h_p if smaller)",
        "mpc.move_blocking" => "b, the periods each of the first h_c − 1 control moves is held for (the last to the end of the horizon), a whole number from 1 to 16 with b <= h_p and (h_c − 1) · b < h_p (default: the moves 0.01 s long, round(0.01 s / dt) below 10 ms, else 1; 1 when prediction_horizon is given)",
        "mpc.weights" => "a mapping with optional state: [..], tension: .. and tension_rate: .. (each derived from the robot when absent)",
        "mpc.weights.state" => "the K_Y diagonal: 2n numbers >= 0 (pose, then velocity; default derived from the robot's authority, see `cdpr check`)",
        "mpc.weights.tension" => "K_U = tension · I, a number >= 0 (default 3e-4 · tension_rate)",
        "mpc.weights.tension_rate" => "k_Δu, a number >= 0 (default 3e4 / (tension.max − tension.min)²)",
        "mpc.qp_max_iterations" => "a whole number from 1 to 10000 (default 3·m·h_c + 10)",
        "mpc.previous_tension" => "`commanded` (default) or `measured`",
        "drives" => "a mapping with optional drum_radius, gear_ratio, max_motor_velocity, counts_per_revolution, direction, tension_sensor_range, fault_hold_time and cable_stiffness",
        "drives.drum_radius" => "the winch drum radius in m, a number > 0 (default 0.05)",
        "drives.gear_ratio" => "motor turns per drum turn, a number > 0 (default 10)",
        "drives.max_motor_velocity" => "the largest motor speed in rad/s, a number > 0 (default 400)",
        "drives.counts_per_revolution" => "encoder counts per motor revolution, a number > 0 (default: none, the drives report radians)",
        "drives.direction" => "one entry per cable, 1 where a positive drive reading pays the cable out and -1 where it reels it in (default all 1)",
        "drives.tension_sensor_range" => "[lo, hi] in N with lo <= tension.min and hi >= tension.max: load-pin readings outside it are faults (default [-tension.max/10, 2·tension.max])",
        "drives.fault_hold_time" => "seconds of controlled hold on a persisting fault before the motors stop, a number >= 0 (default 0.5)",
        "drives.stuck_tension_time" => "how long a load pin may repeat its reading bit for bit before it counts as stuck, in s, a number >= 0 (0: never; default 0.25)",
        "drives.actuation_delay" => "the time from reading the sensors to the new command acting, in s, a number >= 0 of at most 10 control periods (default 0); the MPC predicts its state over it and the tension loop counts the corrections in flight",
        "drives.velocity_time_constant" => "the drives' velocity loop as a first-order lag, in s, a number >= 0 of at most 10 control periods (default 0)",
        "drives.load_pin_filter" => "the time constant of the load-pin amplifiers' first-order filter, in s, a number >= 0 of at most 10 control periods (default 0)",
        "drives.relaxation_fraction" => "f of the cables' fast relaxation, a number from 1e-6 to 10 given with drives.relaxation_time and drives.cable_stiffness: a cable is (1 + f)·EA stiff against changes faster than relaxation_time and EA against slower ones, and the length model's stretch follows the tensions through that (default none)",
        "drives.relaxation_time" => "T of the cables' fast relaxation in s, a number from 1e-4 to 10 given with drives.relaxation_fraction (default none)",
        "drives.cable_damping" => "the cables' damping c in N s/m, a number > 0 given with drives.cable_stiffness, so that the twist accounts for the cables' stretch rate (default 2e-3 s · cable_stiffness)",
        "mpc.disturbance_gain" => "the gain L of the disturbance estimate, a number from 0 (off) to 1 (default 1 − exp(−dt / 0.1 s))",
        "drives.cable_stiffness" => "the cables' axial stiffness EA in N, a number > 0, so that lengths account for stretch under the measured tensions (default 250 · tension.max)",
        "tension_loop" => "a mapping with optional kp, ki and integral_limit",
        "tension_loop.kp" => "the proportional gain in (m/s)/N, a number >= 0 (default 0.125 · l_min / (EA · dt), from the stiffest cable at home)",
        "tension_loop.ki" => "the integral gain in (m/s)/(N s), a number >= 0 (default kp / (100 · dt))",
        "tension_loop.integral_limit" => "the bound on the tension-error integral in N s, a number >= 0 (default (tension.max − tension.min) / 4 · 1 s)",
        "forward_kinematics" => "a mapping with optional max_iterations, tolerance and residual_limit",
        "forward_kinematics.max_iterations" => "a whole number from 1 to 1000 (default 30)",
        "forward_kinematics.tolerance" => "the Gauss-Newton tolerance in m and rad (on the last step, or on the error its contraction with the one before estimates), a number > 0 (default 1e-10)",
        "forward_kinematics.residual_limit" => "the largest cable-length residual in m taken as consistent, a number > 0 (default 0.01)",
        "generator" => "a mapping of code-generation options: kernels",
        "generator.kernels" => "`auto` (default: unrolled up to 4 QP variables, loops above), `unrolled` or `loops`",
        "plant" => "a mapping of the simulated plant's parameters: cable_stiffness, cable_damping, integration_step, winch_time_constant, max_motor_acceleration, encoder_counts_per_revolution, load_pin_noise, seed, and the realistic plant's realistic and model_error",
        "plant.cable_stiffness" => "the plant's cable stiffness EA in N, a number > 0 (default: drives.cable_stiffness)",
        "plant.cable_damping" => "the plant's cable damping in N s/m, a number >= 0 (default: drives.cable_damping)",
        "plant.integration_step" => "the plant's RK4 step in s, a number > 0, at most mpc.dt and at least mpc.dt / 1e4 (default 2e-4, shorter where the stiffest cable mode needs it; the simulator refuses a step too long for that mode)",
        "plant.winch_time_constant" => "the plant's motor velocity lag in s, a number >= 0 (default 0.01)",
        "plant.max_motor_acceleration" => "the plant's motor acceleration limit in rad/s^2, a number > 0 (default 5000)",
        "plant.encoder_counts_per_revolution" => "the plant's encoder resolution, a number > 0 (default 16384)",
        "plant.load_pin_noise" => "the standard deviation of the plant's load-pin noise in N, a number >= 0 (default 0.5)",
        "plant.seed" => "the seed of the plant's sensor noise, a whole number (default 1)",
        other => crate::plant_section::help(other).unwrap_or("a value this field accepts"),
    }
}
