//! The firmware's controller: `no_std`, no heap, generated at build time from
//! `robot.yaml` (see build.rs).
#![no_std]

/// The generated controller, drive interface and drive loop of `robot.yaml`.
pub mod robot {
    include!(concat!(env!("OUT_DIR"), "/robot.rs"));
}

/// Y_d over the horizon for a platform asked to be at `pose` with pose rate
/// `rate` (angle rates), constant over the horizon: what a trajectory
/// generator on the firmware fills in each period.
pub fn constant_reference(
    samples: &[([f64; robot::DOF], [f64; robot::DOF]); robot::PREDICTION_HORIZON],
) -> [[f64; robot::STATE_DIM]; robot::PREDICTION_HORIZON] {
    let mut y = [[0.0; robot::STATE_DIM]; robot::PREDICTION_HORIZON];
    for (row, (pose, rate)) in y.iter_mut().zip(samples.iter()) {
        let (p, v) = row.split_at_mut(robot::DOF);
        p.copy_from_slice(pose);
        v.copy_from_slice(&twist_of_rates(pose, rate));
    }
    y
}

/// ω = S(ψ) ψ̇ for a spatial robot (the convention of the description); planar rates pass through.
fn twist_of_rates(pose: &[f64; robot::DOF], rate: &[f64; robot::DOF]) -> [f64; robot::DOF] {
    let mut twist = *rate;
    if let ([.., _, pitch, yaw], [.., roll_rate, pitch_rate, yaw_rate], [.., wx, wy, wz]) =
        (&pose[..], &rate[..], &mut twist[..])
    {
        if robot::DOF == 6 {
            let (s2, c2) = (libm::sin(*pitch), libm::cos(*pitch));
            let (s3, c3) = (libm::sin(*yaw), libm::cos(*yaw));
            *wx = c3 * c2 * roll_rate - s3 * pitch_rate;
            *wy = s3 * c2 * roll_rate + c3 * pitch_rate;
            *wz = -s2 * roll_rate + yaw_rate;
        }
    }
    twist
}
