//! One runtime-sized face for every generated controller, so that a test is
//! written once against [`GeneratedController`] and runs on every robot
//! through [`cdpr_generated::for_each_robot!`].

use cdpr_reference::controller::{Measurements, StepStatus};

use cdpr_reference::qp::{Bound, QpStatus};
use cdpr_reference::tension_limits::TensionLimitsError;
use nalgebra::DVector;

/// What a generated step returned, runtime-sized (its statuses and bounds are
/// the types the reference and the generated modules share, `cdpr-types`').
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedOutput {
    /// τ_d, N.
    pub tension_setpoints: DVector<f64>,
    /// q̇_d, rad/s.
    pub motor_velocity_commands: DVector<f64>,
    /// ẋ_MPC.
    pub mpc_twist: DVector<f64>,
    /// Forward-kinematics pose.
    pub pose: DVector<f64>,
    /// Estimated twist.
    pub twist: DVector<f64>,
    /// Overall status.
    pub status: StepStatus,
    /// The QP's status.
    pub qp_status: Option<QpStatus>,
    /// Active-set iterations.
    pub qp_iterations: usize,
    /// Active set of U*.
    pub active_set: Vec<Bound>,
    /// Gauss-Newton iterations.
    pub fk_iterations: usize,
}

/// A generated controller driven with runtime-sized values.
pub trait GeneratedController {
    /// The robot's name.
    const NAME: &'static str;
    /// `Controller::new()`.
    fn new() -> Self;
    /// Warm start of the QP.
    fn set_active_set(&mut self, active_set: &[Bound]);
    /// Previous set-point z.
    fn set_previous_setpoints(&mut self, setpoints: &DVector<f64>);
    /// Forward-kinematics warm start.
    fn set_last_pose(&mut self, pose: &DVector<f64>);
    /// Lower the tension limits.
    fn set_tension_limits(&mut self, lower: f64, upper: f64) -> Result<(), TensionLimitsError>;
    /// One step; `reference` is Y_d stacked as in the reference (2n·h_p values).
    fn step(&mut self, measurements: &Measurements, reference: &DVector<f64>) -> GeneratedOutput;
    /// The generated `solve_box_qp` on H (QP_SIZE², row-major via nalgebra's
    /// indexing) and d, warm-started from `warm`: U*, its active set, the
    /// iterations, the status and the stated optimality gap.
    fn solve_box_qp(
        hessian: &nalgebra::DMatrix<f64>,
        gradient: &DVector<f64>,
        warm: &[Bound],
    ) -> (DVector<f64>, Vec<Bound>, usize, QpStatus, f64);
}

/// Implements [`GeneratedController`] for `cdpr_generated::$module` (or
/// for the generated module at a path, `a::b::module`) as `$adapter`.
#[macro_export]
macro_rules! generated_adapter {
    ($adapter:ident, $module:ident) => {
        $crate::generated_adapter!($adapter, cdpr_generated::$module);
    };
    ($adapter:ident, $($module:ident)::+) => {
        /// Adapter over the generated controller of this robot.
        pub struct $adapter(pub $($module)::+::Controller);

        impl $crate::adapter::GeneratedController for $adapter {
            const NAME: &'static str = $($module)::+::NAME;

            fn new() -> Self {
                $adapter($($module)::+::Controller::new())
            }

            fn set_active_set(&mut self, active_set: &[cdpr_reference::qp::Bound]) {
                use $($module)::+ as g;
                let mut set = [cdpr_reference::qp::Bound::Free; g::QP_SIZE];
                for (slot, b) in set.iter_mut().zip(active_set) {
                    *slot = *b;
                }
                self.0.set_active_set(set);
            }

            fn set_tension_limits(
                &mut self,
                lower: f64,
                upper: f64,
            ) -> Result<(), cdpr_reference::tension_limits::TensionLimitsError> {
                self.0.set_tension_limits(lower, upper)
            }

            fn set_previous_setpoints(&mut self, setpoints: &nalgebra::DVector<f64>) {
                let mut values = [0.0; $($module)::+::CABLES];
                for (slot, v) in values.iter_mut().zip(setpoints.iter()) {
                    *slot = *v;
                }
                self.0.set_previous_setpoints(values);
            }

            fn set_last_pose(&mut self, pose: &nalgebra::DVector<f64>) {
                let mut values = [0.0; $($module)::+::DOF];
                for (slot, v) in values.iter_mut().zip(pose.iter()) {
                    *slot = *v;
                }
                self.0.set_last_pose(values);
            }

            fn solve_box_qp(
                hessian: &nalgebra::DMatrix<f64>,
                gradient: &nalgebra::DVector<f64>,
                warm: &[cdpr_reference::qp::Bound],
            ) -> (
                nalgebra::DVector<f64>,
                Vec<cdpr_reference::qp::Bound>,
                usize,
                cdpr_reference::qp::QpStatus,
                f64,
            ) {
                use $($module)::+ as g;
                let h: [[f64; g::QP_SIZE]; g::QP_SIZE] =
                    std::array::from_fn(|i| std::array::from_fn(|j| hessian[(i, j)]));
                let d: [f64; g::QP_SIZE] = std::array::from_fn(|i| gradient[i]);
                let w: [cdpr_reference::qp::Bound; g::QP_SIZE] = std::array::from_fn(|i| warm[i]);
                let s = g::solve_box_qp(&h, &d, &w);
                (
                    nalgebra::DVector::from_column_slice(&s.x),
                    s.active_set.to_vec(),
                    s.iterations as usize,
                    s.status,
                    s.gap,
                )
            }

            fn step(
                &mut self,
                measurements: &cdpr_reference::controller::Measurements,
                reference: &nalgebra::DVector<f64>,
            ) -> $crate::adapter::GeneratedOutput {
                use $($module)::+ as g;
                let copy = |v: &nalgebra::DVector<f64>| {
                    let mut a = [0.0; g::CABLES];
                    for (slot, x) in a.iter_mut().zip(v.iter()) {
                        *slot = *x;
                    }
                    a
                };
                let inputs = g::Measurements {
                    motor_positions: copy(&measurements.motor_positions),
                    motor_velocities: copy(&measurements.motor_velocities),
                    tensions: copy(&measurements.tensions),
                };
                let mut stacked = [[0.0; g::STATE_DIM]; g::PREDICTION_HORIZON];
                for (k, row) in stacked.iter_mut().enumerate() {
                    for (i, slot) in row.iter_mut().enumerate() {
                        *slot = reference[k * g::STATE_DIM + i];
                    }
                }
                let out = self.0.step(&inputs, &stacked);
                let d = out.diagnostics;
                $crate::adapter::GeneratedOutput {
                    tension_setpoints: nalgebra::DVector::from_column_slice(&out.tension_setpoints),
                    motor_velocity_commands: nalgebra::DVector::from_column_slice(
                        &out.motor_velocity_commands,
                    ),
                    mpc_twist: nalgebra::DVector::from_column_slice(&out.mpc_twist),
                    pose: nalgebra::DVector::from_column_slice(&out.pose),
                    twist: nalgebra::DVector::from_column_slice(&out.twist),
                    status: d.status,
                    qp_status: d.qp_status,
                    qp_iterations: d.qp_iterations as usize,
                    active_set: d.active_set.to_vec(),
                    fk_iterations: d.fk_iterations as usize,
                }
            }
        }
    };
}
