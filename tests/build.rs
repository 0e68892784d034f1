//! gantry8 with its QP kernels forced unrolled, into OUT_DIR, through the
//! `build.rs` API a firmware crate uses: `robots/` now gets loops for every
//! bundled robot (faster from 8 QP variables on), so the unrolled form (what
//! `generator.kernels: auto` gives up to 4 variables, or `unrolled` forces)
//! keeps its equivalence tests here (`cdpr_tests::gantry8_unrolled`); and
//! the held-out layout whose cables barely see the platform's yaw
//! (`tests/layouts/radial_box.yaml`, `cdpr_tests::radial_box`), where forward
//! kinematics takes its secant steps; and a layout sampled at 2 ms, whose
//! control moves are blocked over 5 periods (`cdpr_tests::kntu_planar_2ms`).
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let built = cdpr_codegen::Builder::new()
        .module_name("gantry8_unrolled")
        .kernels(cdpr_codegen::KernelForm::Unrolled)
        .shared_types(cdpr_codegen::SharedTypes::CdprTypes)
        .compile(root.join("robots/gantry8.yaml"));
    let built = built.and_then(|_| {
        cdpr_codegen::Builder::new()
            .module_name("radial_box")
            .shared_types(cdpr_codegen::SharedTypes::CdprTypes)
            .compile(root.join("tests/layouts/radial_box.yaml"))
    });
    let built = built.and_then(|_| {
        cdpr_codegen::Builder::new()
            .module_name("kntu_planar_2ms")
            .shared_types(cdpr_codegen::SharedTypes::CdprTypes)
            .compile(root.join("tests/sampling/kntu_planar_2ms.yaml"))
    });
    match built {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
