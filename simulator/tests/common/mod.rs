//! What the simulator's test files share.

use cdpr_reference::robot::Robot;

/// HRPCable as `robots/hrpcable.yaml` describes it (checked, derived values filled in).
pub fn hrpcable() -> Robot {
    cdpr_description::check_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/hrpcable.yaml"
    ))
    .unwrap()
    .robot
}
