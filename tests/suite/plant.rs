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

/// The plant's `rhs_jacobian` (closed form out of contact) equals the dual parts of `Plant::rhs` on
/// dual numbers, one direction of `(x, u)` at a time: the paper's quadrotor with random
/// trees, and a tilted-rotor hexarotor, at random states and commands with a thrust and a
/// joint torque clamped from outside their bounds.
#[test]
fn plant_rhs_jacobian_equals_dual_numbers() {
    use crate::common::{Rng, random_state, random_tree};
    use muav::dynamics::ControlledDynamics;
    use muav::plant::Plant;
    use muav::vehicle::RotorSet;
    use num_dual::Dual64;
    let mut rng = Rng(23);
    let hexa = RotorSet::hexa_tilted(0.3, 0.5, 1e-5, 2e-7, 900.0).unwrap();
    let mut plants = vec![];
    for (n, rotors) in [(1, RotorSet::paper_default()), (3, hexa.clone()), (5, hexa)] {
        let mut model = random_tree(&mut rng, n);
        model.links[0].joint.limits.effort = Some(0.5);
        plants.push(Plant::new(model, rotors, None).unwrap());
    }
    for plant in &plants {
        let (nx, nu) = (plant.n_state(), plant.n_controls());
        let mut ws = PlantWorkspace::<f64>::new(plant);
        let mut wsd = PlantWorkspace::<Dual64>::new(plant);
        let (mut fx, mut fu) = (vec![0.0; nx * nx], vec![0.0; nx * nu]);
        let mut xdot = vec![0.0; nx];
        let f_max = plant.rotors().f_max();
        for trial in 0..4 {
            let x = random_state(&mut rng, plant.model());
            let mut u: Vec<f64> = (0..nu).map(|_| rng.range(0.1, 0.9) * f_max).collect();
            let nr = plant.rotors().len();
            for t in &mut u[nr..] {
                *t = rng.range(-0.4, 0.4);
            }
            if trial == 1 {
                u[0] = 1.5 * f_max;
                u[nr] = -0.8;
            }
            let analytic = plant
                .rhs_jacobian(0.0, &x, &u, &mut xdot, &mut fx, &mut fu, &mut ws)
                .unwrap();
            assert!(analytic);
            let mut dxd = vec![Dual64::from_re(0.0); nx];
            for j in 0..nx + nu {
                let mut z: Vec<Dual64> = x.iter().chain(&u).map(|&v| Dual64::from_re(v)).collect();
                z[j] = z[j].derivative();
                plant
                    .rhs(0.0, &z[..nx], &z[nx..], &mut dxd, &mut wsd)
                    .unwrap();
                let col = if j < nx {
                    &fx[j * nx..(j + 1) * nx]
                } else {
                    &fu[(j - nx) * nx..(j - nx + 1) * nx]
                };
                for (r, (d, &c)) in dxd.iter().zip(col).enumerate() {
                    assert!(
                        (d.eps - c).abs() < 1e-10 * (1.0 + c.abs()),
                        "∂f_{r}/∂z_{j} = {c}, dual numbers {}",
                        d.eps
                    );
                    assert!((d.re - xdot[r]).abs() < 1e-12 * (1.0 + d.re.abs()));
                }
            }
        }
    }
}
