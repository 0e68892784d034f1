//! Generates the controller of `robot.yaml` into OUT_DIR/robot.rs; a bad
//! description fails the build with its `robot.yaml:LINE:COL` messages.
fn main() -> Result<(), cdpr_codegen::BuildError> {
    cdpr_codegen::Builder::new()
        .module_name("robot")
        .compile("robot.yaml")?;
    Ok(())
}
