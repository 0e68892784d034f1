//! The stability analysis predicts the simulator (issue 12) on a published
//! layout: CoGiRo carrying 400 kg with the derivation's previous constants
//! (a tension loop at a quarter of deadbeat with its integral over 20
//! periods, β_p = 1e-3) is called unstable (ρ ≈ 1.16 at home) and cannot
//! hold home in simulation; with today's it is called stable and holds, as
//! do the light KNTU planar robot (the least damped of the layouts) and
//! CAROCA. (`own_robot.rs` has a constructed case.)

use cdpr_description::Tuning;
use cdpr_reference::robot::Robot;
use cdpr_reference::tuning::Knobs;
use cdpr_simulator::closed_loop::hold_error;
use cdpr_simulator::stability::margin_at;
use cdpr_simulator::PlantParams;

fn load_with(path: &str, knobs: Knobs) -> Robot {
    let path = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap();
    let tuning = Tuning {
        knobs,
        rederive: false,
    };
    cdpr_description::check_source_tuned(&path, &bytes, &tuning)
        .unwrap_or_else(|_| panic!("{path} does not check"))
        .robot
}

/// Called clearly unstable, the loaded CoGiRo with the previous constants
/// does not hold home with its bounds either; called stable, the same robot
/// with today's constants and two other layouts do.
#[test]
fn a_grossly_unstable_tuning_cannot_hold_home() {
    let previous = Knobs {
        pose: 1e-3,
        loop_gain: 0.25,
        integral_periods: 20.0,
        ..Knobs::default()
    };
    let loaded = load_with("tests/layouts/cogiro_loaded.yaml", previous);
    let m = margin_at(
        &loaded,
        &loaded,
        &PlantParams::nominal(&loaded),
        &loaded.home,
    )
    .unwrap();
    assert!(m.spectral_radius > 1.05, "{m:?}");
    let e = hold_error(&loaded, 3.0);
    assert!(
        e > 1e-3,
        "cogiro_loaded holds home to {e} m although called unstable"
    );
    for stable in [
        "tests/layouts/cogiro_loaded.yaml",
        "tests/layouts/kntu_planar.yaml",
        "tests/layouts/caroca.yaml",
    ] {
        let r = load_with(stable, Knobs::default());
        let m = margin_at(&r, &r, &PlantParams::nominal(&r), &r.home).unwrap();
        assert!(m.stable(), "{stable}: {m:?}");
        let e = hold_error(&r, 3.0);
        assert!(e < 1e-3, "{stable} drifts {e} m holding home");
    }
}
