//! The build-script driver: models are generated once, unchanged models are skipped by
//! their recorded fingerprint, touching one model file regenerates only that model, a
//! generator change regenerates all, and a bad model file fails with `file:line:col`.

use codegen::Config;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

fn golden_model() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/pendulum.toml");
    std::fs::read_to_string(p).unwrap()
}

/// A fresh scratch directory with `models/` holding two copies of the pendulum model.
fn setup(tag: &str) -> (PathBuf, PathBuf, PathBuf) {
    let root = std::env::temp_dir().join(format!("codegen-config-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let models = root.join("models");
    let out = root.join("out");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::write(models.join("alpha.toml"), golden_model()).unwrap();
    std::fs::write(models.join("beta.toml"), golden_model()).unwrap();
    std::fs::write(models.join("notes.txt"), "not a model").unwrap();
    (root, models, out)
}

fn mtime(p: &Path) -> SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn only_changed_models_are_regenerated() {
    let (root, models, out) = setup("incremental");
    let config = Config::new(&models, &out).generator_fingerprint("gen-1");

    let r = config.run().unwrap();
    assert_eq!(r.models, ["alpha", "beta"]);
    assert_eq!(r.generated, ["alpha", "beta"]);
    assert!(r.unchanged.is_empty());
    assert!(r.inputs.contains(&models.join("alpha.toml")));
    let index = std::fs::read_to_string(out.join("models.rs")).unwrap();
    assert!(
        index.contains("&alpha::Alpha") && index.contains("&beta::Beta"),
        "{index}"
    );
    let beta = std::fs::read_to_string(out.join("beta.rs")).unwrap();
    assert!(beta.contains("from `models/beta.toml`"));
    let beta_time = mtime(&out.join("beta.rs"));

    let r = config.run().unwrap();
    assert!(r.generated.is_empty(), "nothing changed: {r:?}");
    assert_eq!(r.unchanged, ["alpha", "beta"]);

    // Touch one model file: only that model is regenerated; the other file is untouched.
    let edited = golden_model().replace("value = 1.5", "value = 1.75");
    std::fs::write(models.join("alpha.toml"), edited).unwrap();
    let r = config.run().unwrap();
    assert_eq!(r.generated, ["alpha"]);
    assert_eq!(r.unchanged, ["beta"]);
    assert_eq!(mtime(&out.join("beta.rs")), beta_time);
    let alpha = std::fs::read_to_string(out.join("alpha.rs")).unwrap();
    assert!(alpha.contains("m: 1.75"), "the new default is in Params");

    // A new generator regenerates everything.
    let r = Config::new(&models, &out)
        .generator_fingerprint("gen-2")
        .run()
        .unwrap();
    assert_eq!(r.generated, ["alpha", "beta"]);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_bad_model_file_fails_with_its_location() {
    let (root, models, out) = setup("bad");
    let broken = golden_model().replace("type = \"revolute\"", "type = \"hinge\"");
    std::fs::write(models.join("beta.toml"), broken).unwrap();
    let e = Config::new(&models, &out).run().unwrap_err().to_string();
    let line = golden_model()
        .lines()
        .position(|l| l.contains("type = \"revolute\""))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("beta.toml:{line}:")), "{e}");
    assert!(e.contains("expected"), "{e}");
    assert!(
        !out.join("beta.rs").exists(),
        "nothing generated for the bad model"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn model_names_must_be_identifiers_and_not_crate_items() {
    let (root, models, out) = setup("names");
    std::fs::write(models.join("by_name.toml"), golden_model()).unwrap();
    let e = Config::new(&models, &out).run().unwrap_err().to_string();
    assert!(
        e.contains("by_name.toml") && e.contains("must be a Rust identifier"),
        "{e}"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
