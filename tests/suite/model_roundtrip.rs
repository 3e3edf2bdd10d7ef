//! Property tests: model specs and models round-trip through TOML text exactly.

use crate::common::strategies::{psd, tree, vec3};
use muav::model::{
    ArmSpec, BaseSpec, FrameSpec, InertiaSpec, JointKindSpec, LimitsSpec, LinkSpec, Model,
    ModelSpec, RootMass, load_model_toml,
};
use muav::spatial::{Mat3, Transform, euler_zyx};
use proptest::prelude::*;

/// Any float TOML can hold and compare: finite of every magnitude (subnormal to huge), ±inf.
fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -10.0..10.0f64,
        4 => prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

fn triple() -> impl Strategy<Value = [f64; 3]> {
    [float(), float(), float()]
}

fn name() -> impl Strategy<Value = String> {
    "[a-zA-Z_][a-zA-Z0-9_ .\"'\\\\é-]{0,8}"
}

fn inertia() -> impl Strategy<Value = InertiaSpec> {
    prop_oneof![
        triple().prop_map(InertiaSpec::Principal),
        [triple(), triple(), triple()].prop_map(InertiaSpec::Full),
    ]
}

fn link() -> impl Strategy<Value = LinkSpec> {
    (
        (
            name(),
            name(),
            prop_oneof![
                Just(JointKindSpec::Revolute),
                Just(JointKindSpec::Prismatic)
            ],
        ),
        (prop::option::of(name()), triple(), triple()),
        (
            prop::option::of(triple()),
            prop::option::of([triple(), triple(), triple()]),
        ),
        (float(), prop::option::of(triple()), inertia()),
        prop::option::of(limits()),
    )
        .prop_map(
            |(
                (name, parent, joint),
                (joint_name, axis, origin),
                (rpy, rotation),
                (mass, com, inertia),
                limits,
            )| LinkSpec {
                name,
                parent,
                joint,
                joint_name,
                axis,
                origin,
                rpy,
                rotation,
                limits,
                mass,
                com,
                inertia,
            },
        )
}

fn limits() -> impl Strategy<Value = LimitsSpec> {
    let opt = || prop::option::of(float());
    (opt(), opt(), opt(), opt()).prop_map(|(lower, upper, velocity, effort)| LimitsSpec {
        lower,
        upper,
        velocity,
        effort,
    })
}

fn spec() -> impl Strategy<Value = ModelSpec> {
    let base = (name(), float(), inertia(), prop::option::of(triple())).prop_map(
        |(name, mass, inertia, com)| BaseSpec {
            name,
            mass,
            inertia,
            com,
            size: None,
        },
    );
    let frame = (name(), name(), triple()).prop_map(|(name, body, position)| FrameSpec {
        name,
        body,
        position,
    });
    let arm = (
        name(),
        prop::option::of(prop::collection::vec(name(), 0..3)),
        prop::option::of(prop_oneof![Just(RootMass::Ignore), Just(RootMass::Add)]),
    )
        .prop_map(|(urdf, frames, root_mass)| ArmSpec {
            urdf,
            frames,
            root_mass,
        });
    let rotors = prop::option::of((float(), name()).prop_map(|(x, s)| {
        let mut t = toml::Table::new();
        t.insert("arm_length".into(), toml::Value::Float(x));
        t.insert("layout".into(), toml::Value::String(s));
        t.insert("count".into(), toml::Value::Integer(4));
        toml::Value::Table(t)
    }));
    (
        float(),
        base,
        prop::collection::vec(link(), 0..4),
        prop::option::of(arm),
        prop::collection::vec(frame, 0..3),
        rotors,
    )
        .prop_map(|(gravity, base, link, arm, frame, rotors)| ModelSpec {
            gravity,
            base,
            link,
            arm,
            frame,
            rotors,
        })
}

/// A valid tree of 0..5 links (placements with or without rotation, bodies of any mass and a
/// positive semi-definite inertia) and 0..3 frames.
fn valid_model() -> impl Strategy<Value = Model> {
    let placement = (vec3(0.5), prop::option::of(vec3(3.2))).prop_map(|(origin, angles)| {
        let r = angles.map_or(Mat3::identity(), |a| euler_zyx(a[0], a[1], a[2]));
        Transform::from_pose(r, origin)
    });
    let body = (0.0..2.0f64, vec3(0.3), psd(0.0));
    tree(
        (0.1..5.0f64, vec3(0.01), psd(1e-3)),
        prop::collection::vec(crate::common::strategies::link(placement, body), 0..5),
        prop::collection::vec((any::<prop::sample::Index>(), vec3(0.5)), 0..3),
        0.0..20.0f64,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn specs_round_trip_through_serialized_toml(s in spec()) {
        let text = toml::to_string(&s).unwrap();
        let back = ModelSpec::from_toml(&text, "p.toml").unwrap();
        prop_assert_eq!(back, s, "{}", text);
    }

    #[test]
    fn specs_round_trip_through_commented_toml(s in spec()) {
        let text = s.to_toml_commented();
        let back = ModelSpec::from_toml(&text, "p.toml").unwrap();
        prop_assert_eq!(back, s, "{}", text);
    }

    #[test]
    fn valid_models_round_trip_exactly(m in valid_model()) {
        prop_assert!(m.validate().is_ok());
        let text = ModelSpec::from_model(&m).to_toml_commented();
        let (back, _, _) = load_model_toml(&text, "p.toml").unwrap();
        prop_assert_eq!(back, m);
    }
}

/// A URDF arm's joint limits survive a model file and a scenario file: written out and read
/// back, the model is the same, limits included; a range upside down is one line naming the key.
#[test]
fn joint_limits_round_trip_through_model_and_scenario_files() {
    use crate::arm_robust::{Seg, chain_urdf, model_of, pushing};
    let urdf = chain_urdf(&[
        Seg {
            kind: "revolute",
            axis: "0 1 0",
            length: 0.12,
            limit: r#"lower="-0.4" upper="0.4" velocity="3" effort="2""#,
        },
        Seg {
            kind: "prismatic",
            axis: "0 0 -1",
            length: 0.1,
            limit: r#"lower="0" upper="0.02""#,
        },
    ]);
    let m = model_of(&urdf);
    assert!(m.links.iter().all(|l| l.joint.limits.any()));
    let text = ModelSpec::from_model(&m).to_toml_commented();
    let (back, _, _) = load_model_toml(&text, "p.toml").unwrap();
    assert_eq!(back, m, "{text}");
    let sc = pushing(m.clone(), vec![0.0, 0.0]);
    let file = muav::scenario::scenario_file(&sc);
    let (again, _) = muav::scenario::load_scenario(&file, std::path::Path::new("s.toml")).unwrap();
    assert_eq!(again.system.model, m);
    let bad = text.replace("upper = 0.4", "upper = -0.5");
    let e = load_model_toml(&bad, "p.toml").unwrap_err().to_string();
    assert!(
        e.contains("link[0].limits") && e.contains("above upper"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
}
