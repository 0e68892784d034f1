//! The host replay `cdpr report` runs under callgrind: every recorded control
//! period through the probe's `cdpr_report_step` (scenario runs) or
//! `cdpr_report_cycle` (fault cases), one call per period, so that callgrind's
//! dump at each return is the cost of exactly one period.
//!
//! Usage: `replay step|cycle RUNS` where RUNS is the file `cdpr report`
//! wrote: little-endian, a header `CDPRRUNS`, u32 cables, u32 reference
//! length, u32 runs; per run u32 name length, name, u8 mode (0 step, 1
//! cycle), u8 has limits, f64 lower, f64 upper, u32 periods; per period the
//! motor positions (rad), velocities (rad/s) and tensions (N), then Y_d.

use cdpr_report_probe::robot::{
    Controller, DriveLoop, DriveState, Measurements, CABLES, DIRECTION, PREDICTION_HORIZON,
    RADIANS_PER_UNIT, STATE_DIM,
};
use cdpr_report_probe::{cdpr_report_calibrate, cdpr_report_cycle, cdpr_report_step, Reference, BUS};
use std::hint::black_box;
use std::process::ExitCode;

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let (head, tail) = self.0.split_at_checked(n)?;
        self.0 = tail;
        Some(head)
    }
    fn u8(&mut self) -> Option<u8> {
        self.take(1).map(|b| b[0])
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4).map(|b| u32::from_le_bytes(b.try_into().unwrap()))
    }
    fn f64(&mut self) -> Option<f64> {
        self.take(8).map(|b| f64::from_le_bytes(b.try_into().unwrap()))
    }
    fn cables(&mut self) -> Option<[f64; CABLES]> {
        let mut v = [0.0; CABLES];
        for x in &mut v {
            *x = self.f64()?;
        }
        Some(v)
    }
}

fn replay(mode: &str, bytes: &[u8]) -> Option<()> {
    let mut r = Reader(bytes);
    if r.take(8)? != b"CDPRRUNS" {
        return None;
    }
    let (cables, reference_len) = (r.u32()? as usize, r.u32()? as usize);
    if cables != CABLES || reference_len != STATE_DIM * PREDICTION_HORIZON {
        eprintln!("the recording is of another robot ({cables} cables, Y_d of {reference_len})");
        return None;
    }
    for _ in 0..r.u32()? {
        let length = r.u32()? as usize;
        let name = String::from_utf8_lossy(r.take(length)?).into_owned();
        let cycle = r.u8()? == 1;
        let limited = r.u8()? == 1;
        let (lower, upper) = (r.f64()?, r.f64()?);
        let periods = r.u32()?;
        let measured = (mode == "cycle") == cycle;
        if measured {
            println!("run {name} {periods}");
        }
        let mut controller = Controller::new();
        let mut drive_loop = DriveLoop::new();
        if limited {
            let _ = controller.set_tension_limits(lower, upper);
            let _ = drive_loop.set_tension_limits(lower, upper);
        }
        for _ in 0..periods {
            let measurements = Measurements {
                motor_positions: r.cables()?,
                motor_velocities: r.cables()?,
                tensions: r.cables()?,
            };
            let mut reference: Reference = [[0.0; STATE_DIM]; PREDICTION_HORIZON];
            for row in &mut reference {
                for x in row.iter_mut() {
                    *x = r.f64()?;
                }
            }
            if !measured {
                continue;
            }
            if cycle {
                let units = |q: [f64; CABLES]| -> [f64; CABLES] {
                    core::array::from_fn(|i| DIRECTION[i] * q[i] / RADIANS_PER_UNIT)
                };
                // SAFETY: single-threaded; the probe reads BUS volatile.
                unsafe {
                    BUS.positions = units(measurements.motor_positions);
                    BUS.velocities = units(measurements.motor_velocities);
                    BUS.tensions = measurements.tensions;
                }
                if drive_loop.state() == DriveState::Uncalibrated {
                    let _ = black_box(cdpr_report_calibrate(&mut drive_loop));
                }
                black_box(cdpr_report_cycle(&mut drive_loop, black_box(&reference)));
            } else {
                black_box(cdpr_report_step(
                    &mut controller,
                    black_box(&measurements),
                    black_box(&reference),
                ));
            }
        }
    }
    Some(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (Some(mode), Some(path)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: replay step|cycle RUNS");
        return ExitCode::FAILURE;
    };
    let Ok(bytes) = std::fs::read(path) else {
        eprintln!("cannot read {path}");
        return ExitCode::FAILURE;
    };
    match replay(mode, &bytes) {
        Some(()) => ExitCode::SUCCESS,
        None => {
            eprintln!("{path} is not a whole recording");
            ExitCode::FAILURE
        }
    }
}
