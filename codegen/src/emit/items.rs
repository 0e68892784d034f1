//! Constants (every number of the description as a literal) and the public types.

use super::tokens::{array, f, u};
use super::Ctx;
use cdpr_reference::kinematics::cable_lengths;
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::robot::PreviousTension;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Emit the constants and types.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let sizes = size_constants(ctx);
    let model = model_constants(ctx.robot);
    let estimation = estimation_constants(ctx.robot);
    let timing = timing_constants(ctx.robot);
    let shared_types = match ctx.shared_types {
        super::SharedTypes::InModule => crate::runtime::splice(&crate::runtime::SHARED_TYPES),
        super::SharedTypes::CdprTypes => quote! {
            /// The size-free types: `cdpr-types`', which this module's build shares.
            pub use ::cdpr_types::{Bound, QpStatus, StepStatus, TensionLimitsError};
        },
    };
    let sized_types = crate::runtime::splice(&crate::runtime::TYPES);
    quote! {
        #sizes
        #model
        #estimation
        #timing
        /// Shorter cables are treated as degenerate (the unit vector is undefined), m.
        const MIN_CABLE_LENGTH: f64 = 1e-9;
        #shared_types
        #sized_types
    }
}

/// The robot's name and sizes: m, n, 2n, h_p, h_c, m·h_c.
fn size_constants(ctx: &Ctx) -> TokenStream {
    let (n, m, hp, hc, nq) = (u(ctx.n), u(ctx.m), u(ctx.hp), u(ctx.hc), u(ctx.nq));
    let s = u(2 * ctx.n);
    let name = &ctx.robot.name;
    let blocking = u(ctx.robot.mpc.move_blocking);
    quote! {
        /// The robot's name in its description.
        pub const NAME: &str = #name;
        /// m, the number of cables.
        pub const CABLES: usize = #m;
        /// n, the degrees of freedom.
        pub const DOF: usize = #n;
        /// 2n, the size of one state y = [pose; twist].
        pub const STATE_DIM: usize = #s;
        /// h_p.
        pub const PREDICTION_HORIZON: usize = #hp;
        /// h_c.
        pub const CONTROL_HORIZON: usize = #hc;
        /// b, the periods each of the first h_c − 1 control moves is held for (the last to the end of the horizon; 1: one move per period).
        pub const MOVE_BLOCKING: usize = #blocking;
        /// m·h_c, the number of QP variables.
        pub const QP_SIZE: usize = #nq;
    }
}

/// Every number of the description the controller uses: Δt, the limits,
/// the caps and tolerances, home and the length model's calibration, the
/// drives and the tension loop.
fn model_constants(r: &cdpr_reference::robot::Robot) -> TokenStream {
    let dt = f(r.mpc.dt);
    let tmin = f(r.tension_min);
    let tmax = f(r.tension_max);
    let qp_iter = Literal::u32_unsuffixed(r.mpc.qp_max_iterations as u32);
    let fk_iter = Literal::u32_unsuffixed(r.forward_kinematics.max_iterations as u32);
    let fk_tol = f(r.forward_kinematics.tolerance);
    let fk_res = f(r.forward_kinematics.residual_limit);
    let home = array(r.home.as_slice());
    let home_lengths = array(cable_lengths(r, &r.home).as_slice());
    // The reference's calibration (`cdpr_reference::length_model`), as literals.
    let length_model = LengthModel::new(r);
    let hold = array(length_model.hold_tensions.as_slice());
    let unstretched = array(length_model.unstretched_home.as_slice());
    let compliance = f(r.drives.cable_stiffness.map_or(0.0, |ea| 1.0 / ea));
    let per_radian = r.drives.length_per_motor_radian();
    let per_radian_lit = f(per_radian);
    let radians_per_length = f(1.0 / per_radian);
    let vmax = f(r.drives.max_motor_velocity);
    let kp = f(r.tension_loop.kp);
    let ki = f(r.tension_loop.ki);
    let ilim = f(r.tension_loop.integral_limit);
    let measured = r.mpc.previous_tension == PreviousTension::Measured;
    quote! {
        /// Δt, the MPC sampling time, s.
        pub const DT: f64 = #dt;
        /// τ_min, N.
        pub const TENSION_MIN: f64 = #tmin;
        /// τ_max, N.
        pub const TENSION_MAX: f64 = #tmax;
        /// Cap on active-set iterations (EQP solves) per control period.
        pub const QP_MAX_ITERATIONS: u32 = #qp_iter;
        /// Cap on Gauss-Newton iterations per control period.
        pub const FK_MAX_ITERATIONS: u32 = #fk_iter;
        /// Gauss-Newton converges when the largest step component is below this.
        pub const FK_TOLERANCE: f64 = #fk_tol;
        /// Length residual above which the measured lengths are inconsistent, m.
        pub const FK_RESIDUAL_LIMIT: f64 = #fk_res;
        /// The home pose.
        pub const HOME: [f64; DOF] = #home;
        /// Cable lengths at home (motor angle zero), m.
        pub const HOME_LENGTHS: [f64; CABLES] = #home_lengths;
        /// Tensions held on a fault before the first good step: the tension distribution at home, N.
        pub const HOLD_TENSIONS: [f64; CABLES] = #hold;
        /// Cable paid out at motor angle zero (unstretched under HOLD_TENSIONS), m.
        pub const UNSTRETCHED_HOME_LENGTHS: [f64; CABLES] = #unstretched;
        /// 1/EA of the cables, 1/N (0: inextensible): a cable under τ is (1 + τ/EA) times its paid-out length.
        pub const CABLE_COMPLIANCE: f64 = #compliance;
        /// Cable length per motor radian, drum_radius / gear_ratio, m/rad.
        pub const LENGTH_PER_MOTOR_RADIAN: f64 = #per_radian_lit;
        const MOTOR_RADIANS_PER_LENGTH: f64 = #radians_per_length;
        /// Largest motor velocity command, rad/s.
        pub const MAX_MOTOR_VELOCITY: f64 = #vmax;
        const TENSION_KP: f64 = #kp;
        const TENSION_KI: f64 = #ki;
        const TENSION_INTEGRAL_LIMIT: f64 = #ilim;
        /// z of eq. (9) from the measured tensions (true) or the last set-point (false).
        pub const PREVIOUS_TENSION_MEASURED: bool = #measured;
    }
}

/// The stretch filter's, the disturbance estimate's and the relaxation's
/// constants, where the description has them.
fn estimation_constants(r: &cdpr_reference::robot::Robot) -> TokenStream {
    let stretch = match (r.drives.cable_stiffness, r.drives.cable_damping) {
        (Some(ea), Some(c)) => {
            let rate = f(r.mpc.dt * ea / c);
            let c = f(c);
            quote! {
                /// Cable damping c, N s/m (Kelvin-Voigt: τ = τ_e + c · stretch rate).
                pub const CABLE_DAMPING: f64 = #c;
                /// Δt EA / c, m: Δt over the elastic-tension lag L c / EA is this over L.
                const STRETCH_FILTER_RATE: f64 = #rate;
            }
        }
        _ => quote!(),
    };
    let disturbance = if r.mpc.disturbance_gain > 0.0 {
        let l = f(r.mpc.disturbance_gain);
        quote! {
            /// Gain L of the disturbance estimate.
            pub const DISTURBANCE_GAIN: f64 = #l;
        }
    } else {
        quote!()
    };
    let relaxation = match r.drives.cable_relaxation {
        Some(relaxation) => {
            let fraction = relaxation.fraction;
            let denominator = f(1.0 + fraction + r.mpc.dt / relaxation.time_constant);
            let fraction = f(fraction);
            quote! {
                /// f of the cables' relaxation: (1 + f) EA against a change faster than T.
                const RELAXATION_FRACTION: f64 = #fraction;
                /// 1 + f + Δt/T, the backward-Euler denominator of the relaxation's σ.
                const RELAXATION_DENOMINATOR: f64 = #denominator;
            }
        }
        None => quote!(),
    };
    quote!(#stretch #disturbance #relaxation)
}

/// The drives' timing the controller compensates
/// (`cdpr_reference::delay_compensation`): nothing when it has none.
fn timing_constants(r: &cdpr_reference::robot::Robot) -> TokenStream {
    use cdpr_reference::delay_compensation::{prediction_periods, tension_loop_weights};
    let weights = tension_loop_weights(r);
    let ahead = prediction_periods(r.mpc.dt, &r.drives.timing);
    let mut out = TokenStream::new();
    if let (false, Some(ea)) = (weights.is_empty(), r.drives.fast_stiffness()) {
        let count = u(weights.len());
        let weights = array(&weights);
        let ea = f(ea);
        out.extend(quote! {
            /// How many past tension-loop corrections are still in flight.
            pub const UNSEEN_PERIODS: usize = #count;
            /// w_a: the part of a correction a periods old the load pins do not show yet.
            pub const UNSEEN_WEIGHTS: [f64; UNSEEN_PERIODS] = #weights;
            /// The cables' stiffness against a correction in flight, N (EA, or (1 + f) EA
            /// with a declared relaxation): δl m of it will add this · δl / l N.
            pub const IN_FLIGHT_STIFFNESS: f64 = #ea;
        });
    }
    if ahead > 0 {
        let ahead_literal = u(ahead);
        out.extend(quote! {
            /// round(actuation delay / Δt): the MPC's state is predicted this many periods ahead.
            pub const PREDICTION_PERIODS: usize = #ahead_literal;
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::{emit, SharedTypes};

    /// The two forms of a module differ in the size-free types only: where
    /// the self-contained one defines them (cdpr-types' text, spliced), the
    /// other re-exports cdpr-types', and every other byte is the same.
    #[test]
    fn the_two_forms_differ_only_in_where_the_size_free_types_are() {
        let robots = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots");
        for name in [
            "planar4.yaml",
            "hrpcable.yaml",
            "gantry8.yaml",
            "spatial7.yaml",
        ] {
            let text = std::fs::read(format!("{robots}/{name}")).unwrap();
            let checked = cdpr_description::check_source(name, &text).unwrap();
            let module = |types| emit(&checked.robot, &checked.generator, types, name).unwrap();
            let (own, shared) = (
                module(SharedTypes::InModule),
                module(SharedTypes::CdprTypes),
            );
            // Inside the module's `mod generated_controller`, four spaces in.
            let first = "    /// Where a QP variable stands";
            let last = "    impl core::error::Error for TensionLimitsError {}\n";
            let start = own
                .find(first)
                .unwrap_or_else(|| panic!("{name}: no Bound"));
            let end = own
                .find(last)
                .unwrap_or_else(|| panic!("{name}: no Error impl"))
                + last.len();
            let reexport = "    /// The size-free types: `cdpr-types`', which this module's build shares.\n    \
                            pub use ::cdpr_types::{Bound, QpStatus, StepStatus, TensionLimitsError};\n";
            let replaced = format!("{}{reexport}{}", &own[..start], &own[end..]);
            assert_eq!(replaced, shared, "{name}");
            assert!(!shared.contains("enum StepStatus"), "{name}");
            // Every definition of cdpr-types is in the self-contained form.
            for item in [
                "enum Bound",
                "enum QpStatus",
                "enum StepStatus",
                "enum TensionLimitsError",
                "fn from_code",
            ] {
                assert_eq!(own.matches(item).count(), 1, "{name}: {item}");
            }
        }
    }
}
