//! Emits the drive-interface glue: the trait a firmware implements over its
//! drives and load pins, the unit conversions of the description's `drives`
//! section, and a cycle function that reads, steps the controller and writes,
//! with the fault reaction.
//!
//! Units: a drive reports motor positions in counts (when
//! `counts_per_revolution` is given) or radians, velocities per second of the
//! same, and takes velocity commands in the same unit. With d_i = ±1 the
//! direction and o_i the offset recorded at calibration:
//!
//! ```text
//! q_i = d_i (raw_i − o_i) · RADIANS_PER_UNIT      q̇_i = d_i raw_vel_i · RADIANS_PER_UNIT
//! raw_cmd_i = d_i q̇_d,i / RADIANS_PER_UNIT
//! ```
//!
//! Fault reaction, per cycle:
//!
//! - a **sensor out of range** (a load pin outside `tension_sensor_range` or
//!   not finite, a motor velocity not finite or above twice the motor's
//!   limit, an encoder that moved more than twice the motor's limit allows in
//!   one period): the controller is not stepped, the motors are commanded to
//!   zero velocity (the winches hold the cable lengths, so the platform stays
//!   where it is, held by its cables), the state is `Holding`;
//! - a **failed read** (`DriveInterface` returned `Err`): as a sensor out of
//!   range, with `SensorFault::ReadFailed` naming the read and its code;
//! - a **stuck load pin** (the same reading, bit for bit, for
//!   `stuck_tension_time`: a live load pin always has some noise, a dead
//!   one or a frozen bus value has none): as a sensor out of range;
//! - a **controller fault** (any `StepStatus::is_fault`): the controller's own
//!   hold is applied (τ_d kept, no feed-forward), the state is `Holding`;
//! - a fault that persists for `fault_hold_time` makes the state `Stopped`:
//!   zero velocity commands until [`DriveLoop::reset`]; one good cycle before
//!   that returns to `Running`.

use super::tokens::{array, f, f_alone};
use super::Ctx;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Emit the constants, `DriveInterface`, `DriveLoop` and their types.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let d = &ctx.robot.drives;
    let radians_per_unit = f(d.radians_per_unit());
    let units = if d.counts_per_revolution.is_some() {
        "encoder counts"
    } else {
        "radians"
    };
    let units_doc = format!(" Motor radians per drive unit (the drives report {units}).");
    let direction = array(&d.direction);
    let [lo, hi] = d.tension_sensor_range;
    let (lo, hi) = (f_alone(lo), f_alone(hi));
    // Less a hair, so that 0.2 s / 0.02 s is 10 cycles, not 11 by rounding.
    let hold_cycles = (d.fault_hold_time / ctx.robot.mpc.dt - 1e-9)
        .ceil()
        .clamp(0.0, f64::from(u32::MAX));
    let hold_cycles = Literal::u32_unsuffixed(hold_cycles as u32);
    let stuck_cycles = (d.stuck_tension_time / ctx.robot.mpc.dt - 1e-9)
        .ceil()
        .clamp(0.0, f64::from(u32::MAX)) as u32;
    let stuck_cycles = Literal::u32_unsuffixed(stuck_cycles);
    let constants = quote! {
        #[doc = #units_doc]
        pub const RADIANS_PER_UNIT: f64 = #radians_per_unit;
        /// Per cable, +1 where a positive drive reading pays the cable out, −1 where it reels it in.
        pub const DIRECTION: [f64; CABLES] = #direction;
        /// Load-pin readings below this are sensor faults, N.
        pub const TENSION_SENSOR_MIN: f64 = #lo;
        /// Load-pin readings above this are sensor faults, N.
        pub const TENSION_SENSOR_MAX: f64 = #hi;
        /// Consecutive faulty cycles held before the motors stop (fault_hold_time / DT, rounded up).
        pub const FAULT_HOLD_CYCLES: u32 = #hold_cycles;
        /// A load pin that repeats its reading bit for bit this many consecutive
        /// cycles is stuck (stuck_tension_time / DT, rounded up; 0: never).
        pub const STUCK_TENSION_CYCLES: u32 = #stuck_cycles;
    };
    let drive_loop = crate::runtime::splice(&crate::runtime::DRIVE_LOOP);
    quote!(#constants #drive_loop)
}
