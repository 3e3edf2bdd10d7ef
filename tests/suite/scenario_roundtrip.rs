//! Property test: scenarios written by `scenario_file` load back exactly, for random
//! scenarios and not only the built-ins. Each case starts from a built-in (its model, rotors
//! and arm control mode) and draws every run, reference, gain, controller, wall and envelope
//! key at random within the values a scenario accepts (the initial state inside the drawn
//! flight envelope: positions within ±50 m of references within ±50 m, an envelope of at
//! least 500 m).

use muav::closed_loop::{ImpedanceMode, JointReferenceMode};
use muav::control::{JointGains, Pid, Signal};
use muav::environment::Wall;
use muav::scenario::{Scenario, builtin, builtin_names, load_scenario, scenario_file};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::path::Path;

/// Any finite float of a sensible magnitude, with exact round numbers now and then.
fn real() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -50.0..50.0f64, 1 => (-20i32..20).prop_map(f64::from)]
}

fn positive() -> impl Strategy<Value = f64> {
    prop_oneof![4 => 1e-6..1e3f64, 1 => (1u32..100).prop_map(f64::from)]
}

/// An initial Euler angle inside every drawn envelope (tilt at most 1 rad).
fn attitude() -> impl Strategy<Value = f64> {
    -0.5..0.5f64
}

fn triple() -> impl Strategy<Value = [f64; 3]> {
    [real(), real(), real()]
}

fn pid() -> impl Strategy<Value = Pid> {
    (positive(), 0.0..100.0f64, positive()).prop_map(|(kp, ki, kd)| Pid::new(kp, ki, kd))
}

/// Every signal kind, sums nested one level deep.
fn signal() -> impl Strategy<Value = Signal> {
    let leaf = prop_oneof![
        real().prop_map(Signal::constant),
        (real(), real(), 0.0..20.0f64, positive()).prop_map(|(from, to, start, duration)| {
            Signal::QuinticRamp {
                from,
                to,
                start,
                duration,
            }
        }),
        (real(), positive(), real(), real()).prop_map(|(amplitude, frequency, phase, offset)| {
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            }
        }),
    ];
    leaf.prop_recursive(1, 4, 3, |inner| {
        prop::collection::vec(inner, 1..4).prop_map(|terms| Signal::Sum { terms })
    })
}

/// A wall of random placement, orientation, stiffness, damping and friction.
fn wall() -> impl Strategy<Value = Wall> {
    (
        triple(),
        triple().prop_filter("a normal must be non-zero", |n| {
            n.iter().map(|x| x * x).sum::<f64>() > 1e-6
        }),
        (0.0..1e4f64, 0.0..50.0f64),
        prop::option::of((0.0..1.0f64, positive())),
    )
        .prop_map(|(point, normal, (stiffness, damping), friction)| {
            let w = Wall::new(point, normal, stiffness)
                .and_then(|w| w.with_damping(damping))
                .unwrap();
            match friction {
                Some((mu, v_eps)) => w.with_friction(mu, v_eps).unwrap(),
                None => w,
            }
        })
}

/// Position, height, attitude and joint gains, and the impedance filter's (M_d, B_d, K_d).
type DrawnGains = (Pid, Pid, [Pid; 3], Vec<Pid>, (f64, f64, f64));

/// The keys drawn at random; the rest comes from the built-in.
#[derive(Debug, Clone)]
struct Draw {
    builtin: usize,
    run: (f64, f64, f64, f64, usize),
    initial: ([f64; 3], [f64; 3], Vec<f64>),
    position: [Signal; 3],
    tip: [Signal; 3],
    joints: Vec<Signal>,
    yaw: f64,
    gains: DrawnGains,
    switches: (bool, bool, bool, f64, f64),
    force: Option<f64>,
    wall: Option<Wall>,
    envelope: (f64, f64),
}

fn draw() -> impl Strategy<Value = Draw> {
    (
        (
            0..builtin_names().len(),
            (
                positive(),
                positive(),
                1e-12..1e-2f64,
                1e-14..1e-3f64,
                1usize..10_000_000,
            ),
            (
                triple(),
                [attitude(), attitude(), attitude()],
                prop::collection::vec(real(), 0..8),
            ),
        ),
        (
            [signal(), signal(), signal()],
            [signal(), signal(), signal()],
            prop::collection::vec(signal(), 0..8),
            real(),
        ),
        (
            pid(),
            pid(),
            [pid(), pid(), pid()],
            prop::collection::vec(pid(), 0..8),
            (positive(), positive(), positive()),
        ),
        (
            (any::<bool>(), any::<bool>(), any::<bool>(), 0.0..100.0f64),
            prop_oneof![Just(0.0), 1.0..2000.0f64],
            prop::option::of(0.0..10.0f64),
            prop::option::of(wall()),
            (1.0..1.5f64, 500.0..1e4f64),
        ),
    )
        .prop_map(|(a, b, c, d)| {
            let ((builtin, run, initial), (position, tip, joints, yaw)) = (a, b);
            let ((cc, ff, jf, ki), rate, force, wall, envelope) = d;
            Draw {
                builtin,
                run,
                initial,
                position,
                tip,
                joints,
                yaw,
                gains: c,
                switches: (cc, ff, jf, ki, rate),
                force,
                wall,
                envelope,
            }
        })
}

/// `d` resized to `n` entries, repeating the last one (or `fill` when there is none).
fn resized<T: Clone>(d: &[T], n: usize, fill: T) -> Vec<T> {
    (0..n)
        .map(|i| d.get(i).or(d.last()).cloned().unwrap_or(fill.clone()))
        .collect()
}

/// The built-in `d.builtin` with every drawn key set.
fn scenario(d: Draw) -> Scenario {
    let mut sc = builtin(builtin_names()[d.builtin]).unwrap();
    let n = sc.system.model.n_joints();
    let (t_end, output_rate, rtol, atol, max_steps) = d.run;
    (sc.t_end, sc.output_rate) = (t_end, output_rate);
    (sc.solver.rtol, sc.solver.atol, sc.solver.max_steps) = (rtol, atol, max_steps);
    sc.initial.position = d.initial.0;
    sc.initial.attitude = d.initial.1;
    sc.initial.joints = resized(&d.initial.2, n, 0.0);
    sc.system.references.position = d.position;
    sc.system.references.tip = d.tip;
    sc.system.references.yaw = d.yaw;
    if let JointReferenceMode::Direct(v) = &mut sc.system.options.joint_reference {
        *v = resized(&d.joints, n, Signal::constant(0.0));
    }
    let (xy, z, attitude, joint, (m_d, b_d, k_d)) = d.gains;
    (
        sc.system.gains.position_xy,
        sc.system.gains.position_z,
        sc.system.gains.attitude,
    ) = (xy, z, attitude);
    sc.system.gains.joint = match joint.len() {
        0 => sc.system.gains.joint,
        1 => JointGains::All(joint[0]),
        _ => JointGains::Each(resized(&joint, n, joint[0])),
    };
    (sc.system.gains.impedance.m_d, sc.system.gains.impedance.b_d) = (m_d, b_d);
    sc.system.gains.impedance.k_d = k_d;
    let (cc, ff, jf, ki, rate) = d.switches;
    let o = &mut sc.system.options;
    (
        o.coupling_compensation,
        o.contact_feedforward,
        o.joint_feedforward,
    ) = (cc, ff, jf);
    o.force_integral = ki;
    // MPC needs its sampled-data rate, and F_d as its contact-force target
    if o.mpc.is_none() {
        o.rate = rate;
        o.impedance = match d.force {
            Some(f_d) => ImpedanceMode::Force { f_d },
            None => ImpedanceMode::Trajectory,
        };
    }
    sc.system.wall = d.wall;
    (
        sc.system.envelope.max_tilt,
        sc.system.envelope.max_position_error,
    ) = d.envelope;
    sc
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x7363_656e),
        ..ProptestConfig::default()
    })]

    /// Written out and read back, a random scenario is the same scenario, to the last bit.
    #[test]
    fn random_scenarios_round_trip_through_their_file(d in draw()) {
        let sc = scenario(d);
        let text = scenario_file(&sc);
        let (back, _) = load_scenario(&text, Path::new("random.toml"))
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        prop_assert_eq!(back, sc, "{}", text);
    }
}
