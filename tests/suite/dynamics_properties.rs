//! Property tests on random valid models: branched rigid-body trees of one to eight joints
//! (revolute and prismatic, random axes and joint placements) on a floating base, every body
//! with a positive mass and an inertia about its centre of mass whose principal moments
//! satisfy the triangle inequality, as a real mass distribution's do. On each model:
//!
//! * the articulated-body algorithm and the CRBA mass matrix solved by Cholesky give the
//!   same acceleration;
//! * the passive system (no rotors, no generalized force) conserves its energy, kinetic plus
//!   the potential `m g z` of every body;
//! * the automatic-differentiation Jacobian of the state derivative agrees with central
//!   finite differences;
//! * the closed loop (the `lyapunov-hold` controller on that model) is finite at every state
//!   inside the flight envelope.
//!
//! The cases come from a fixed seed (the same models on every run); a failing case is also
//! kept in `proptest-regressions/` and tried first on the next run.

use crate::common::strategies::{inertia, link, rotation, tree, vec3};
use crate::dynamics_conservation::{energy, integrate};
use muav::closed_loop::{ClosedLoopWorkspace, Envelope, JointReferenceMode};
use muav::control::Signal;
use muav::dynamics::{StateJacobian, Workspace, aba, forward_dynamics_crba, state_jacobian_fd};
use muav::model::Model;
use muav::spatial::{Transform, Vec3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::f64::consts::PI;

/// `cases` cases from a fixed seed.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x6d75_6176),
        ..ProptestConfig::default()
    }
}

/// A random tree of 1..=8 links on the vehicle, each parent drawn among the earlier bodies,
/// with a `tip` frame on a random body, and gravity 0 or 9.81 m/s².
fn random_model() -> impl Strategy<Value = Model> {
    let placement = (rotation(), vec3(0.2)).prop_map(|(r, p)| Transform::from_pose(r, p));
    let body = (0.02..0.5f64, vec3(0.15), inertia(1e-3));
    tree(
        (0.5..2.0f64, Just(Vec3::zeros()), inertia(1e-2)),
        prop::collection::vec(link(placement, body), 1..=8),
        (any::<prop::sample::Index>(), vec3(0.2)).prop_map(|f| vec![f]),
        prop_oneof![Just(0.0), Just(9.81)],
    )
}

/// A model with a state of moderate angles and rates (pitch within ±1.4 rad, away from the
/// Euler-angle singularity) and a generalized force.
fn model_state_force() -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    random_model().prop_flat_map(|m| {
        let nv = m.nv();
        let state = prop::collection::vec(-1.5..1.5f64, 2 * nv).prop_map(|mut x| {
            x[1] = x[1].clamp(-1.4, 1.4);
            x
        });
        let tau = prop::collection::vec(-2.0..2.0f64, nv);
        (Just(m), state, tau)
    })
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |s, x| s.max(x.abs()))
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn random_models_are_valid_without_warnings(m in random_model()) {
        prop_assert_eq!(m.validate().map_err(|e| e.to_string()), Ok(Vec::new()));
    }

    #[test]
    fn aba_equals_crba_cholesky_solve((m, x, tau) in model_state_force()) {
        let nv = m.nv();
        let mut ws = Workspace::<f64>::new(&m);
        aba(&m, &mut ws, &x[..nv], &x[nv..], &tau).unwrap();
        let a = ws.nudot.clone();
        forward_dynamics_crba(&m, &mut ws, &x[..nv], &x[nv..], &tau).unwrap();
        let d: Vec<f64> = a.iter().zip(&ws.nudot).map(|(p, q)| p - q).collect();
        prop_assert!(max_abs(&d) <= 1e-12 * (1.0 + max_abs(&a)), "ABA {a:?} vs CRBA {:?}", ws.nudot);
    }

    #[test]
    fn ad_jacobian_matches_finite_differences((m, x, tau) in model_state_force()) {
        let n = m.n_state();
        let (mut f, mut ja, mut jf) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
        StateJacobian::<8>::new(&m).compute(&m, &x, &tau, &mut f, &mut ja).unwrap();
        state_jacobian_fd(&m, &mut Workspace::new(&m), &x, &tau, &mut jf).unwrap();
        // central differences are accurate to about ε^(2/3) of the row's scale
        for r in 0..n {
            let row = &ja[r * n..(r + 1) * n];
            let scale = 1.0 + max_abs(row);
            for c in 0..n {
                let (a, b) = (ja[r * n + c], jf[r * n + c]);
                prop_assert!((a - b).abs() <= 1e-6 * scale, "∂f{r}/∂x{c}: AD {a} vs FD {b}");
            }
        }
    }
}

proptest! {
    #![proptest_config(config(12))]

    #[test]
    fn passive_system_conserves_energy((m, x0, _) in model_state_force()) {
        let nv = m.nv();
        let mut x = x0.clone();
        let mut ws = Workspace::<f64>::new(&m);
        let e0 = energy(&m, &mut ws, &x);
        let mut energies = Vec::new();
        integrate(&m, &mut x, 1.0, 1e-11, |y| energies.push(energy(&m, &mut Workspace::new(&m), y)));
        // the scale of the energy that changes form: the kinetic energy at start and end
        let mut free = m.clone();
        free.gravity = 0.0;
        let kinetic = |y: &[f64]| energy(&free, &mut Workspace::new(&free), y);
        let scale = kinetic(&x0) + kinetic(&x);
        let drift = energies.iter().fold(0.0f64, |s, e| s.max((e - e0).abs()));
        prop_assert!(drift <= 1e-9 * scale, "energy drift {drift:e} of {scale:e} over 1 s ({nv} dof)");
    }
}

/// A random model under the `lyapunov-hold` controller (a constant reference per joint) and a
/// closed-loop state inside its flight envelope: tilt within the limit, position within the
/// limit of the reference, any yaw and joint positions, moderate rates and controller states.
fn closed_loop_state() -> impl Strategy<Value = (muav::scenario::Scenario, Vec<f64>)> {
    random_model().prop_flat_map(|m| {
        let mut sc = muav::scenario::builtin("lyapunov-hold").unwrap();
        let n = m.n_joints();
        sc.system.model = m;
        sc.system.options.joint_reference =
            JointReferenceMode::Direct(vec![Signal::constant(0.0); n]);
        sc.initial.joints = vec![0.0; n];
        let dim = sc.closed_loop(None).unwrap().dim();
        let nv = 6 + n;
        let tilt = sc.system.envelope.max_tilt;
        let reach = sc.system.envelope.max_position_error / 3f64.sqrt();
        let state = (
            [-tilt..tilt, -tilt..tilt, -PI..PI],
            [-reach..reach, -reach..reach, -reach..reach],
            prop::collection::vec(-PI..PI, n),
            prop::collection::vec(-5.0..5.0f64, nv),
            prop::collection::vec(-2.0..2.0f64, dim - 2 * nv),
        )
            .prop_map(move |(angles, offset, joints, rates, controller)| {
                let mut x = angles.to_vec();
                x.extend(offset.iter().map(|o| 1.0 + o));
                x.extend(joints);
                x.extend(rates);
                x.extend(controller);
                x
            });
        (Just(sc), state)
    })
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn closed_loop_is_finite_inside_the_flight_envelope((sc, x) in closed_loop_state()) {
        let sys = sc.closed_loop(None).unwrap();
        prop_assert_eq!(Envelope::of(&sys).violation(0.0, &x), None);
        let mut dx = vec![0.0; x.len()];
        sys.rhs(0.0, &x, &mut dx, &mut ClosedLoopWorkspace::new(&sys)).unwrap();
        prop_assert!(dx.iter().all(|v| v.is_finite()), "{dx:?} at {x:?}");
    }
}
