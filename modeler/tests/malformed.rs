//! Malformed model files: each gives one error naming the file, the line, the column and
//! what was expected there, and nothing is derived (no panic).

use std::path::PathBuf;

use modeler::{load_model, ModelError};

fn error_of(file: &str) -> ModelError {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/malformed")
        .join(file);
    match load_model(&path) {
        Ok(m) => panic!("{file} loaded as model `{}`", m.name),
        Err(e) => e,
    }
}

/// `(file, line, column, message)` for every file in `tests/malformed/`.
const CASES: &[(&str, usize, usize, &str)] = &[
        ("bad_toml.toml", 12, 14, r#"invalid basic string, expected `"`"#),
        ("cyclic_tree.toml", 33, 1, "expected the joints to form a tree rooted at `world`, but bodies hang from each other in a cycle: left -> right -> left"),
        ("disconnected_tree.toml", 23, 1, "expected body `loose` to be connected: it is the child of no joint (the tree is disconnected)"),
        ("driven_with_mass.toml", 29, 1, "expected body `leg` to be massless: it is moved by the driven joint `hip` (driven joints only move massless links; make its coordinate a generalized coordinate for a full model)"),
        ("division_by_zero.toml", 13, 9, "expected the mass of body `torso` that can be evaluated exactly: division by the constant zero"),
        ("duplicate_key.toml", 14, 1, "expected each key once per table, found a duplicate key"),
        ("duplicate_names.toml", 3, 27, "expected a unique name, but `theta` is already a parameter (line 10, column 1)"),
        ("floating_not_on_world.toml", 31, 11, r#"expected parent "world" for the floating base `saddle`"#),
        ("formula_syntax.toml", 14, 22, "in the inertia about the CoM of body `torso`: expected a number, a parameter or `(`, found the end of the formula"),
        ("missing_key.toml", 30, 8, "expected key `zero_axis` in revolute joint `tail_joint`, it is missing"),
        ("missing_parameter.toml", 42, 14, "expected the spine stiffness: a parameter declared in [parameters], found undefined `k_s`"),
        ("undefined_symbol.toml", 15, 17, "in the centre of mass of body `torso`: expected a parameter declared in [parameters], found undefined symbol `l_X`"),
        ("unknown_joint_type.toml", 30, 9, r#"expected joint type "floating", "revolute" or "prismatic", found "ball""#),
        ("unknown_key.toml", 13, 1, "expected one of `name`, `mass`, `inertia`, `com`, found unknown key `mas`"),
        ("unknown_unit.toml", 8, 30, r#"expected a unit made of kg, m, s, N, J, rad or 1 in "furlong", found `furlong`"#),
        ("unused_coordinate.toml", 3, 36, "expected coordinate `y` to be moved by a joint (`coordinate`/`coordinates` of a [[joints]] entry), but no joint uses it"),
        ("wrong_shape.toml", 15, 7, "expected the centre of mass of body `torso` as 2 entries [along e, along n], found 3"),
        ("wrong_units.toml", 13, 9, r#"expected the mass of body `torso` in kg, found a formula in m: "l_B""#),
        ("wrong_value_type.toml", 6, 17, r#"invalid type: string "heavy", expected f64"#),
];

#[test]
fn every_malformed_file_names_file_line_column_and_expectation() {
    for &(file, line, column, message) in CASES {
        let e = error_of(file);
        assert!(e.file.ends_with(&format!("tests/malformed/{file}")), "{e}");
        assert_eq!((e.line, e.column), (line, column), "{file}: {e}");
        assert_eq!(e.message, message, "{file}");
        assert!(e.message.contains("expected"), "{file}: {e}");
        let shown = e.to_string();
        assert!(
            shown.ends_with(&format!(
                "tests/malformed/{file}:{line}:{column}: {message}"
            )),
            "{shown}"
        );
    }
}

#[test]
fn every_file_in_the_directory_is_a_case() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/malformed");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let mut cases: Vec<&str> = CASES.iter().map(|c| c.0).collect();
    cases.sort();
    assert_eq!(files, cases);
    assert!(cases.len() >= 10);
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    let e = error_of("no_such_model.toml");
    assert_eq!((e.line, e.column), (1, 1));
    assert!(
        e.message.starts_with("expected a readable model file"),
        "{e}"
    );
}
