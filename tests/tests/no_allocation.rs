//! `step` allocates nothing: a counting global allocator sees no allocation
//! during thousands of steps of every generated controller, nominal and faulty.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations made by the current thread while `COUNTING` is set
/// (other test threads allocate freely).
struct CountingAllocator;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations made by `f` on this thread.
fn allocations_during(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn the_counter_sees_allocations() {
    // Without this the test below could pass with a broken counter.
    let seen = allocations_during(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(seen, 1);
}

macro_rules! no_allocation {
    ($module:ident, $file:literal) => {{
        use cdpr_generated::$module as g;
        // Inputs prepared outside the counted region: motion around home,
        // load pins at the holding tensions, and every fourth step a fault.
        let mut inputs = Vec::new();
        for k in 0..2000 {
            let phase = k as f64 * 0.01;
            let mut pose = g::HOME;
            pose[0] += 0.05 * sin(phase);
            pose[1] += 0.03 * sin(1.3 * phase);
            let mut measurements = g::Measurements {
                motor_positions: g::Controller::motor_positions_at(&pose),
                motor_velocities: [0.1 * sin(phase); g::CABLES],
                tensions: g::HOLD_TENSIONS,
            };
            match k % 4 {
                1 => measurements.tensions[0] = f64::NAN,
                2 => measurements.motor_positions[0] += 1e3,
                _ => {}
            }
            let mut reference = [[0.0; g::STATE_DIM]; g::PREDICTION_HORIZON];
            for row in reference.iter_mut() {
                row[..g::DOF].copy_from_slice(&pose);
            }
            inputs.push((measurements, reference));
        }
        let mut controller = g::Controller::new();
        let mut statuses = Vec::with_capacity(inputs.len());
        let seen = allocations_during(|| {
            for (measurements, reference) in &inputs {
                let out = std::hint::black_box(controller.step(measurements, reference));
                statuses.push(out.diagnostics.status);
            }
        });
        assert_eq!(seen, 0, "{}: step allocated {seen} times", $file);
        assert!(
            statuses.contains(&g::StepStatus::Ok),
            "{}: no step succeeded",
            $file
        );
        assert!(
            statuses.contains(&g::StepStatus::NonFiniteInput),
            "{}",
            $file
        );
        assert!(
            statuses.contains(&g::StepStatus::ForwardKinematicsFailed),
            "{}",
            $file
        );
    }};
}

fn sin(x: f64) -> f64 {
    x.sin()
}

#[test]
fn step_never_allocates() {
    cdpr_generated::for_each_robot!(no_allocation);
}
