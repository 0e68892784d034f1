//! With the `daqp` feature, compiles DAQP (a dual active-set QP solver in C,
//! https://github.com/darnstrom/daqp) from the checkout named by `DAQP_SRC`
//! with the bench's glue `daqp/shim.c`, at -O3. DAQP's sources are never
//! part of this repository. Without the feature this does nothing.

fn main() {
    println!("cargo:rerun-if-changed=daqp/shim.c");
    println!("cargo:rerun-if-env-changed=DAQP_SRC");
    #[cfg(feature = "daqp")]
    compile_daqp();
    #[cfg(feature = "layouts")]
    if let Err(e) = generate_layouts() {
        eprintln!("{e}");
        std::process::exit(1);
    }
}

/// Every description in tests/layouts/ through the `build.rs` API a firmware
/// uses, with the shared types of `cdpr_generated`'s modules, and
/// `layouts.rs`: one module per layout and `for_each_layout!` (the
/// counterpart of `cdpr_generated::for_each_robot!`), in sorted order.
#[cfg(feature = "layouts")]
fn generate_layouts() -> Result<(), String> {
    use std::path::PathBuf;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/layouts");
    println!("cargo:rerun-if-changed={}", dir.display());
    let files = yaml_files(&dir)?;
    let out = PathBuf::from(std::env::var_os("OUT_DIR").ok_or("error: OUT_DIR is not set")?);
    // `cdpr bench` finds a controller by the robot's name, the bundled robots' first: a layout
    // must not share a name with one of them or with another layout.
    let bundled = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut names = std::collections::BTreeMap::new();
    let bundled_files = yaml_files(&bundled)?;
    for file in bundled_files.iter().chain(files.iter()) {
        let name = cdpr_codegen::check_file(file)
            .map(|c| c.robot.name)
            .map_err(|e| e.to_string())?;
        if let Some(first) = names.insert(name.clone(), file.clone()) {
            return Err(format!(
                "error: {} is named `{name}`, as {} is: `cdpr bench` finds a controller by its robot's name; rename one",
                file.display(),
                first.display()
            ));
        }
    }
    let (mut modules, mut calls) = (String::new(), String::new());
    for file in &files {
        let Some(stem) = file.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        cdpr_codegen::Builder::new()
            .module_name(stem)
            .shared_types(cdpr_codegen::SharedTypes::CdprTypes)
            .compile(file)
            .map_err(|e| e.to_string())?;
        modules.push_str(&format!(
            "/// Generated from `tests/layouts/{stem}.yaml`.\n\
             pub mod {stem} {{ include!(concat!(env!(\"OUT_DIR\"), \"/{stem}.rs\")); }}\n"
        ));
        calls.push_str(&format!(
            "        $callback!({stem}, \"tests/layouts/{stem}.yaml\");\n"
        ));
    }
    let index = format!(
        "{modules}\n/// Calls `$callback!(module, \"tests/layouts/file.yaml\")` once per layout.\n\
         macro_rules! for_each_layout {{\n    ($callback:ident) => {{\n{calls}    }};\n}}\n"
    );
    let path = out.join("layouts.rs");
    if std::fs::read_to_string(&path).ok().as_deref() != Some(index.as_str()) {
        std::fs::write(&path, index)
            .map_err(|e| format!("error: cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

#[cfg(feature = "daqp")]
fn compile_daqp() {
    use std::path::PathBuf;
    let Some(root) = std::env::var_os("DAQP_SRC").map(PathBuf::from) else {
        eprintln!(
            "error: the `daqp` feature compiles DAQP from source: set DAQP_SRC to a checkout of \
             https://github.com/darnstrom/daqp (git clone https://github.com/darnstrom/daqp)"
        );
        std::process::exit(1);
    };
    let src = root.join("src");
    let include = root.join("include");
    let mut sources: Vec<PathBuf> = match std::fs::read_dir(&src) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "c"))
            .collect(),
        Err(e) => {
            eprintln!(
                "error: DAQP_SRC={}: cannot read {}: {e}",
                root.display(),
                src.display()
            );
            std::process::exit(1);
        }
    };
    if sources.is_empty() || !include.join("api.h").is_file() {
        eprintln!(
            "error: DAQP_SRC={} has no src/*.c and include/api.h: is it a DAQP checkout?",
            root.display()
        );
        std::process::exit(1);
    }
    sources.sort();
    for s in &sources {
        println!("cargo:rerun-if-changed={}", s.display());
    }
    cc::Build::new()
        .files(&sources)
        .file("daqp/shim.c")
        .include(&include)
        .opt_level(3)
        .warnings(false)
        .compile("cdpr_daqp");
}

/// The descriptions in `dir`, sorted.
#[cfg(feature = "layouts")]
fn yaml_files(dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, String> {
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("error: cannot read {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    Ok(files)
}
