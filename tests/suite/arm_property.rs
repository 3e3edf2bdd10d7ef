//! A property of force tracking over generated arms and surfaces: arms of 4 to 7 revolute
//! and prismatic joints with tilted axes, random mount offsets and limits, pushing planes of
//! random orientation with μ ∈ [0, 0.5]. Every case either settles at F_d within 1 % with a
//! stable settled contact (max Re λ < 0), or ends with a warning that names why, its cause
//! still holding at the run's end.

use crate::arm_robust::{Seg, chain_urdf, model_of};
use crate::friction_contact::{contact_case, tip_offset};
use muav::analysis::linearize;
use muav::cancel::Cancel;
use muav::closed_loop::ClosedLoopWorkspace;
use muav::lyapunov::AdSystem;
use muav::model::Model;
use muav::scenario::{LimitReached, RunResult, Scenario, simulate_diagnosed};

/// The splitmix64 generator: a reproducible stream of uniform numbers from one seed.
struct SplitMix(u64);

impl SplitMix {
    /// The next 64 random bits.
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A number uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    /// Whether an event of probability `p` happens.
    fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }

    /// A unit vector uniform on the sphere.
    fn unit(&mut self) -> [f64; 3] {
        let z = self.uniform(-1.0, 1.0);
        let a = self.uniform(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        [r * a.cos(), r * a.sin(), z]
    }
}

/// One generated joint: URDF type, axis, rod length, its `<limit>` attributes and the range
/// its target posture is drawn from.
struct JointSpec {
    kind: &'static str,
    axis: String,
    length: f64,
    limit: String,
    range: (f64, f64),
}

/// A generated case: the arm, its mount offset, the surface and the tip target.
struct Case {
    seed: u64,
    joints: Vec<JointSpec>,
    mount: [f64; 3],
    normal: [f64; 3],
    tip: [f64; 3],
    mu: f64,
}

/// A base axis tilted by a random perturbation of up to 0.3 per component, normalised.
fn tilted(rng: &mut SplitMix, base: [f64; 3]) -> String {
    let v: Vec<f64> = base.iter().map(|b| b + rng.uniform(-0.3, 0.3)).collect();
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    format!("{:.4} {:.4} {:.4}", v[0] / n, v[1] / n, v[2] / n)
}

/// A random joint carrying a rod of `length`: a revolute joint (pitch, yaw or roll) or,
/// one time in four, a prismatic one (along the rod or across it), each axis tilted; a
/// prismatic joint always has a range, a revolute one half the time; some have speed or
/// effort limits.
fn joint(rng: &mut SplitMix, length: f64) -> JointSpec {
    let prismatic = rng.chance(0.25);
    let (kind, base) = if prismatic {
        let b = if rng.chance(0.5) {
            [0.0, 0.0, -1.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        ("prismatic", b)
    } else {
        let b = match rng.uniform(0.0, 4.0) as usize {
            0 | 1 => [0.0, -1.0, 0.0],
            2 => [0.0, 0.0, 1.0],
            _ => [1.0, 0.0, 0.0],
        };
        ("revolute", b)
    };
    let axis = tilted(rng, base);
    let mut limit = String::new();
    let range = if prismatic {
        let (lo, hi) = (-rng.uniform(0.0, 0.02), rng.uniform(0.02, 0.05));
        limit += &format!("lower=\"{lo:.4}\" upper=\"{hi:.4}\" ");
        (0.8 * lo, 0.8 * hi)
    } else if rng.chance(0.5) {
        let (lo, hi) = (-rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5));
        limit += &format!("lower=\"{lo:.4}\" upper=\"{hi:.4}\" ");
        (lo.max(-0.7), hi.min(0.7))
    } else {
        (-0.7, 0.7)
    };
    if rng.chance(0.3) {
        let v = if prismatic { 0.3 } else { 3.0 } * rng.uniform(1.0, 2.0);
        limit += &format!("velocity=\"{v:.3}\" ");
    }
    if rng.chance(0.15) {
        limit += &format!("effort=\"{:.3}\" ", rng.uniform(2.0, 5.0));
    }
    JointSpec {
        kind,
        axis,
        length,
        limit: limit.trim_end().to_string(),
        range,
    }
}

impl Case {
    /// The arm's URDF: the chain of the joints, its first joint at the mount offset.
    fn urdf(&self) -> String {
        let segs: Vec<Seg> = self
            .joints
            .iter()
            .map(|j| Seg {
                kind: j.kind,
                axis: &j.axis,
                length: j.length,
                limit: &j.limit,
            })
            .collect();
        let m = self.mount;
        chain_urdf(&segs).replacen(
            "<origin xyz=\"0 0 -0\"/>",
            &format!("<origin xyz=\"{:.4} {:.4} {:.4}\"/>", m[0], m[1], m[2]),
            1,
        )
    }

    /// The surface's kind by its outward normal: a wall, a ceiling, a floor or a slope.
    fn surface_kind(&self) -> &'static str {
        match self.normal[2] {
            z if z.abs() < 0.3 => "wall",
            z if z < -0.8 => "ceiling",
            z if z > 0.8 => "floor",
            _ => "slope",
        }
    }

    /// The case's parameters on one line.
    fn describe(&self) -> String {
        let joints: Vec<String> = self
            .joints
            .iter()
            .map(|j| format!("{}[{}|{:.3}|{}]", j.kind, j.axis, j.length, j.limit))
            .collect();
        let n = self.normal;
        format!(
            "seed {} {} joints {}, mount {:?}, {} normal ({:.3}, {:.3}, {:.3}), tip {:?}, μ = {:.3}",
            self.seed,
            self.joints.len(),
            joints.join(" "),
            self.mount,
            self.surface_kind(),
            n[0],
            n[1],
            n[2],
            self.tip,
            self.mu
        )
    }
}

/// The case of `seed`: 4 to 7 joints sharing a reach of 0.22 to 0.34 m, a mount offset up
/// to 3 cm, a tip target the arm reaches at a posture drawn within its ranges, and a plane
/// 1 cm short of it whose outward normal faces the hanging tip and the vehicle.
fn generate(seed: u64) -> (Case, Model) {
    let mut rng = SplitMix(seed);
    let n = 4 + (rng.next_u64() % 4) as usize;
    let reach = rng.uniform(0.22, 0.34);
    let w: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 1.5)).collect();
    let total: f64 = w.iter().sum();
    let joints: Vec<JointSpec> = w
        .iter()
        .map(|w| joint(&mut rng, reach * w / total))
        .collect();
    let mount = [
        rng.uniform(-0.03, 0.03),
        rng.uniform(-0.03, 0.03),
        rng.uniform(-0.02, 0.0),
    ];
    let mut case = Case {
        seed,
        joints,
        mount,
        normal: [0.0; 3],
        tip: [0.0; 3],
        mu: rng.uniform(0.0, 0.5),
    };
    let model = model_of(&case.urdf());
    let start = tip_offset(&model, &vec![0.0; n]);
    for _ in 0..1000 {
        let q: Vec<f64> = case
            .joints
            .iter()
            .map(|j| rng.uniform(j.range.0, j.range.1))
            .collect();
        let tip = tip_offset(&model, &q);
        let normal = rng.unit();
        let dot = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| a[k] * b[k]).sum::<f64>();
        let away = [0, 1, 2].map(|k| start[k] - tip[k]);
        // the hanging tip 2 cm clear of the plane, the vehicle's centre 6 cm
        if dot(away, normal) > 0.03 && -dot(tip, normal) > 0.07 {
            (case.normal, case.tip) = (normal, tip);
            return (case, model);
        }
    }
    panic!("seed {seed}: no surface found");
}

/// A state of the run's end by its name.
fn state(r: &RunResult, name: &str) -> f64 {
    let i = r.state_names.iter().position(|s| s == name);
    r.final_state[i.unwrap_or_else(|| panic!("no state {name}"))]
}

/// Whether the joint limit `hit` the summary names still holds at the run's end: the joint
/// or its reference within 1 mrad (1 mm) of that end of its range, its speed or reference
/// rate within 1 % of the velocity limit, or its commanded torque within 1 % of the effort.
fn limit_holds(sc: &Scenario, r: &RunResult, end: &End, hit: &LimitReached) -> bool {
    let (k, link) = sc
        .system
        .model
        .links
        .iter()
        .enumerate()
        .find(|(_, l)| l.joint.name == hit.joint)
        .expect("a joint of the model");
    let l = &link.joint.limits;
    let name = &hit.joint;
    let q = [
        state(r, &format!("q_{name}")),
        state(r, &format!("q_d_{name}")),
    ];
    let rate = [state(r, &format!("qdot_{name}")), end.reference_rates[k]];
    let near = |bound: Option<f64>| bound.is_some_and(|b| q.iter().any(|v| (v - b).abs() < 1e-3));
    match hit.limit.as_str() {
        "lower" => near(l.lower),
        "upper" => near(l.upper),
        "velocity" => l
            .velocity
            .is_some_and(|v| rate.iter().any(|w| w.abs() >= 0.99 * v)),
        _ => l
            .effort
            .is_some_and(|e| end.joint_torque[k].abs() >= 0.99 * e),
    }
}

/// The closed loop's signals at the run's end: whether a rotor is at a thrust bound, the
/// commanded joint torques and the joint references' rates.
struct End {
    saturated: bool,
    joint_torque: Vec<f64>,
    reference_rates: Vec<f64>,
}

impl End {
    /// The signals of `sc`'s closed loop at the final state of `r`.
    fn of(sc: &Scenario, r: &RunResult) -> Self {
        let sys = sc.closed_loop(None).unwrap();
        let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
        let mut dx = vec![0.0; sys.dim()];
        sys.rhs(r.summary.t_end, &r.final_state, &mut dx, &mut ws)
            .unwrap();
        let o = sys.layout().joint_references.expect("CLIK references");
        Self {
            saturated: ws.signals.saturated,
            joint_torque: ws.signals.joint_torque.clone(),
            reference_rates: dx[o..o + sc.system.model.n_joints()].to_vec(),
        }
    }
}

/// The causes the summary names for a force that does not settle that still hold at the
/// run's end: the contact never established or lost at the end, an infeasible static
/// balance, a rotor saturation with a rotor at a thrust bound at the end, a joint limit
/// reached and still held, the target out of reach at the end.
fn causes_at_end(sc: &Scenario, r: &RunResult) -> Vec<String> {
    let s = &r.summary;
    let end = End::of(sc, r);
    let mut causes = Vec::new();
    for word in ["contact never established", "contact lost", "infeasible"] {
        if s.warnings.iter().any(|w| w.contains(word)) {
            causes.push(word.to_string());
        }
    }
    if !s.saturation_onsets.is_empty() && end.saturated {
        causes.push("rotor saturation".into());
    }
    for hit in &s.limits_reached {
        if limit_holds(sc, r, &end, hit) {
            causes.push(format!("joint limit: {} {}", hit.joint, hit.limit));
        }
    }
    if s.tip_target_reachable == Some(false) {
        causes.push("target out of reach".into());
    }
    causes
}

/// How a case ended: settled at F_d with a stable contact, or the causes its summary names
/// that still hold at the end (for a run that left its flight envelope, the divergence's
/// likely cause; empty: neither, a failure), with a description of the end.
fn outcome(sc: &Scenario) -> (bool, Vec<String>, String) {
    let r = match simulate_diagnosed(sc, None, None, &Cancel::new()) {
        Ok(r) => r,
        Err(stopped) => {
            let e = stopped.error.to_string();
            let diverged = stopped.summary.and_then(|s| s.diverged);
            let causes = diverged
                .and_then(|d| d.likely_cause)
                .map(|c| format!("diverged: {c}"));
            return (false, causes.into_iter().collect(), format!("stopped: {e}"));
        }
    };
    let f = r.summary.contact_force_final;
    let f_d = 1.0;
    let s = &r.summary;
    let mut end = format!(
        "f = {f:.4} N, {} steps ({} rejected)",
        s.steps_accepted, s.steps_rejected
    );
    if (f - f_d).abs() < 0.01 * f_d {
        let sys = sc.closed_loop(None).unwrap();
        let lin = linearize(&mut AdSystem::new(sys), r.summary.t_end, &r.final_state).unwrap();
        let l = lin.eigenvalues[0];
        end += &format!(", max Re λ = {:+.4} (±{:.3}i)", l[0], l[1].abs());
        if l[0] < 0.0 {
            return (true, Vec::new(), end);
        }
    }
    (false, causes_at_end(sc, &r), end)
}

/// The seeds of the check: 1 to 14 (`PROPERTY_SEEDS=1,4` runs those alone).
const SEEDS: [u64; 14] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14];

/// Fourteen generated cases, 10 s each: each settles at F_d = 1 N within 1 % with every
/// eigenvalue of the settled contact in the left half-plane, or its summary names a cause
/// that still holds at the run's end (`PROPERTY_CONFIGS=DIR` writes each case's scenario
/// file there, to rerun it).
#[test]
fn generated_arms_settle_or_say_why() {
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut failures = Vec::new();
    let seeds: Vec<u64> = match std::env::var("PROPERTY_SEEDS") {
        Ok(list) => list.split(',').map(|s| s.trim().parse().unwrap()).collect(),
        Err(_) => SEEDS.to_vec(),
    };
    for seed in seeds {
        let started = std::time::Instant::now();
        let (case, model) = generate(seed);
        let q0 = vec![0.0; case.joints.len()];
        let mut sc = contact_case(model, q0, case.normal, case.tip, case.mu, 1.0, 10.0);
        sc.initial.attitude[2] = 0.01;
        if let Ok(dir) = std::env::var("PROPERTY_CONFIGS") {
            let file = format!("{dir}/seed-{seed}.toml");
            std::fs::write(file, muav::scenario::scenario_file(&sc)).unwrap();
        }
        let (settled, causes, end) = outcome(&sc);
        let label = match (settled, causes.first()) {
            (true, _) => "settled".to_string(),
            (false, Some(c)) => format!("warned: {}", c.split(':').next().unwrap_or(c)),
            (false, None) => "neither".to_string(),
        };
        let wall = started.elapsed().as_secs_f64();
        eprintln!(
            "{label:28} {end}; causes {causes:?}; {wall:.1} s; {}",
            case.describe()
        );
        *counts.entry(label.clone()).or_default() += 1;
        if label == "neither" {
            failures.push(format!("{end}: {}", case.describe()));
        }
    }
    eprintln!("outcomes: {counts:?}");
    assert!(
        failures.is_empty(),
        "settled at F_d nor warned of a cause still holding at the end:\n{}",
        failures.join("\n")
    );
}
