//! The stack decoder against LLVM's own frame sizes: the probe of a bundled
//! robot built twice, as `cdpr report` builds it and with
//! `-Z emit-stack-sizes` (LLVM's `.stack_sizes` section: each function's
//! static frame, as the code generator allocated it), and every frame both
//! builds have compared (the module's, `libm`'s). The second build needs an unstable flag,
//! which a stable toolchain takes only under `RUSTC_BOOTSTRAP=1`: acceptable
//! for a test that checks a measurement, never for the report itself.

use super::thumb::{Frame, Library};
use object::{Object, ObjectSection, ObjectSymbol, RelocationTarget};
use std::collections::HashMap;
use std::path::Path;

/// A demangled name as both manglings render it: legacy gives
/// `crate::Type::method`, v0 (what a toolchain under RUSTC_BOOTSTRAP mangles
/// with) `<crate::Type>::method::<Generics>`.
fn comparable(name: &str) -> String {
    let mut name = name.to_string();
    if let Some(rest) = name.strip_prefix('<') {
        if let Some(close) = rest.find(">::") {
            if !rest[..close].contains(['<', ' ']) {
                name = format!("{}{}", &rest[..close], &rest[close + 1..]);
            }
        }
    }
    match name.find("::<") {
        Some(generics) if name.ends_with('>') => name[..generics].to_string(),
        _ => name,
    }
}

/// LLVM's frame size of every function in the archive, by demangled name.
fn llvm_stack_sizes(archive_bytes: &[u8]) -> HashMap<String, u64> {
    let archive = object::read::archive::ArchiveFile::parse(archive_bytes).unwrap();
    let mut sizes = HashMap::new();
    for member in archive.members() {
        let member = member.unwrap();
        let Ok(file) = object::File::parse(member.data(archive_bytes).unwrap()) else {
            continue;
        };
        for section in file.sections().filter(|s| s.name() == Ok(".stack_sizes")) {
            let data = section.data().unwrap();
            for (offset, relocation) in section.relocations() {
                let RelocationTarget::Symbol(index) = relocation.target() else {
                    continue;
                };
                // The entry's address: a section symbol plus the addend in
                // the 4 bytes (REL), naming the function defined there.
                let target = file.symbol_by_index(index).unwrap();
                let at = offset as usize;
                let addend = u64::from(u32::from_le_bytes(data[at..at + 4].try_into().unwrap()));
                let address = if target.kind() == object::SymbolKind::Section {
                    addend
                } else {
                    target.address() + addend
                };
                let Some(function) = file.symbols().find(|f| {
                    f.kind() == object::SymbolKind::Text
                        && f.section_index() == target.section_index()
                        && f.address() & !1 == address & !1
                }) else {
                    continue;
                };
                let name = function.name().unwrap();
                // After the address, the size as ULEB128.
                let (mut size, mut shift) = (0u64, 0);
                for &byte in &data[offset as usize + 4..] {
                    size |= u64::from(byte & 0x7f) << shift;
                    shift += 7;
                    if byte & 0x80 == 0 {
                        break;
                    }
                }
                sizes.insert(
                    comparable(&format!("{:#}", rustc_demangle::demangle(name))),
                    size,
                );
            }
        }
    }
    sizes
}

fn build(dir: &Path, target_dir: &Path, flags: &str, bootstrap: bool) -> Vec<u8> {
    let mut command = super::embedded_build(dir, target_dir, flags);
    if bootstrap {
        command.env("RUSTC_BOOTSTRAP", "1");
    }
    super::build(&mut command).unwrap_or_else(|e| panic!("{e}"));
    std::fs::read(target_dir.join(format!("{}/release/libcdpr_report_probe.a", super::TARGET)))
        .unwrap()
}

#[test]
fn every_frame_of_the_module_is_at_least_llvms() {
    if !super::target_installed() {
        eprintln!("no {} here: nothing to compare", super::TARGET);
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let source = cdpr_codegen::generate_file(root.join("robots/planar4.yaml")).unwrap();
    // The report's own probe of planar4 and its target directory, so that
    // the first build is the one `cdpr report robots/planar4.yaml` makes.
    let dir = root.join("target/cdpr-report/planar4");
    super::write_probe(&dir, &source).unwrap();
    let ours = Library::read(&build(
        &dir,
        &dir.join("target"),
        "-Ctarget-cpu=cortex-m7",
        false,
    ))
    .unwrap();
    let llvm = llvm_stack_sizes(&build(
        &dir,
        &dir.join("target-stack-sizes"),
        "-Ctarget-cpu=cortex-m7\u{1f}-Zemit-stack-sizes",
        true,
    ));
    let (mut compared, mut equal) = (0, 0);
    for f in &ours.functions {
        let Some(&theirs) = llvm.get(&comparable(&f.name)) else {
            continue;
        };
        let Frame::Bytes(mine) = f.frame else {
            panic!("{}: {:?}", f.name, f.frame);
        };
        assert!(
            mine >= theirs,
            "{}: decoded {mine} B, LLVM allocated {theirs} B",
            f.name
        );
        compared += 1;
        equal += usize::from(mine == theirs);
    }
    assert!(
        compared >= 10,
        "only {compared} functions in both builds; ours: {:?}; LLVM's: {:?}",
        ours.functions
            .iter()
            .map(|f| &f.name)
            .take(5)
            .collect::<Vec<_>>(),
        llvm.keys().take(5).collect::<Vec<_>>()
    );
    eprintln!("{equal} of {compared} frames equal LLVM's");
    for name in [
        "cdpr_report_probe::robot::generated_controller::Controller::step",
        "cdpr_report_probe::robot::generated_controller::solve_qp",
    ] {
        assert!(llvm.contains_key(name), "{name} not compared");
    }
    // Decoded frames count every decrement (so a frame built in two places
    // counts twice): a bound, but equal to LLVM's for nearly all.
    assert!(
        equal * 10 >= compared * 9,
        "{equal} of {compared} frames equal LLVM's"
    );
}
