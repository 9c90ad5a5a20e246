//! Every model file in `models/` is a valid description with the coordinates the spec names.

use modeler::description::{Coordinate, Description, JointType, SpringForm};
use modeler::error::Source;

fn describe(name: &str) -> Description {
    let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    Description::parse(
        name,
        &Source {
            name: &path,
            text: &text,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn coordinates_match_the_spec() {
    let cases: [(&str, &[&str], bool); 6] = [
        ("rigid", &["x", "z", "theta"], true),
        ("hybrid", &["x_h", "z_h", "theta", "l_s"], true),
        ("hybrid_implicit", &["x_h", "z_h", "theta", "l_s"], true),
        (
            "rigid_full",
            &["x", "z", "theta", "q_1", "q_2", "q_3", "q_4"],
            false,
        ),
        (
            "hybrid_full",
            &["x_h", "z_h", "theta", "l_s", "q_1", "q_2", "q_3", "q_4"],
            false,
        ),
        ("revolute", &["x_h", "z_h", "theta_h", "phi"], true),
    ];
    for (name, coordinates, reduced) in cases {
        let d = describe(name);
        assert_eq!(d.coordinates, coordinates, "{name}");
        assert_eq!(d.reduced(), reduced, "{name}");
        if reduced {
            assert_eq!(d.driven, ["q_1", "q_2", "q_3", "q_4"], "{name}");
        }
        let points: Vec<&str> = d.points.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            points,
            ["hip_f", "knee_f", "foot_f", "hip_h", "knee_h", "foot_h"],
            "{name}"
        );
        assert_eq!(d.contacts.len(), 2, "{name}");
        assert_eq!(d.actuators.len(), 4, "{name}");
        // Joints come parents first: the floating base leads.
        assert!(
            matches!(d.joints[0].kind, JointType::Floating { .. }),
            "{name}"
        );
        assert!(d.torso.is_some(), "{name}");
    }
}

#[test]
fn spines_are_declared_as_the_spec_says() {
    let hybrid = describe("hybrid");
    let spine = hybrid.spine.as_ref().unwrap();
    assert_eq!(spine.coordinate, 3);
    assert!(!spine.revolute);
    assert_eq!(spine.form, SpringForm::Explicit);
    assert_eq!(hybrid.params[spine.stiffness].name, "k_s");
    assert_eq!(hybrid.params[spine.rest].name, "l_rest");
    assert_eq!(hybrid.params[spine.lock_initial].name, "l_s_min");
    assert_eq!(hybrid.params[spine.lock_final].name, "l_s_max");
    assert_eq!(
        describe("hybrid_implicit").spine.unwrap().form,
        SpringForm::Implicit
    );
    let revolute = describe("revolute");
    let spine = revolute.spine.as_ref().unwrap();
    assert!(spine.revolute);
    assert_eq!(
        revolute.joints[spine.joint].coordinate(),
        Some(Coordinate::Generalized(3))
    );
    assert!(describe("rigid").spine.is_none());
}

#[test]
fn parameters_keep_file_order_and_table_one_values() {
    let d = describe("rigid");
    let names: Vec<&str> = d.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(&names[..3], ["m_B", "I_B", "l_B"]);
    let value = |n: &str| d.params[d.param(n).unwrap()].default;
    assert_eq!(value("m_B"), 22.5);
    assert_eq!(value("I_B"), 1.05);
    assert_eq!(value("l_B"), 0.8);
    assert_eq!(value("g"), 9.81);
    assert_eq!(value("tau_max"), 184.0);
    let full = describe("hybrid_full");
    let value = |n: &str| full.params[full.param(n).unwrap()].default;
    assert_eq!(
        (value("m_1"), value("m_2"), value("I_1"), value("I_2")),
        (0.4, 0.28, 0.004, 0.0028)
    );
    assert_eq!((value("l_s_min"), value("l_s_max")), (0.4, 0.6));
}
