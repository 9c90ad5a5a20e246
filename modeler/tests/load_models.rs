//! Every model in `models/` loads and hands the code generator its function set.

use std::path::PathBuf;

use modeler::{load_model, SymbolicModel};

fn model(name: &str) -> SymbolicModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(format!("{name}.toml"));
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn all_models_load_with_the_standard_functions() {
    for name in [
        "rigid",
        "hybrid",
        "hybrid_implicit",
        "revolute",
        "rigid_full",
        "hybrid_full",
    ] {
        let t = std::time::Instant::now();
        let m = model(name);
        eprintln!("{name}: {:?}, arena {}", t.elapsed(), m.arena.len());
        assert_eq!(m.source, format!("models/{name}.toml"));
        let names: Vec<&str> = m.functions.iter().map(|f| f.name.as_str()).collect();
        for f in ["dynamics", "points", "torso", "energy"] {
            assert!(names.contains(&f), "{name} lacks {f}: {names:?}");
        }
        if m.reduced {
            assert!(names.contains(&"joint_torques"), "{name}");
        } else {
            assert!(
                names.contains(&"contact_jacobian") && names.contains(&"contact_bias"),
                "{name}"
            );
        }
        assert_eq!(names.contains(&"spring_force"), m.spine.is_some(), "{name}");
    }
}
