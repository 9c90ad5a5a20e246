//! Generates one Rust module per model file in `../models/*.toml` into `OUT_DIR`.
//!
//! Reruns when the models directory or a model file changes; a change of the generator
//! (the `codegen` or `modeler` crates) rebuilds this script, whose executable hash is part
//! of every model's fingerprint, so everything is regenerated then. A model whose file did
//! not change is not regenerated (its recorded fingerprint matches). An invalid model file
//! fails the build with the modeler's `file:line:col: ...` message.

use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo"));
    let models = manifest.join("..").join("models");
    let generator = std::env::current_exe()
        .and_then(std::fs::read)
        .map(|exe| codegen::fingerprint(&[&exe]))
        .unwrap_or_default();
    let config_out = out.clone();
    let config = codegen::Config::new(&models, out).generator_fingerprint(generator);

    println!("cargo:rerun-if-changed={}", models.display());
    if let Ok(files) = config.model_files() {
        for (_, path) in files {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }
    match config.run() {
        Ok(report) => {
            // What this run did, for whoever wonders why a file was (not) regenerated.
            let log = format!(
                "generated: {}\nunchanged: {}\n",
                report.generated.join(" "),
                report.unchanged.join(" ")
            );
            let _ = std::fs::write(config_out.join("codegen-report.txt"), log);
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
