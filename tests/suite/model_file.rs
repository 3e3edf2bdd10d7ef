//! Model files (TOML): the default file, the paper model through a URDF, and bad files.

use muav::model::{
    JointKind, Model, ModelSpec, default_model_toml, load_model_file, load_model_toml,
};
use std::path::Path;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/models")
        .join(name)
}

#[test]
fn default_file_reads_back_to_exactly_the_paper_model() {
    let text = default_model_toml();
    let (model, warnings, rotors) = load_model_toml(&text, "default.toml").unwrap();
    assert_eq!(model, Model::paper());
    assert!(rotors.is_none());
    // The only warning is the paper's unphysical arm inertia, named as in the file.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert_eq!(warnings[0].field, "default.toml: link[0].inertia");
    assert!(warnings[0].message.contains("triangle inequality"));
    // The spec itself round-trips too.
    let spec = ModelSpec::from_toml(&text, "default.toml").unwrap();
    assert_eq!(spec, ModelSpec::from_model(&Model::paper()));
}

#[test]
fn default_file_comments_every_field() {
    let text = default_model_toml();
    for l in text.lines() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') || l.starts_with('[') {
            continue;
        }
        assert!(l.contains(" # "), "field without a comment: {l}");
    }
    for key in [
        "gravity",
        "name",
        "mass",
        "inertia",
        "com",
        "parent",
        "joint",
        "joint_name",
        "axis",
        "origin",
        "rpy",
        "body",
        "position",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{key} "))),
            "{key} missing"
        );
    }
    assert!(text.contains("triangle inequality"));
    assert!(text.contains("serial or branched arm"));
}

#[test]
fn paper_model_through_a_toml_file_naming_a_urdf() {
    let (mut model, warnings, _) = load_model_file(&fixture("paper_arm.toml")).unwrap();
    // the URDF adds the joint's limits to the paper's model
    assert!(std::mem::take(&mut model.links[0].joint.limits).any());
    assert_eq!(model, Model::paper());
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0]
            .field
            .ends_with("paper_arm.urdf: link 'arm': inertial/inertia"),
        "{}",
        warnings[0].field
    );
}

#[test]
fn any_valid_model_round_trips_through_its_spec() {
    // A branched 3-joint model with a rotated joint frame and a full inertia.
    let mut m = Model::paper();
    let mut l2 = m.links[0].clone();
    l2.parent = 1;
    l2.joint.name = "elbow".into();
    l2.joint.kind = JointKind::Prismatic;
    l2.joint.axis = muav::spatial::Vec3::new(0.6, 0.0, 0.8);
    l2.joint.placement = muav::spatial::Transform::from_pose(
        muav::spatial::euler_zyx(0.3, -0.2, 1.1),
        muav::spatial::Vec3::new(0.0, 0.01, -0.2),
    );
    l2.body.name = "forearm".into();
    l2.body.inertia =
        muav::spatial::Mat3::new(3e-3, 1e-4, -2e-4, 1e-4, 2e-3, 5e-5, -2e-4, 5e-5, 2.5e-3);
    let mut l3 = l2.clone();
    l3.parent = 0;
    l3.joint.name = "boom".into();
    l3.body.name = "boom".into();
    m.links.push(l2);
    m.links.push(l3);
    m.frames.push(muav::model::Frame {
        name: "wrist".into(),
        body: 2,
        position: muav::spatial::Vec3::new(0.1, -0.2, 0.3),
    });
    let spec = ModelSpec::from_model(&m);
    let text = spec.to_toml_commented();
    let (back, _, _) = load_model_toml(&text, "m.toml").unwrap();
    assert_eq!(back, m);
    let text = toml::to_string(&spec).unwrap();
    assert_eq!(load_model_toml(&text, "m.toml").unwrap().0, m);
}

#[test]
fn optional_fields_defaults_and_axis_normalisation() {
    let text = r#"
gravity = 9.81
[base]
name = "quad"
mass = 1
inertia = [[1e-2, 0, 0], [0, 1e-2, 0], [0, 0, 2e-2]]
[[link]]
name = "a"
parent = "quad"
joint = "prismatic"
axis = [0, 0, -2]
origin = [0, 0, -0.05]
mass = 0.1
inertia = [1e-4, 1e-4, 1e-4]
[[frame]]
name = "tip"
body = "a"
position = [0, 0, -0.1]
[rotors]
layout = "x"
arm_length = 0.225
"#;
    let (m, w, rotors) = load_model_toml(text, "f.toml").unwrap();
    assert_eq!(m.links[0].joint.name, "a_joint");
    assert_eq!(m.links[0].joint.kind, JointKind::Prismatic);
    assert_eq!(
        m.links[0].joint.axis,
        muav::spatial::Vec3::new(0.0, 0.0, -1.0)
    );
    assert_eq!(
        m.links[0].joint.placement.rot,
        muav::spatial::Mat3::identity()
    );
    assert_eq!(m.links[0].body.com, muav::spatial::Vec3::zeros());
    assert_eq!(m.base.mass, 1.0);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].field, "f.toml: link[0].axis");
    let rotors = rotors.unwrap();
    assert_eq!(rotors["layout"].as_str(), Some("x"));
    assert_eq!(rotors["arm_length"].as_float(), Some(0.225));
}

#[test]
fn rpy_gives_the_urdf_rotation() {
    // rpy = (0, 0, π/2): the joint frame's x axis is the parent's y axis.
    let text = default_model_toml().replace(
        "rpy = [0.0, 0.0, 0.0]",
        "rpy = [0.0, 0.0, 1.5707963267948966]",
    );
    let (m, _, _) = load_model_toml(&text, "r.toml").unwrap();
    let x_in_parent = m.links[0].joint.placement.orientation() * muav::spatial::Vec3::x();
    assert!((x_in_parent - muav::spatial::Vec3::y()).norm() < 1e-15);
}

const GOOD: &str = r#"gravity = 9.8
[base]
name = "vehicle"
mass = 0.875
inertia = [9.5065e-3, 1.0e-2, 1.658e-2]
[[link]]
name = "arm"
parent = "vehicle"
joint = "revolute"
joint_name = "shoulder"
axis = [0, -1, 0]
origin = [0, 0, 0]
mass = 0.106
com = [0, 0, -0.1]
inertia = [1e-3, 2.37e-3, 1.5e-3]
[[link]]
name = "fore"
parent = "arm"
joint = "revolute"
axis = [0, 1, 0]
origin = [0, 0, -0.2]
mass = 0.05
inertia = [1e-4, 1e-4, 1e-4]
[[frame]]
name = "tip"
body = "fore"
position = [0, 0, -0.1]
"#;

/// Replaces the first occurrence of `from` in the good file.
fn bad(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn the_good_file_is_good() {
    let (m, w, _) = load_model_toml(GOOD, "bad.toml").unwrap();
    assert_eq!(m.n_joints(), 2);
    assert_eq!(m.links[1].parent, 1);
    assert_eq!(m.frames[0].body, 2);
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn every_bad_file_gives_one_line_naming_the_field() {
    let second_fore = "name = \"fore\"\nparent = \"arm\"";
    let cases: Vec<(String, &str)> = vec![
        (bad("gravity = 9.8", "gravity = "), "bad.toml:1:"),
        (
            bad("[[link]]\nname = \"arm\"", "[[link]\nname = \"arm\""),
            "bad.toml:6:",
        ),
        (
            format!("foo = 1\n{GOOD}"),
            "bad.toml:1:1: foo: unknown field",
        ),
        (
            bad("mass = 0.106", "mass = 0.106\ncolour = \"red\""),
            "link[0].colour: unknown field",
        ),
        (
            bad("mass = 0.106", "mass = \"heavy\""),
            "bad.toml:13:8: link[0].mass: invalid type",
        ),
        (bad("mass = 0.05\n", ""), "link[1].mass: missing"),
        (bad("gravity = 9.8\n", ""), "bad.toml: gravity: missing"),
        (
            bad("com = [0, 0, -0.1]", "com = [0, 0]"),
            "link[0].com: invalid length 2",
        ),
        (
            bad("axis = [0, -1, 0]", "axis = \"y\""),
            "link[0].axis: invalid type",
        ),
        (
            bad("inertia = [1e-4, 1e-4, 1e-4]", "inertia = [1e-4, 1e-4]"),
            "link[1].inertia: expected 3 principal moments",
        ),
        (
            bad("inertia = [1e-4, 1e-4, 1e-4]", "inertia = 1e-4"),
            "link[1].inertia: expected 3 principal moments",
        ),
        (
            bad("joint = \"revolute\"", "joint = \"ball\""),
            "link[0].joint: unknown variant `ball`",
        ),
        (
            bad("parent = \"vehicle\"", "parent = \"plane\""),
            "bad.toml: link[0].parent: no body named 'plane'",
        ),
        (
            bad("parent = \"vehicle\"", "parent = \"fore\""),
            "link[0].parent: 'fore' is link[1], listed later: list parents before their children",
        ),
        (
            bad(second_fore, "name = \"fore\"\nparent = \"fore\""),
            "link[1].parent: a link cannot be its own parent",
        ),
        (
            bad(second_fore, "name = \"arm\"\nparent = \"arm\""),
            "link[1].name: duplicate body name 'arm'",
        ),
        (
            bad("name = \"arm\"", "name = \"vehicle\""),
            "link[0].name: duplicate body name 'vehicle'",
        ),
        (
            bad("axis = [0, -1, 0]", "axis = [0, 0, 0]"),
            "link[0].axis: must be a non-zero direction",
        ),
        (
            bad("axis = [0, -1, 0]", "axis = [0, nan, 0]"),
            "link[0].axis: must be finite",
        ),
        (
            bad("mass = 0.106", "mass = nan"),
            "bad.toml: link[0].mass: must be finite",
        ),
        (
            bad("mass = 0.106", "mass = -0.1"),
            "bad.toml: link[0].mass: must be non-negative (got -0.1)",
        ),
        (
            bad("mass = 0.05", "mass = inf"),
            "link[1].mass: must be finite",
        ),
        (
            bad("com = [0, 0, -0.1]", "com = [0, 0, inf]"),
            "link[0].com: must be finite",
        ),
        (
            bad("origin = [0, 0, -0.2]", "origin = [nan, 0, -0.2]"),
            "link[1].origin: must be finite",
        ),
        (
            bad(
                "inertia = [1e-4, 1e-4, 1e-4]",
                "inertia = [[1e-4, 1e-5, 0], [0, 1e-4, 0], [0, 0, 1e-4]]",
            ),
            "link[1].inertia: must be symmetric",
        ),
        (
            bad(
                "inertia = [1e-4, 1e-4, 1e-4]",
                "inertia = [1e-4, -1e-4, 1e-4]",
            ),
            "link[1].inertia: must be positive semi-definite",
        ),
        (
            bad(
                "inertia = [1e-4, 1e-4, 1e-4]",
                "inertia = [[1e-4, 2e-4, 0], [2e-4, 1e-4, 0], [0, 0, 1e-4]]",
            ),
            "link[1].inertia: must be positive semi-definite",
        ),
        (
            bad(
                "inertia = [1e-4, 1e-4, 1e-4]",
                "inertia = [1e-4, nan, 1e-4]",
            ),
            "link[1].inertia: must be finite",
        ),
        (
            bad("mass = 0.875", "mass = 0"),
            "bad.toml: base.mass: must be positive (got 0)",
        ),
        (
            bad(
                "inertia = [9.5065e-3, 1.0e-2, 1.658e-2]",
                "inertia = [0, 1.0e-2, 1.658e-2]",
            ),
            "base.inertia: must be positive definite",
        ),
        (
            bad("gravity = 9.8", "gravity = -9.8"),
            "bad.toml: gravity: must be finite and non-negative",
        ),
        (
            bad(
                "origin = [0, 0, 0]",
                "origin = [0, 0, 0]\nrpy = [0, 0, 0]\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
            ),
            "link[0].rotation: give rpy or rotation, not both",
        ),
        (
            bad(
                "origin = [0, 0, 0]",
                "origin = [0, 0, 0]\nrotation = [[1, 0, 0], [0, 2, 0], [0, 0, 1]]",
            ),
            "link[0].rotation: must be a rotation matrix",
        ),
        (
            bad(
                "origin = [0, 0, 0]",
                "origin = [0, 0, 0]\nrotation = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]",
            ),
            "link[0].rotation: must be a rotation matrix",
        ),
        (
            bad(
                "origin = [0, 0, 0]",
                "origin = [0, 0, 0]\nrpy = [0, nan, 0]",
            ),
            "link[0].rpy: must be finite",
        ),
        (
            bad("body = \"fore\"", "body = \"hand\""),
            "frame[0].body: no body named 'hand'",
        ),
        (
            bad("position = [0, 0, -0.1]", "position = [0, 0, nan]"),
            "frame[0].position: must be finite",
        ),
        (
            bad("name = \"tip\"", "name = \"tip\"\nname = \"tip2\""),
            "bad.toml:26:1: duplicate key",
        ),
        (
            format!("{GOOD}[arm]\nurdf = \"x.urdf\"\n"),
            "bad.toml: arm: cannot be combined with [[link]] tables",
        ),
        (
            format!("{GOOD}[arm]\nurdf = \"x.urdf\"\ncolour = 1\n"),
            "arm.colour: unknown field",
        ),
        (
            bad("[base]\n", "[base]\nnmae = \"x\"\n"),
            "base.nmae: unknown field",
        ),
        (String::new(), "bad.toml: gravity: missing"),
    ];
    for (text, expected) in &cases {
        let err = match load_model_toml(text, "bad.toml") {
            Ok(_) => panic!("accepted a bad file (expected {expected}):\n{text}"),
            Err(e) => e.to_string(),
        };
        assert!(!err.contains('\n'), "not one line: {err}");
        assert!(err.starts_with("bad.toml"), "{err}");
        eprintln!("{err}");
        assert!(err.contains(expected), "expected `{expected}` in `{err}`");
    }
}

#[test]
fn missing_urdf_is_a_clear_error() {
    let text = r#"gravity = 9.8
[base]
name = "vehicle"
mass = 0.875
inertia = [9.5065e-3, 1.0e-2, 1.658e-2]
[arm]
urdf = "no_such_arm.urdf"
"#;
    let err = muav::model::load_model_toml_in(text, "m.toml", Some(&fixture("")))
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("m.toml: arm.urdf: could not read"), "{err}");
    assert!(!err.contains('\n'));
}

#[test]
fn physically_impossible_inertias_warn_but_load() {
    let text = bad(
        "inertia = [1e-4, 1e-4, 1e-4]",
        "inertia = [1e-4, 1e-4, 3e-4]",
    );
    let (_, w, _) = load_model_toml(&text, "w.toml").unwrap();
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].field, "w.toml: link[1].inertia");
}
