//! URDF import: the paper arm reproduces the paper model exactly; a branched arm with fixed
//! joints and rotated inertials agrees with an independent homogeneous-matrix computation.

use muav::model::{
    Body, JointKind, Model, RootMass, UrdfOptions, load_model_toml_in, load_urdf_arm,
};
use muav::spatial::{Mat3, SpatialInertia, Transform, Vec3};
use nalgebra::Matrix4;
use std::path::Path;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/models")
        .join(name)
}

fn read(name: &str) -> String {
    std::fs::read_to_string(fixture(name)).unwrap()
}

/// `Rz(y) Ry(p) Rx(r)` written out from the elementary rotations (independent of the crate).
fn rpy(r: f64, p: f64, y: f64) -> Mat3<f64> {
    let rx = Mat3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Mat3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Mat3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// The homogeneous matrix of a URDF `<origin xyz rpy>`: child pose in the parent frame.
fn h(xyz: [f64; 3], angles: [f64; 3]) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&rpy(angles[0], angles[1], angles[2]));
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&Vec3::from(xyz));
    m
}

fn rot(m: &Matrix4<f64>) -> Mat3<f64> {
    m.fixed_view::<3, 3>(0, 0).into_owned()
}

fn pos(m: &Matrix4<f64>) -> Vec3<f64> {
    m.fixed_view::<3, 1>(0, 3).into_owned()
}

#[test]
fn paper_arm_urdf_on_the_paper_base_is_exactly_the_paper_model() {
    let arm = load_urdf_arm(
        &read("paper_arm.urdf"),
        "paper_arm.urdf",
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(arm.root, "vehicle");
    assert!(arm.root_body.is_none());
    let paper = Model::paper();
    let (mut model, warnings) = arm
        .attach(&paper.base, paper.gravity, "paper_arm.urdf")
        .unwrap();
    // the URDF's <limit> is read; otherwise the model is the paper's
    let limits = std::mem::take(&mut model.links[0].joint.limits);
    let range: f64 = "1.5708".parse().unwrap();
    assert_eq!(
        (limits.lower, limits.upper, limits.velocity, limits.effort),
        (Some(-range), Some(range), Some(10.0), Some(1.0))
    );
    assert_eq!(model, paper);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert_eq!(
        warnings[0].field,
        "paper_arm.urdf: link 'arm': inertial/inertia"
    );
}

/// The URDF's link poses in the root frame at zero joint variables, by homogeneous matrices.
struct Poses {
    camera: Matrix4<f64>,
    turret: Matrix4<f64>,
    upper: Matrix4<f64>,
    sensor: Matrix4<f64>,
    fore: Matrix4<f64>,
    tip: Matrix4<f64>,
    rail: Matrix4<f64>,
}

fn branched_poses() -> Poses {
    let camera = h([0.1, 0.0, -0.02], [0.0, 0.3, 0.0]);
    let turret = h([0.0, 0.0, -0.05], [0.0, 0.0, 0.4]);
    let upper = turret * h([0.02, 0.0, -0.03], [0.2, -0.1, 0.0]);
    let sensor = upper * h([0.03, 0.0, -0.15], [0.5, 0.0, 1.0]);
    let fore = upper * h([0.0, 0.0, -0.2], [0.0; 3]);
    let tip = fore * h([0.0, 0.0, -0.16], [0.0; 3]);
    let rail = h([-0.05, 0.0, -0.04], [0.0; 3]);
    Poses {
        camera,
        turret,
        upper,
        sensor,
        fore,
        tip,
        rail,
    }
}

/// A URDF inertial (pose in its link, mass, inertia in inertial axes) in a frame where the
/// link's pose is `link`: (mass, centre of mass, inertia about the centre of mass).
fn inertial_in(
    link: &Matrix4<f64>,
    xyz: [f64; 3],
    angles: [f64; 3],
    m: f64,
    i: Mat3<f64>,
) -> (f64, Vec3<f64>, Mat3<f64>) {
    let pose = link * h(xyz, angles);
    let r = rot(&pose);
    (m, pos(&pose), r * i * r.transpose())
}

fn sym(xx: f64, xy: f64, xz: f64, yy: f64, yz: f64, zz: f64) -> Mat3<f64> {
    Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// Mass, first moment and rotational inertia about the origin of point-summed parts.
fn about_origin(parts: &[(f64, Vec3<f64>, Mat3<f64>)]) -> (f64, Vec3<f64>, Mat3<f64>) {
    let mut out = (0.0, Vec3::zeros(), Mat3::zeros());
    for (m, c, i) in parts {
        out.0 += m;
        out.1 += c * *m;
        out.2 += i + (Mat3::identity() * c.norm_squared() - c * c.transpose()) * *m;
    }
    out
}

/// `body_X_root` at zero joint variables.
fn chain(model: &Model, body: usize) -> Transform<f64> {
    let mut x = Transform::identity();
    let mut b = body;
    while b > 0 {
        let l = &model.links[b - 1];
        x = x.compose(&l.joint.placement);
        b = l.parent;
    }
    x
}

fn branched() -> (Model, Vec<muav::model::Warning>, muav::model::UrdfArm) {
    let arm = load_urdf_arm(
        &read("branched_arm.urdf"),
        "branched_arm.urdf",
        &UrdfOptions::default(),
    )
    .unwrap();
    let (model, w) = arm
        .attach(&Model::paper().base, 9.8, "branched_arm.urdf")
        .unwrap();
    (model, w, arm)
}

#[test]
fn branched_arm_structure() {
    let (m, warnings, arm) = branched();
    let names: Vec<&str> = m.links.iter().map(|l| l.body.name.as_str()).collect();
    assert_eq!(names, ["turret", "upper", "fore", "rail"]);
    let joints: Vec<&str> = m.links.iter().map(|l| l.joint.name.as_str()).collect();
    assert_eq!(joints, ["yaw", "shoulder", "elbow", "slide"]);
    let parents: Vec<usize> = m.links.iter().map(|l| l.parent).collect();
    assert_eq!(parents, [0, 1, 2, 0]);
    let kinds: Vec<JointKind> = m.links.iter().map(|l| l.joint.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Prismatic
        ]
    );
    assert_eq!(m.links[2].joint.axis, Vec3::new(0.0, 0.6, 0.8));
    let frames: Vec<(&str, usize)> = m.frames.iter().map(|f| (f.name.as_str(), f.body)).collect();
    assert_eq!(
        frames,
        [("tip", 3), ("camera", 0), ("sensor", 2), ("rail", 4)]
    );
    // The root link (0.5 kg) and the camera welded to it (0.05 kg) stand for the vehicle.
    let root = arm.root_body.as_ref().unwrap();
    assert!((root.mass - 0.55).abs() < 1e-15);
    assert_eq!(m.base, Model::paper().base);
    assert!(
        warnings
            .iter()
            .any(|w| w.field == "branched_arm.urdf: link 'body'" && w.message.contains("ignored")),
        "{warnings:?}"
    );
    // Arm mass: turret + upper + sensor + fore + rail.
    assert!((m.total_mass() - m.base.mass - (0.08 + 0.12 + 0.04 + 0.07 + 0.03)).abs() < 1e-15);
}

#[test]
fn branched_arm_frames_and_axes_match_homogeneous_matrices() {
    let (m, _, _) = branched();
    let p = branched_poses();
    for (frame, pose) in [
        ("tip", &p.tip),
        ("camera", &p.camera),
        ("sensor", &p.sensor),
        ("rail", &p.rail),
    ] {
        let f = &m.frames[m.frame_index(frame).unwrap()];
        let x = chain(&m, f.body);
        let in_root = x.point_to_parent(&f.position);
        assert!(
            (in_root - pos(pose)).norm() < 1e-15,
            "{frame}: {in_root} vs {}",
            pos(pose)
        );
    }
    for (body, pose, axis) in [
        (1, &p.turret, Vec3::z()),
        (2, &p.upper, Vec3::y()),
        (3, &p.fore, Vec3::new(0.0, 0.6, 0.8)),
        (4, &p.rail, Vec3::x()),
    ] {
        let x = chain(&m, body);
        assert!((x.orientation() - rot(pose)).norm() < 1e-15);
        assert!((x.orientation() * m.links[body - 1].joint.axis - rot(pose) * axis).norm() < 1e-15);
    }
}

#[test]
fn fixed_joint_merging_preserves_mass_centre_and_inertia() {
    let (m, _, _) = branched();
    let p = branched_poses();
    // Every moving link's inertial in the root frame, by hand.
    let parts = [
        inertial_in(
            &p.turret,
            [0.01, 0.0, -0.02],
            [0.1, 0.2, 0.3],
            0.08,
            sym(1e-4, 1e-5, -2e-6, 2e-4, 3e-6, 1.5e-4),
        ),
        inertial_in(
            &p.upper,
            [0.0, 0.0, -0.1],
            [0.0, 0.0, 0.5],
            0.12,
            sym(4e-4, 0.0, 0.0, 4e-4, 0.0, 2e-5),
        ),
        inertial_in(
            &p.sensor,
            [0.01, 0.02, 0.0],
            [0.3, 0.2, 0.1],
            0.04,
            sym(3e-5, 1e-6, 0.0, 2e-5, 0.0, 2.5e-5),
        ),
        inertial_in(
            &p.fore,
            [0.0, 0.0, -0.08],
            [0.0; 3],
            0.07,
            sym(1.5e-4, 0.0, 0.0, 1.5e-4, 0.0, 1e-5),
        ),
        inertial_in(
            &p.rail,
            [0.0; 3],
            [0.0; 3],
            0.03,
            sym(1e-5, 0.0, 0.0, 1e-5, 0.0, 1e-5),
        ),
    ];
    let (mass, first, inertia) = about_origin(&parts);
    // The same from the model's bodies, through Featherstone's spatial transforms.
    let mut total = SpatialInertia::zero();
    for b in 1..m.n_bodies() {
        total += m.links[b - 1]
            .body
            .spatial_inertia()
            .to_parent(&chain(&m, b));
    }
    assert!((total.mass - mass).abs() < 1e-15);
    assert!((total.h - first).norm() < 1e-16, "{} vs {first}", total.h);
    assert!(
        (total.rot - inertia).norm() < 1e-17,
        "{} vs {inertia}",
        total.rot
    );

    // The merged body "upper" (+ sensor) by itself, in the upper frame, by hand.
    let upper = &m.links[1].body;
    let in_upper = |pose: &Matrix4<f64>| p.upper.try_inverse().unwrap() * pose;
    let a = inertial_in(
        &in_upper(&p.upper),
        [0.0, 0.0, -0.1],
        [0.0, 0.0, 0.5],
        0.12,
        sym(4e-4, 0.0, 0.0, 4e-4, 0.0, 2e-5),
    );
    let s = inertial_in(
        &in_upper(&p.sensor),
        [0.01, 0.02, 0.0],
        [0.3, 0.2, 0.1],
        0.04,
        sym(3e-5, 1e-6, 0.0, 2e-5, 0.0, 2.5e-5),
    );
    let com = (a.1 * a.0 + s.1 * s.0) / (a.0 + s.0);
    let shift = |(m, c, i): (f64, Vec3<f64>, Mat3<f64>)| {
        let d = c - com;
        i + (Mat3::identity() * d.norm_squared() - d * d.transpose()) * m
    };
    let i_com = shift(a) + shift(s);
    assert!((upper.mass - 0.16).abs() < 1e-15);
    assert!((upper.com - com).norm() < 1e-15, "{} vs {com}", upper.com);
    assert!((upper.inertia - i_com).norm() < 1e-17);
}

#[test]
fn two_welded_rods_by_hand() {
    // Link a: 1 kg at (0,0,−0.1), diag(1,2,3)e-3. Link b welded 0.2 m below, turned 90° about z:
    // 1 kg at (0,0,−0.1) in b, diag(4,5,6)e-3 in b axes → diag(5,4,6)e-3 in a axes.
    // Composite: 2 kg at (0,0,−0.2); each part 0.1 m from it along z adds diag(0.01,0.01,0).
    let urdf = r#"<robot name="rods">
      <link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="1 0 0"/></joint>
      <link name="a"><inertial><origin xyz="0 0 -0.1"/><mass value="1"/>
        <inertia ixx="1e-3" ixy="0" ixz="0" iyy="2e-3" iyz="0" izz="3e-3"/></inertial></link>
      <joint name="weld" type="fixed"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 -0.2" rpy="0 0 1.5707963267948966"/></joint>
      <link name="b"><inertial><origin xyz="0 0 -0.1"/><mass value="1"/>
        <inertia ixx="4e-3" ixy="0" ixz="0" iyy="5e-3" iyz="0" izz="6e-3"/></inertial></link>
    </robot>"#;
    let arm = load_urdf_arm(urdf, "rods.urdf", &UrdfOptions::default()).unwrap();
    assert_eq!(arm.links.len(), 1);
    let b = &arm.links[0].body;
    assert_eq!(b.mass, 2.0);
    assert!((b.com - Vec3::new(0.0, 0.0, -0.2)).norm() < 1e-16);
    let expected = Mat3::from_diagonal(&Vec3::new(0.026, 0.026, 0.009));
    assert!((b.inertia - expected).norm() < 1e-16, "{}", b.inertia);
    // The leaf b is a frame on the merged body, 0.2 m below the joint.
    assert_eq!(arm.frames.len(), 1);
    assert_eq!(arm.frames[0].name, "b");
    assert!((arm.frames[0].position - Vec3::new(0.0, 0.0, -0.2)).norm() < 1e-16);
}

#[test]
fn root_mass_can_be_added_to_the_base() {
    let options = UrdfOptions {
        root_mass: RootMass::Add,
        ..Default::default()
    };
    let arm = load_urdf_arm(&read("branched_arm.urdf"), "b.urdf", &options).unwrap();
    assert!(arm.warnings.iter().all(|w| !w.message.contains("ignored")));
    let vehicle = Model::paper().base;
    let base: Body = arm.base(&vehicle);
    let camera = inertial_in(
        &branched_poses().camera,
        [0.01, 0.0, 0.0],
        [0.0, 0.0, 0.2],
        0.05,
        sym(1e-5, 0.0, 0.0, 2e-5, 0.0, 2e-5),
    );
    let parts = [
        (vehicle.mass, vehicle.com, vehicle.inertia),
        (
            0.5,
            Vec3::new(0.0, 0.0, 0.01),
            sym(2e-3, 0.0, 0.0, 2e-3, 0.0, 3e-3),
        ),
        camera,
    ];
    let (mass, first, about) = about_origin(&parts);
    assert!((base.mass - 1.425).abs() < 1e-15 && (base.mass - mass).abs() < 1e-15);
    assert!((base.com - first / mass).norm() < 1e-16);
    let base_about = SpatialInertia::from_com(base.mass, base.com, base.inertia).rot;
    assert!((base_about - about).norm() < 1e-16);
}

#[test]
fn chosen_frames_and_toml_with_a_branched_urdf() {
    let options = UrdfOptions {
        frames: Some(vec!["upper".into(), "tip".into()]),
        ..Default::default()
    };
    let arm = load_urdf_arm(&read("branched_arm.urdf"), "b.urdf", &options).unwrap();
    let f: Vec<(&str, usize)> = arm
        .frames
        .iter()
        .map(|f| (f.name.as_str(), f.body))
        .collect();
    assert_eq!(f, [("tip", 3), ("upper", 2)]);
    assert_eq!(arm.frames[1].position, Vec3::zeros());

    let text = r#"gravity = 9.8
[base]
name = "vehicle"
mass = 0.875
inertia = [9.5065e-3, 1.0e-2, 1.658e-2]
[arm]
urdf = "branched_arm.urdf"
root_mass = "add"
[[frame]]
name = "elbow_marker"
body = "fore"
position = [0.0, 0.0, 0.0]
"#;
    let (m, w, _) = load_model_toml_in(text, "b.toml", Some(&fixture(""))).unwrap();
    assert_eq!(m.n_joints(), 4);
    assert!((m.base.mass - 1.425).abs() < 1e-15);
    let names: Vec<&str> = m.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["tip", "camera", "sensor", "rail", "elbow_marker"]);
    assert_eq!(m.frames[4].body, 3);
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn non_unit_axes_are_normalised_with_a_warning() {
    let urdf = r#"<robot name="r"><link name="v"/>
      <joint name="j" type="prismatic"><parent link="v"/><child link="a"/><axis xyz="0 0 2"/></joint>
      <link name="a"/></robot>"#;
    let arm = load_urdf_arm(urdf, "r.urdf", &UrdfOptions::default()).unwrap();
    assert_eq!(arm.links[0].joint.axis, Vec3::z());
    assert_eq!(arm.warnings.len(), 1);
    assert_eq!(arm.warnings[0].field, "r.urdf: joint 'j': axis xyz");
}

#[test]
fn every_bad_urdf_gives_one_line_naming_the_element() {
    let wrap = |body: &str| format!("<robot name=\"r\"><link name=\"v\"/>{body}</robot>");
    let joint = |attrs: &str, inner: &str| {
        wrap(&format!(
            "<joint name=\"shoulder\" {attrs}><parent link=\"v\"/><child link=\"a\"/>{inner}</joint><link name=\"a\"/>"
        ))
    };
    let inertial = |inner: &str| {
        wrap(&format!(
            "<joint name=\"j\" type=\"revolute\"><parent link=\"v\"/><child link=\"a\"/></joint><link name=\"a\"><inertial>{inner}</inertial></link>"
        ))
    };
    let full =
        "<mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>";
    let cases: Vec<(String, &str)> = vec![
        ("<robot><link name=\"v\"></robot>".into(), "b.urdf: XML error"),
        ("<model name=\"x\"/>".into(), "root element is <model>, expected <robot>"),
        ("<robot name=\"r\"/>".into(), "robot: has no <link>"),
        (joint("type=\"floating\"", ""), "joint 'shoulder': type: 'floating' is not supported"),
        (joint("type=\"planar\"", ""), "joint 'shoulder': type: 'planar' is not supported"),
        (joint("type=\"ball\"", ""), "joint 'shoulder': type: 'ball' is not supported"),
        (joint("", ""), "joint 'shoulder': type: missing attribute"),
        (joint("type=\"revolute\"", "<axis xyz=\"0 1\"/>"), "joint 'shoulder': axis xyz: expected 3 finite numbers (got \"0 1\")"),
        (joint("type=\"revolute\"", "<axis xyz=\"0 0 0\"/>"), "joint 'shoulder': axis xyz: must be a non-zero direction"),
        (joint("type=\"revolute\"", "<axis xyz=\"0 nan 1\"/>"), "joint 'shoulder': axis xyz: expected 3 finite numbers"),
        (joint("type=\"revolute\"", "<axis/>"), "joint 'shoulder': axis xyz: missing attribute"),
        (joint("type=\"revolute\"", "<origin xyz=\"0 0 0\" rpy=\"0 0 x\"/>"), "joint 'shoulder': origin rpy: expected 3 finite numbers (got \"0 0 x\")"),
        (joint("type=\"revolute\"", "<origin xyz=\"0 0 0 0\"/>"), "joint 'shoulder': origin xyz: expected 3 finite numbers"),
        (wrap("<joint name=\"j\" type=\"fixed\"><parent link=\"v\"/><child link=\"hand\"/></joint>"), "joint 'j': child link: no link named 'hand'"),
        (wrap("<joint name=\"j\" type=\"fixed\"><child link=\"v\"/></joint>"), "joint 'j': missing <parent>"),
        (wrap("<joint name=\"j\" type=\"fixed\"><parent link=\"v\"/><child link=\"v\"/></joint>"), "joint 'j': child: a link cannot be its own parent"),
        (wrap("<link name=\"v\"/>"), "link 'v': duplicate link name"),
        (wrap("<link name=\"w\"/>"), "robot: several root links (v, w)"),
        (wrap("<link name=\"a\"/><link name=\"b\"/><joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>"), "not connected to the root link 'v' (the joints form a cycle)"),
        ("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>".into(), "no root link"),
        (wrap("<link name=\"a\"/><joint name=\"j\" type=\"fixed\"><parent link=\"v\"/><child link=\"a\"/></joint><joint name=\"k\" type=\"fixed\"><parent link=\"v\"/><child link=\"a\"/></joint>"), "joint 'k': child: link 'a' is already the child of joint 'j'"),
        (wrap("<link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"fixed\"><parent link=\"v\"/><child link=\"a\"/></joint><joint name=\"j\" type=\"fixed\"><parent link=\"v\"/><child link=\"b\"/></joint>"), "joint 'j': duplicate joint name"),
        (inertial("<mass value=\"-1\"/>"), "link 'a': inertial: mass value: must be non-negative (got -1)"),
        (inertial("<mass value=\"heavy\"/>"), "link 'a': inertial: mass value: expected a finite number (got \"heavy\")"),
        (inertial("<inertia ixx=\"1\"/>"), "link 'a': inertial: missing <mass>"),
        (inertial("<mass value=\"1\"/>"), "link 'a': inertial: missing <inertia>"),
        (inertial("<mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\"/>"), "link 'a': inertial: inertia izz: missing attribute"),
        (inertial("<mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"-1\" iyz=\"0\" izz=\"1\"/>"), "link 'a': inertial/inertia: must be positive semi-definite"),
        (inertial("<mass value=\"1\"/><inertia ixx=\"1\" ixy=\"inf\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>"), "link 'a': inertial: inertia ixy: expected a finite number"),
        (inertial(&format!("<origin rpy=\"0 0\"/>{full}")), "link 'a': inertial: origin rpy: expected 3 finite numbers"),
    ];
    for (text, expected) in &cases {
        let err = match load_urdf_arm(text, "b.urdf", &UrdfOptions::default()) {
            Ok(_) => panic!("accepted a bad URDF (expected {expected}):\n{text}"),
            Err(e) => e.to_string(),
        };
        eprintln!("{err}");
        assert!(!err.contains('\n'), "not one line: {err}");
        assert!(err.starts_with("b.urdf: "), "{err}");
        assert!(err.contains(expected), "expected `{expected}` in `{err}`");
    }
    let options = UrdfOptions {
        frames: Some(vec!["hand".into()]),
        ..Default::default()
    };
    let err = load_urdf_arm(&read("paper_arm.urdf"), "b.urdf", &options)
        .unwrap_err()
        .to_string();
    assert_eq!(err, "b.urdf: frames: no link named 'hand'");
    let options = UrdfOptions {
        frames: Some(vec!["tip".into(), "tip".into()]),
        ..Default::default()
    };
    let err = load_urdf_arm(&read("paper_arm.urdf"), "b.urdf", &options)
        .unwrap_err()
        .to_string();
    assert_eq!(err, "b.urdf: frames: link 'tip' listed twice");
}
