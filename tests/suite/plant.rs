//! The plant right-hand side: the same physics for the closed loop and for an actuator vector,
//! its static equilibria, and the analyses built on it (plant spectrum, sweeps).

use muav::analysis::Target;
use muav::analysis::sweep::apply_parameter;
use muav::closed_loop::ClosedLoopWorkspace;
use muav::control::{GainRule, JointGains, Pid};
use muav::plant::PlantWorkspace;
use muav::scenario::builtin;

/// The closed loop's plant part equals `Plant::rhs` fed with the thrusts and joint torques the
/// controller commanded, at a state in contact with friction (sliding) on the tilted wall.
#[test]
fn closed_loop_plant_part_is_the_plant_rhs() {
    let sc = builtin("arm3-slide").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let mut plant_x = sc.initial_plant_state();
    plant_x[6..9].copy_from_slice(sys.posture());
    plant_x[1] = 0.04;
    plant_x[9 + 3] = 0.02;
    plant_x[9 + 4] = -0.05;
    let x = sys.initial_state(&plant_x);
    let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
    let mut dx = vec![0.0; sys.dim()];
    sys.rhs(0.5, &x, &mut dx, &mut ws).unwrap();
    let s = &ws.signals;
    assert!(s.contact_force > 0.0 && s.friction_force > 0.0);
    let plant = sys.plant();
    let mut u: Vec<f64> = s.rotor_forces[..plant.rotors().len()].to_vec();
    u.extend(&s.joint_torque);
    let mut pws = PlantWorkspace::new(plant);
    let mut dp = vec![0.0; plant.n_state()];
    let obs = plant.rhs(0.5, &plant_x, &u, &mut dp, &mut pws).unwrap();
    assert_eq!(obs.contact.f, s.contact_force);
    for (k, (a, b)) in dp.iter().zip(&dx).enumerate() {
        assert!((a - b).abs() < 1e-11 * (1.0 + b.abs()), "{k}: {a} vs {b}");
    }
}

/// At level hover with the arm hanging straight down, the hover thrusts and zero joint
/// torques hold the vehicle: every acceleration vanishes (the arm's centre of mass lies
/// under the rotors' thrust line).
#[test]
fn hover_thrusts_hold_the_hanging_arm() {
    let sc = builtin("lyapunov-hold").unwrap();
    let plant = sc.closed_loop(None).unwrap().plant().clone();
    let u = plant.hover_controls().unwrap();
    let total: f64 = u[..plant.rotors().len()].iter().sum();
    let m = plant.model();
    assert!((total - m.total_mass() * m.gravity).abs() < 1e-12);
    let x = sc.initial_plant_state();
    let mut ws = PlantWorkspace::new(&plant);
    let mut dx = vec![1.0; plant.n_state()];
    plant.rhs(0.0, &x, &u, &mut dx, &mut ws).unwrap();
    for (k, d) in dx.iter().enumerate() {
        assert!(d.abs() < 1e-12, "{k}: {d}");
    }
    // the bounds hold the thrusts within [0, k_T w_max²]
    let (lo, hi) = plant.control_bounds();
    for i in 0..plant.rotors().len() {
        assert!(lo[i] <= u[i] && u[i] <= hi[i]);
    }
}

/// Thrusts beyond the rotors' bounds act as the bound: the plant saturates its actuators.
#[test]
fn thrusts_saturate_at_their_bounds() {
    let sc = builtin("lyapunov-hold").unwrap();
    let plant = sc.closed_loop(None).unwrap().plant().clone();
    let (_, hi) = plant.control_bounds();
    let x = sc.initial_plant_state();
    let mut ws = PlantWorkspace::new(&plant);
    let rhs = |u: &[f64], ws: &mut PlantWorkspace<f64>| {
        let mut dx = vec![0.0; plant.n_state()];
        plant.rhs(0.0, &x, u, &mut dx, ws).unwrap();
        dx
    };
    let n = plant.rotors().len();
    let mut over = vec![2.0 * hi[0]; n];
    over.push(0.0);
    let mut at = vec![hi[0]; n];
    at.push(0.0);
    assert_eq!(rhs(&over, &mut ws), rhs(&at, &mut ws));
    let mut below = vec![-1.0; n];
    below.push(0.0);
    let mut zero = vec![0.0; n];
    zero.push(0.0);
    assert_eq!(rhs(&below, &mut ws), rhs(&zero, &mut ws));
}

/// The plant spectrum uses the tip rule's gains, resolved, not zero gains.
#[test]
fn plant_spectrum_resolves_tip_rule_gains() {
    let spectrum = |joint: JointGains| {
        let mut sc = builtin("lyapunov-sine").unwrap();
        sc.system.gains.joint = joint;
        let target = Target::Plant(Box::new(sc));
        let mut o = target.default_options();
        o.t_end = 1.0;
        target.spectrum(&o, &mut |_| Ok(())).unwrap().exponents
    };
    let sc = builtin("lyapunov-sine").unwrap();
    let resolved = {
        let mut s = sc.clone();
        s.system.gains.joint = JointGains::TipRule(GainRule::TipRule);
        s.closed_loop(None).unwrap().joint_gains().clone()
    };
    assert!(resolved.of(0).kp > 0.0);
    let rule = spectrum(JointGains::TipRule(GainRule::TipRule));
    let given = spectrum(JointGains::Each(resolved.as_slice().to_vec()));
    let zero = spectrum(JointGains::All(Pid::new(0.0, 0.0, 0.0)));
    assert_eq!(rule, given);
    assert_ne!(rule, zero);
}

/// A sweep over the wall's stiffness keeps its damping and friction.
#[test]
fn wall_stiffness_sweep_keeps_friction_and_damping() {
    let mut sc = builtin("arm3-slide").unwrap();
    let w0 = sc.system.wall.unwrap().with_damping(2.0).unwrap();
    sc.system.wall = Some(w0);
    apply_parameter(&mut sc, "wall_stiffness", 500.0).unwrap();
    let w = sc.system.wall.unwrap();
    assert_eq!(w.stiffness(), 500.0);
    assert_eq!(w.friction(), 0.3);
    assert_eq!(w.damping(), 2.0);
    assert_eq!(w.friction_velocity(), w0.friction_velocity());
    assert_eq!((w.point(), w.normal()), (w0.point(), w0.normal()));
}
