//! The stability analysis predicts the simulator (issue 12) on a published
//! layout the derived tuning does not yet serve: CoGiRo carrying 400 kg is
//! called unstable (ρ ≈ 1.16 at home) and cannot hold home in simulation,
//! while two layouts called stable (the light KNTU planar robot, lightly
//! damped, and CAROCA) hold it. (`own_robot.rs` has the constructed case.)

use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::hold_error;
use cdpr_simulator::stability::margin_at;
use cdpr_simulator::PlantParams;

fn load(path: &str) -> Robot {
    let path = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    cdpr_codegen::check_file(&path)
        .unwrap_or_else(|_| panic!("{path} does not check"))
        .robot
}

/// Called clearly unstable, the loaded CoGiRo with its derived tuning does
/// not hold home with its bounds either; called stable, the others do.
#[test]
fn a_grossly_unstable_tuning_cannot_hold_home() {
    let loaded = load("tests/layouts/cogiro_loaded.yaml");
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
        "tests/layouts/kntu_planar.yaml",
        "tests/layouts/caroca.yaml",
    ] {
        let r = load(stable);
        let m = margin_at(&r, &r, &PlantParams::nominal(&r), &r.home).unwrap();
        assert!(m.stable(), "{stable}: {m:?}");
        let e = hold_error(&r, 3.0);
        assert!(e < 1e-3, "{stable} drifts {e} m holding home");
    }
}
