//! With the `daqp` feature, compiles DAQP (a dual active-set QP solver in C,
//! https://github.com/darnstrom/daqp) from the checkout named by `DAQP_SRC`
//! with the bench's glue `daqp/shim.c`, at -O3. DAQP's sources are never
//! part of this repository. Without the feature this does nothing.

fn main() {
    println!("cargo:rerun-if-changed=daqp/shim.c");
    println!("cargo:rerun-if-env-changed=DAQP_SRC");
    #[cfg(feature = "daqp")]
    compile_daqp();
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
