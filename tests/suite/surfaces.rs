//! Surfaces of any shape: each kind's signed distance and normal against its closest point
//! known from geometry, the normal as the distance's gradient (automatic differentiation
//! against central differences), a plane surface reproducing the `[wall]` bit for bit, the
//! `pipe-slide` scenario's force along the pipe's normal, and vehicle collisions (the time
//! from geometry, the environments terminating).

use muav::analysis::sweep::apply_parameter;
use muav::control::signal::Signal;
use muav::environment::surface::{Cuboid, Cylinder, Plane, Sphere};
use muav::environment::{ContactLaw, Geometry, Shape, Surface};
use muav::plant::PlantWorkspace;
use muav::scenario::{
    RunResult, Scenario, TimeSeries, builtin, load_scenario, scenario_file, simulate,
    timeseries_columns,
};
use muav::spatial::euler_zyx;
use muav::task::{ActionMode, TaskEnv, WallContactTask};
use nalgebra::Vector3;
use num_dual::Dual64;
use std::sync::Arc;

fn run(sc: &Scenario) -> (RunResult, TimeSeries) {
    let mut ts = TimeSeries::new(timeseries_columns(&sc.closed_loop(None).unwrap()));
    let r = simulate(sc, None, Some(&mut ts)).unwrap();
    (r, ts)
}

fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

/// A rotated box for the checks: centre (1, 0, 0), half extents (0.1, 0.2, 0.3).
fn rotated_box() -> (Cuboid, nalgebra::Matrix3<f64>) {
    let rot = [0.3, -0.2, 0.5];
    let b = Cuboid::new([1.0, 0.0, 0.0], [0.1, 0.2, 0.3], Some(rot)).unwrap();
    (b, euler_zyx(rot[0], rot[1], rot[2]))
}

fn assert_close(a: Vector3<f64>, b: Vector3<f64>, tol: f64, what: &str) {
    assert!((a - b).norm() < tol, "{what}: {a:?} vs {b:?}");
}

/// Points placed at a known distance along a known normal from a known closest point.
#[test]
fn distances_and_normals_match_the_closest_points() {
    let u = v([1.0, -2.0, 0.5]).normalize();
    let s = Sphere::new([1.0, 2.0, 3.0], 0.5).unwrap();
    for (r, d) in [(0.8, 0.3), (0.2, -0.3)] {
        let p = v([1.0, 2.0, 3.0]) + u * r;
        assert!((s.distance(&p) - d).abs() < 1e-15);
        assert_close(s.normal(&p), u, 1e-15, "sphere normal");
    }
    // cylinder: axis (1, 1, 0)/√2 through (0, 1, 0); w ⟂ axis
    let axis = v([1.0, 1.0, 0.0]).normalize();
    let c = Cylinder::new([0.0, 1.0, 0.0], [2.0, 2.0, 0.0], 0.2).unwrap();
    let w = v([1.0, -1.0, 1.0]).normalize();
    for (r, d) in [(0.5, 0.3), (0.05, -0.15)] {
        let p = v([0.0, 1.0, 0.0]) + axis * 3.0 + w * r;
        assert!((c.distance(&p) - d).abs() < 1e-14, "{}", c.distance(&p));
        assert_close(c.normal(&p), w, 1e-12, "cylinder normal");
    }
    // box: in front of the +x face, off a corner, and inside nearest the +y face
    let (b, rot) = rotated_box();
    let at = |q: [f64; 3]| v([1.0, 0.0, 0.0]) + rot * v(q);
    let cases = [
        ([0.15, 0.05, -0.1], 0.05, [1.0, 0.0, 0.0]),
        (
            [0.13, 0.24, 0.42],
            (0.03f64.powi(2) + 0.04f64.powi(2) + 0.12f64.powi(2)).sqrt(),
            [0.0, 0.0, 1.0],
        ),
        ([0.02, 0.15, -0.1], -0.05, [0.0, 1.0, 0.0]),
    ];
    for (q, d, n) in cases {
        let p = at(q);
        assert!(
            (b.distance(&p) - d).abs() < 1e-14,
            "box {q:?}: {}",
            b.distance(&p)
        );
        assert_close(b.normal(&p), rot * v(n), 1e-14, "box normal");
    }
    let pl = Plane::new([0.0, 0.0, 1.0], [0.0, 0.0, 2.0]).unwrap();
    assert_eq!(pl.distance(&v([3.0, -1.0, 1.25])), 0.25);
    assert_eq!(pl.normal(&v([3.0, -1.0, 1.25])), v([0.0, 0.0, 1.0]));
}

/// The distance's gradient by forward-mode automatic differentiation.
fn ad_gradient(g: &impl Geometry, p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::from_fn(|k, _| {
        let q = Vector3::from_fn(|i, _| Dual64::new(p[i], if i == k { 1.0 } else { 0.0 }));
        g.distance(&q).eps
    })
}

/// The distance's gradient by central differences.
fn fd_gradient(g: &impl Geometry, p: &Vector3<f64>) -> Vector3<f64> {
    let h = 1e-6;
    Vector3::from_fn(|k, _| {
        let mut a = *p;
        let mut b = *p;
        a[k] += h;
        b[k] -= h;
        (g.distance(&a) - g.distance(&b)) / (2.0 * h)
    })
}

fn check_gradient(g: &impl Geometry, points: &[[f64; 3]], what: &str) {
    for p in points.iter().map(|p| v(*p)) {
        let ad = ad_gradient(g, &p);
        assert_close(
            ad,
            fd_gradient(g, &p),
            1e-8,
            &format!("{what} AD vs FD at {p:?}"),
        );
        assert_close(
            g.normal(&p),
            ad,
            1e-12,
            &format!("{what} normal vs gradient"),
        );
    }
}

/// The normal is the gradient of the signed distance (away from a box's edges, where the
/// nearest face's normal is not), by AD and by central differences.
#[test]
fn normals_are_the_gradients_of_the_distance() {
    let pts = [[1.3, 2.2, 2.6], [0.9, 1.8, 3.1], [2.0, 0.0, 0.0]];
    check_gradient(&Sphere::new([1.0, 2.0, 3.0], 0.5).unwrap(), &pts, "sphere");
    let c = Cylinder::new([0.0, 1.0, 0.0], [1.0, 1.0, 0.3], 0.2).unwrap();
    check_gradient(&c, &pts, "cylinder");
    check_gradient(
        &Plane::new([0.1, 0.0, 1.0], [1.0, -1.0, 2.0]).unwrap(),
        &pts,
        "plane",
    );
    let (b, rot) = rotated_box();
    let box_pts: Vec<[f64; 3]> = [[0.15, 0.05, -0.1], [0.02, 0.15, -0.1], [-0.03, 0.0, -0.35]]
        .iter()
        .map(|q| {
            let p = v([1.0, 0.0, 0.0]) + rot * v(*q);
            [p[0], p[1], p[2]]
        })
        .collect();
    check_gradient(&b, &box_pts, "box");
}

/// arm3-slide with its wall given as a plane surface instead: every time-series column and
/// the contact events are bitwise the same.
#[test]
fn a_plane_surface_gives_the_walls_result_bit_for_bit() {
    let sc = builtin("arm3-slide").unwrap();
    let mut plane = sc.clone();
    plane.system.environment.surfaces = vec![Surface::of_wall(&sc.system.wall.unwrap())];
    plane.system.wall = None;
    let (a, ta) = run(&sc);
    let (b, tb) = run(&plane);
    assert_eq!(ta.columns, tb.columns);
    let same = ta
        .data
        .iter()
        .zip(&tb.data)
        .all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same && ta.data.len() == tb.data.len());
    assert_eq!(a.summary.contact_events_s, b.summary.contact_events_s);
    assert!(!a.summary.contact_events_s.is_empty());
}

/// A sweep over `wall_stiffness` changes a surface's stiffness and keeps its friction.
#[test]
fn stiffness_sweep_keeps_a_surfaces_friction() {
    let mut sc = builtin("pipe-slide").unwrap();
    apply_parameter(&mut sc, "wall_stiffness", 300.0).unwrap();
    let law = *sc.system.environment.surfaces[0].law();
    assert_eq!((law.stiffness(), law.friction()), (300.0, 0.3));
}

/// `pipe-slide`, one run: the normal force within 1 % of F_d at rest, RMS ≤ 5 mN during the
/// 60° slide, and the measured contact force (rebuilt from the sampled state) within the
/// friction angle atan μ of the pipe's normal at the contact point, which turns by 60°.
#[test]
fn pipe_slide_holds_the_force_along_the_pipes_normal() {
    let sc = builtin("pipe-slide").unwrap();
    let Shape::Cylinder(pipe) = sc.system.environment.surfaces[0].shape().clone() else {
        panic!("pipe-slide has a cylinder");
    };
    let (_, ts) = run(&sc);
    let (t, f) = (ts.column("t").unwrap(), ts.column("contact_force").unwrap());
    let window = |a: f64, b: f64| t.iter().zip(&f).filter(move |(t, _)| (a..b).contains(*t));
    let rest = window(5.0, 6.0)
        .map(|(_, f)| (f - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(rest < 0.01, "at rest |f − F_d| = {rest} N");
    let e2: Vec<f64> = window(6.0, 8.0).map(|(_, f)| (f - 1.0).powi(2)).collect();
    let rms = (e2.iter().sum::<f64>() / e2.len() as f64).sqrt();
    assert!(rms <= 5e-3, "slide RMS {rms} N");
    let sys = sc.closed_loop(None).unwrap();
    let plant = sys.plant();
    let n = plant.n_model_state();
    let mut ws = PlantWorkspace::new(plant);
    let width = ts.columns.len();
    let mut last_normal = Vector3::zeros();
    for k in (5000..ts.len()).step_by(100) {
        let x = &ts.data[k * width + 1..k * width + 1 + n];
        let obs = plant.observe(x, &mut ws).unwrap();
        let tip = obs.kin.tip;
        let radial = {
            let w = tip - v(pipe.point());
            w - v(pipe.axis()) * w.dot(&v(pipe.axis()))
        };
        let normal = radial.normalize();
        let force = obs.contact.force;
        let angle = (force.dot(&normal) / force.norm()).acos();
        assert!(angle <= 0.3f64.atan() + 1e-9, "t = {}: {angle} rad", t[k]);
        assert!((force.dot(&normal) - obs.contact.f).abs() < 1e-12);
        last_normal = normal;
    }
    let turned = last_normal.dot(&v([-1.0, 0.0, 0.0])).acos();
    assert!(
        (turned - std::f64::consts::FRAC_PI_3).abs() < 0.02,
        "turned {turned} rad"
    );
}

/// The paper's vehicle flies toward a plane checked against the vehicle: the rotor reaching
/// farthest along +x touches it first, at the time its disc's leading point crosses the
/// plane (from the sampled states and the rotor geometry), as the summary and the warning say.
#[test]
fn a_rotor_disc_meeting_a_plane_is_a_collision_at_the_geometric_time() {
    let mut sc = builtin("lyapunov-hold").unwrap();
    sc.t_end = 3.0;
    sc.system.references.position[0] = Signal::QuinticRamp {
        from: 1.0,
        to: 1.2,
        start: 0.0,
        duration: 2.0,
    };
    let x_plane = 1.4;
    let plane = Plane::new([x_plane, 0.0, 0.0], [-1.0, 0.0, 0.0]).unwrap();
    let law = ContactLaw::new(100.0).unwrap();
    sc.system.environment.surfaces = vec![Surface::new(Shape::Plane(plane), law).unwrap()];
    let (r, ts) = run(&sc);
    let hits = &r.summary.collisions;
    let rotors = sc.system.rotors.rotors();
    let front = (0..rotors.len())
        .max_by(|&a, &b| rotors[a].position[0].total_cmp(&rotors[b].position[0]))
        .unwrap();
    assert_eq!(hits[0].part, format!("rotor {}", front + 1), "{hits:?}");
    // the clearance of the front disc from the sampled states
    let radius = sc.system.environment.vehicle.rotor_radius;
    let width = ts.columns.len();
    let clearance = |k: usize| {
        let row = &ts.data[k * width..(k + 1) * width];
        let rot = euler_zyx(row[1], row[2], row[3]);
        let hub = v([row[4], row[5], row[6]]) + rot * v(rotors[front].position);
        let axis = rot * v(rotors[front].axis);
        x_plane - hub[0] - radius * (1.0 - axis[0] * axis[0]).sqrt()
    };
    let k = (1..ts.len()).find(|&k| clearance(k) < 0.0).unwrap();
    let (c0, c1) = (clearance(k - 1), clearance(k));
    let t = ts.column("t").unwrap();
    let t_geometry = t[k - 1] + (t[k] - t[k - 1]) * c0 / (c0 - c1);
    assert!(
        (hits[0].t - t_geometry).abs() < 1e-5,
        "{} vs {t_geometry}",
        hits[0].t
    );
    let warning = r.summary.collision_warning().unwrap();
    assert!(warning.contains(&hits[0].part) && !warning.contains('\n'));
}

/// An environment whose rotors reach into a plane checked against the vehicle terminates at
/// its first step and names the rotor; without that plane it does not.
#[test]
fn an_environment_terminates_on_a_collision() {
    let step = |with_plane: bool| {
        let mut sc = builtin("force-tracking").unwrap();
        if with_plane {
            let w = sc.system.wall.unwrap();
            let s = Surface::of_wall(&w).with_tip_only(false);
            sc.system.environment.surfaces = vec![s];
        }
        let config = WallContactTask::default_config(&sc, ActionMode::Setpoint).unwrap();
        let task = Arc::new(WallContactTask::new(&sc, config).unwrap());
        let mut env = TaskEnv::new(task, 1).unwrap();
        let a = vec![0.0; env.task().action_dim()];
        env.step(&a).unwrap()
    };
    let hit = step(true);
    assert!(hit.terminated, "{hit:?}");
    assert!(
        hit.collision
            .as_deref()
            .is_some_and(|p| p.starts_with("rotor "))
    );
    let free = step(false);
    assert!(!free.terminated && free.collision.is_none());
}

/// A second contact frame at the tip doubles the tip's contact: with `contact.points =
/// ["tip", "tip2"]` (tip2 at the tip) on a frictionless wall of k_e, the plant's derivative
/// equals that of the tip alone on a wall of 2 k_e.
#[test]
fn a_second_contact_point_adds_its_force_at_its_frame() {
    let mut sc = builtin("arm2-force").unwrap();
    let tip = sc.system.model.frame_index("tip").unwrap();
    let mut tip2 = sc.system.model.frames[tip].clone();
    tip2.name = "tip2".into();
    sc.system.model.frames.push(tip2);
    let mut doubled = sc.clone();
    doubled.system.wall = Some(sc.system.wall.unwrap().with_stiffness(200.0).unwrap());
    sc.system.environment.contact_points = vec!["tip".into(), "tip2".into()];
    let derivative = |sc: &Scenario| {
        let sys = sc.closed_loop(None).unwrap();
        let plant = sys.plant();
        let mut ws = PlantWorkspace::new(plant);
        let mut x = sc.initial_plant_state();
        x[6] = 0.3;
        let tip_x = plant.observe(&x, &mut ws).unwrap().kin.tip[0];
        x[3] += 1.14 - tip_x + 0.01;
        let u = plant.hover_controls().unwrap();
        let mut dx = vec![0.0; x.len()];
        let obs = plant.rhs(0.0, &x, &u, &mut dx, &mut ws).unwrap();
        (dx, obs.contact.f)
    };
    let (a, f_a) = derivative(&sc);
    let (b, f_b) = derivative(&doubled);
    assert!(
        (f_a - 1.0).abs() < 1e-9 && (f_b - 2.0).abs() < 1e-9,
        "{f_a} {f_b}"
    );
    for (k, (a, b)) in a.iter().zip(&b).enumerate() {
        assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{k}: {a} vs {b}");
    }
    assert!(a[9..].iter().any(|v| v.abs() > 1e-3));
}

/// A scenario with surfaces of every kind and a further contact point, written out, loads
/// back to the same scenario; a bad entry is refused naming its field.
#[test]
fn surfaces_round_trip_through_the_scenario_file() {
    let mut sc = builtin("pipe-slide").unwrap();
    let law = ContactLaw::new(50.0).unwrap().with_damping(0.5).unwrap();
    let shapes = [
        Shape::Plane(Plane::new([0.0, 0.0, 0.2], [0.0, 0.3, 1.0]).unwrap()),
        Shape::Sphere(Sphere::new([2.0, 1.0, 1.0], 0.3).unwrap()),
        Shape::Box(Cuboid::new([0.0, 3.0, 1.0], [0.1, 0.2, 0.3], Some([0.1, 0.2, 0.3])).unwrap()),
    ];
    for s in shapes {
        sc.system
            .environment
            .surfaces
            .push(Surface::new(s, law).unwrap());
    }
    sc.system.environment.contact_points = vec!["tip".into()];
    sc.system.environment.vehicle.rotor_radius = 0.12;
    let path = std::path::Path::new("surfaces.toml");
    let text = scenario_file(&sc);
    let (back, _) = load_scenario(&text, path).unwrap();
    assert_eq!(back, sc);
    let bad = text.replacen("radius = 0.1,", "radius = -0.1,", 1);
    let e = load_scenario(&bad, path).unwrap_err().to_string();
    assert!(e.contains("surfaces[0].radius"), "{e}");
}

/// On a curved surface the contact normal moves with the tip, and the impedance and force
/// laws act along it: `pipe-slide`'s closed loop, held on the pipe (t = 4 s) and sliding
/// around it (t = 7 s), has a dual-number Jacobian equal to central differences, the
/// normal's derivative included (1.2e-6 at t = 4 s; 0.32 with the normal held constant).
#[test]
fn the_pipe_contacts_jacobian_carries_the_normals_derivative() {
    use muav::lyapunov::{AdSystem, jacobian_discrepancy};
    for t in [4.0, 7.0] {
        let mut sc = builtin("pipe-slide").unwrap();
        sc.t_end = t;
        let x = simulate(&sc, None, None).unwrap().final_state;
        let sys = sc.closed_loop(None).unwrap();
        let mut ws = muav::closed_loop::ClosedLoopWorkspace::<f64>::new(&sys);
        let mut f = vec![0.0; x.len()];
        sys.rhs(t, &x, &mut f, &mut ws).unwrap();
        assert!(ws.signals.contact_force > 0.5, "t = {t}: not in contact");
        let mut ad = AdSystem::new(sys);
        let d = jacobian_discrepancy(&mut ad, t, &x).unwrap();
        assert!(d < 1e-5, "t = {t}: discrepancy {d}");
    }
}
