//! The probe `cdpr report` builds around one generated module: the entry
//! points a firmware calls, as real functions, and a drive bus read and
//! written through volatile accesses so that nothing is specialised to
//! particular readings. Built for the microcontroller (a `staticlib`, read by
//! `cdpr report` for sizes and stacks) and for the host (the replay that
//! callgrind counts): one source for both.
#![no_std]

#[rustfmt::skip]
#[allow(dead_code, clippy::all)]
pub mod robot {
    include!("robot.rs");
}

use robot::{
    CalibrationError, Controller, CycleReport, DriveInterface, DriveLoop, Measurements,
    ReadError, StepOutput, TensionLimitsError, CABLES, PREDICTION_HORIZON, STATE_DIM,
};

/// Y_d as the generated step takes it.
pub type Reference = [[f64; STATE_DIM]; PREDICTION_HORIZON];

/// The drives' registers: what they report and what they are sent.
pub struct Bus {
    pub positions: [f64; CABLES],
    pub velocities: [f64; CABLES],
    pub tensions: [f64; CABLES],
    pub commands: [f64; CABLES],
    /// Bits 0, 1, 2: the position, velocity, tension read fails.
    pub failing: u32,
}

/// The one bus of the probe (single-threaded: the replay and the analysis).
pub static mut BUS: Bus = Bus {
    positions: [0.0; CABLES],
    velocities: [0.0; CABLES],
    tensions: [0.0; CABLES],
    commands: [0.0; CABLES],
    failing: 0,
};

struct Drives;

fn read(bit: u32, from: *const [f64; CABLES]) -> Result<[f64; CABLES], ReadError> {
    // SAFETY: the probe is single-threaded and touches BUS only through
    // these volatile accesses, never through a reference.
    unsafe {
        if core::ptr::read_volatile(&raw const BUS.failing) & (1 << bit) != 0 {
            Err(ReadError { code: bit })
        } else {
            Ok(core::ptr::read_volatile(from))
        }
    }
}

impl DriveInterface for Drives {
    fn motor_positions(&mut self) -> Result<[f64; CABLES], ReadError> {
        // SAFETY: a raw pointer to the field, read volatile in `read`.
        read(0, unsafe { &raw const BUS.positions })
    }
    fn motor_velocities(&mut self) -> Result<[f64; CABLES], ReadError> {
        // SAFETY: a raw pointer to the field, read volatile in `read`.
        read(1, unsafe { &raw const BUS.velocities })
    }
    fn tensions(&mut self) -> Result<[f64; CABLES], ReadError> {
        // SAFETY: a raw pointer to the field, read volatile in `read`.
        read(2, unsafe { &raw const BUS.tensions })
    }
    fn command_motor_velocities(&mut self, commands: &[f64; CABLES]) {
        // SAFETY: as in `read`.
        unsafe { core::ptr::write_volatile(&raw mut BUS.commands, *commands) }
    }
}

/// One MPC step (the bare controller).
#[no_mangle]
pub fn cdpr_report_step(
    controller: &mut Controller,
    measurements: &Measurements,
    reference: &Reference,
) -> StepOutput {
    controller.step(measurements, reference)
}

/// One firmware cycle: the three reads, the sensor checks, the step or the fault hold, the write.
#[no_mangle]
pub fn cdpr_report_cycle(drive_loop: &mut DriveLoop, reference: &Reference) -> CycleReport {
    drive_loop.cycle(&mut Drives, reference)
}

/// The start-up calibration at the home pose.
#[no_mangle]
pub fn cdpr_report_calibrate(drive_loop: &mut DriveLoop) -> Result<(), CalibrationError> {
    drive_loop.calibrate_at_home(&mut Drives)
}

/// Lowering the tension limits at run time.
#[no_mangle]
pub fn cdpr_report_set_tension_limits(
    drive_loop: &mut DriveLoop,
    lower: f64,
    upper: f64,
) -> Result<(), TensionLimitsError> {
    drive_loop.set_tension_limits(lower, upper)
}

/// The state a firmware keeps, bytes: Controller, DriveLoop, Measurements, Y_d.
#[no_mangle]
pub static CDPR_REPORT_SIZES: [u32; 4] = [
    core::mem::size_of::<Controller>() as u32,
    core::mem::size_of::<DriveLoop>() as u32,
    core::mem::size_of::<Measurements>() as u32,
    core::mem::size_of::<Reference>() as u32,
];

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
