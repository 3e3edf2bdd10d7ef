//! The wall-contact task: the built-in controllers as a scripted setpoint policy reach the
//! wall and hold F_d, episodes are reproducible by seed, a batch steps exactly as its
//! environments one by one, the plant of actuator mode hovers on the hover thrusts, and the
//! task's loose integration agrees with a tight one.

use muav::scenario::builtin;
use muav::task::{
    ActionMode, AutoresetMode, BatchOutput, Overrides, Randomization, Range, Realism, SensorLevels,
    TaskBatch, TaskConfig, TaskEnv, WallContactTask,
};
use std::sync::Arc;

fn task(mode: ActionMode) -> Arc<WallContactTask> {
    let sc = builtin("force-tracking").unwrap();
    let config = WallContactTask::default_config(&sc, mode).unwrap();
    Arc::new(WallContactTask::new(&sc, config).unwrap())
}

/// The scripted setpoint policy: a quintic ramp of the tip reference over 0.5 s to
/// `F_d / k_e` inside the wall (where the impedance law settles at exactly F_d), force
/// reference F_d.
fn scripted(env: &TaskEnv, config: &TaskConfig) -> [f64; 2] {
    let p = env.parameters();
    let target = p.wall_distance + p.force_desired / p.stiffness;
    let s = (env.time() / 0.5).min(1.0);
    let ramp = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    [
        2.0 * target * ramp / config.tip_range - 1.0,
        2.0 * p.force_desired / config.force_range - 1.0,
    ]
}

/// Runs the scripted policy for `seconds`; returns the contact forces of every step.
fn run_scripted(env: &mut TaskEnv, seconds: f64) -> Vec<f64> {
    let config = env.task().config().clone();
    let steps = (seconds / config.control_period).round() as usize;
    (0..steps)
        .map(|_| {
            let a = scripted(env, &config);
            let s = env.step(&a).unwrap();
            assert!(!s.terminated, "{:?}", s.failure);
            env.contact_force()
        })
        .collect()
}

#[test]
fn scripted_setpoint_policy_holds_the_desired_force() {
    let task = task(ActionMode::Setpoint);
    for seed in 0..4 {
        let mut env = TaskEnv::new(task.clone(), seed).unwrap();
        let f_d = env.parameters().force_desired;
        let forces = run_scripted(&mut env, 9.9);
        assert!(forces.iter().any(|&f| f > 0.0), "seed {seed}: no contact");
        let last_second = &forces[forces.len() - 100..];
        for &f in last_second {
            assert!(
                (f - f_d).abs() < 0.05 * f_d,
                "seed {seed}: f = {f} N, F_d = {f_d} N ({:?})",
                env.parameters()
            );
        }
    }
}

#[test]
fn the_loose_integration_agrees_with_a_tight_one() {
    let sc = builtin("force-tracking").unwrap();
    let loose = WallContactTask::default_config(&sc, ActionMode::Setpoint).unwrap();
    let tight = TaskConfig {
        rtol: 1e-10,
        atol: 1e-12,
        ..loose.clone()
    };
    let run = |c: TaskConfig| {
        let mut env = TaskEnv::new(Arc::new(WallContactTask::new(&sc, c).unwrap()), 7).unwrap();
        run_scripted(&mut env, 3.0)
    };
    let (a, b) = (run(loose), run(tight));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5e-3, "contact force differs by up to {worst} N");
}

#[test]
fn episodes_are_reproducible_by_seed() {
    for mode in [ActionMode::Setpoint, ActionMode::Actuators] {
        let task = task(mode);
        let na = task.action_dim();
        let run = |seed| {
            let mut env = TaskEnv::new(task.clone(), 99).unwrap();
            env.reset(Some(seed), &Overrides::default()).unwrap();
            let mut obs = vec![0.0; task.observation_dim()];
            let mut out = Vec::new();
            for k in 0..50 {
                let a: Vec<f64> = (0..na).map(|i| ((k + i) as f64 * 0.37).sin()).collect();
                let s = env.step(&a).unwrap();
                env.observe(&mut obs);
                out.extend(obs.iter().map(|v| v.to_bits()));
                out.push(s.reward.to_bits());
            }
            (env.parameters(), out)
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5).0, run(6).0);
    }
}

#[test]
fn a_batch_steps_as_its_environments_one_by_one() {
    let task = task(ActionMode::Setpoint);
    let (n, na, no) = (5, task.action_dim(), task.observation_dim());
    let mut batch = TaskBatch::new(task.clone(), n, 0).unwrap();
    let mut obs = vec![0.0; n * no];
    batch
        .reset(Some(40), &Overrides::default(), &mut obs)
        .unwrap();
    let mut singles: Vec<TaskEnv> = (0..n)
        .map(|i| {
            let mut e = TaskEnv::new(task.clone(), 0).unwrap();
            e.reset(Some(40 + i as u64), &Overrides::default()).unwrap();
            e
        })
        .collect();
    let (mut r, mut te, mut tr) = (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut one = vec![0.0; no];
    for k in 0..30 {
        let actions: Vec<f64> = (0..n * na).map(|i| ((k * 7 + i) as f64).cos()).collect();
        let out = BatchOutput {
            observations: &mut obs,
            rewards: &mut r,
            terminated: &mut te,
            truncated: &mut tr,
        };
        batch.step(&actions, out).unwrap();
        for (i, e) in singles.iter_mut().enumerate() {
            let s = e.step(&actions[i * na..(i + 1) * na]).unwrap();
            e.observe(&mut one);
            assert_eq!(&obs[i * no..(i + 1) * no], &one[..]);
            assert_eq!(r[i].to_bits(), s.reward.to_bits());
        }
    }
}

#[test]
fn the_plant_hovers_on_the_hover_thrusts() {
    let task = task(ActionMode::Actuators);
    let sys = task.closed_loop();
    let mut env = TaskEnv::new(task.clone(), 1).unwrap();
    // each rotor carries a quarter of the weight; the arm hangs, the joint is unloaded
    let hover = sys.model().total_mass() * sys.model().gravity / 4.0;
    let a = 2.0 * hover / sys.plant().rotors().f_max() - 1.0;
    let start = env.state().to_vec();
    for _ in 0..100 {
        assert!(!env.step(&[a, a, a, a, 0.0]).unwrap().terminated);
    }
    for (k, (x, x0)) in env.state().iter().zip(&start).enumerate() {
        assert!((x - x0).abs() < 1e-9, "state {k}: {x} vs {x0}");
    }
}

fn short_task(seconds: f64) -> Arc<WallContactTask> {
    let sc = builtin("force-tracking").unwrap();
    let config = TaskConfig {
        time_limit: seconds,
        ..WallContactTask::default_config(&sc, ActionMode::Setpoint).unwrap()
    };
    Arc::new(WallContactTask::new(&sc, config).unwrap())
}

/// Steps `batch` once with zero actions; returns (observations, rewards, terminated, truncated).
fn step_zero(batch: &mut TaskBatch, no: usize) -> (Vec<f64>, Vec<f64>, Vec<bool>, Vec<bool>) {
    let n = batch.len();
    let na = batch.env(0).unwrap().task().action_dim();
    let (mut o, mut r, mut te, mut tr) = (
        vec![0.0; n * no],
        vec![0.0; n],
        vec![false; n],
        vec![false; n],
    );
    let out = BatchOutput {
        observations: &mut o,
        rewards: &mut r,
        terminated: &mut te,
        truncated: &mut tr,
    };
    batch.step(&vec![0.0; n * na], out).unwrap();
    (o, r, te, tr)
}

/// Next step: the step after the truncation resets (reward 0, flags false); same step: the
/// truncating step reports its reward and flags, the final observation apart and the new
/// episode's first observation, which is the one a single environment draws next.
#[test]
fn a_batch_autoresets_on_the_next_step_or_the_same_step() {
    let task = short_task(0.05);
    let (n, no) = (3, task.observation_dim());
    let mut single: Vec<(TaskEnv, Vec<f64>, Vec<f64>)> = (0..n)
        .map(|i| {
            let mut e = TaskEnv::new(task.clone(), 0).unwrap();
            e.reset(Some(9 + i as u64), &Overrides::default()).unwrap();
            let mut last = vec![0.0; no];
            let mut r = 0.0;
            for _ in 0..5 {
                let s = e.step(&[0.0, 0.0]).unwrap();
                assert_eq!(s.truncated, e.time() >= 0.05 - 1e-12);
                r = s.reward;
            }
            e.observe(&mut last);
            e.reset(None, &Overrides::default()).unwrap();
            let mut first = vec![0.0; no];
            e.observe(&mut first);
            (e, last, vec![r, 0.0].into_iter().chain(first).collect())
        })
        .collect();
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let mut batch = TaskBatch::with_mode(task.clone(), n, 0, mode).unwrap();
        let mut obs = vec![0.0; n * no];
        batch
            .reset(Some(9), &Overrides::default(), &mut obs)
            .unwrap();
        for _ in 0..4 {
            let (_, _, te, tr) = step_zero(&mut batch, no);
            assert!(!te.iter().any(|&v| v) && !tr.iter().any(|&v| v));
            assert!(!batch.was_reset().iter().any(|&v| v));
        }
        let (o, r, te, tr) = step_zero(&mut batch, no);
        assert!(tr.iter().all(|&v| v) && !te.iter().any(|&v| v), "{mode:?}");
        for (i, (_, last, rest)) in single.iter_mut().enumerate() {
            assert_eq!(r[i].to_bits(), rest[0].to_bits());
            let row = &o[i * no..(i + 1) * no];
            match mode {
                AutoresetMode::NextStep => {
                    assert!(!batch.was_reset()[i]);
                    assert_eq!(row, &last[..]);
                }
                AutoresetMode::SameStep => {
                    assert!(batch.was_reset()[i]);
                    assert_eq!(&batch.final_observations()[i * no..(i + 1) * no], &last[..]);
                    assert_eq!(row, &rest[2..]);
                }
            }
        }
        let (o, r, te, tr) = step_zero(&mut batch, no);
        for (i, (_, _, rest)) in single.iter().enumerate() {
            let row = &o[i * no..(i + 1) * no];
            match mode {
                AutoresetMode::NextStep => {
                    assert!(batch.was_reset()[i] && r[i] == 0.0 && !te[i] && !tr[i]);
                    assert_eq!(row, &rest[2..]);
                }
                AutoresetMode::SameStep => assert!(!batch.was_reset()[i] && r[i] != 0.0),
            }
        }
    }
}

/// A masked reset restarts only the chosen environments.
#[test]
fn a_masked_reset_restarts_only_the_chosen_environments() {
    let task = short_task(1.0);
    let (n, no) = (3, task.observation_dim());
    let mut batch = TaskBatch::new(task.clone(), n, 0).unwrap();
    let mut obs = vec![0.0; n * no];
    batch
        .reset(Some(1), &Overrides::default(), &mut obs)
        .unwrap();
    for _ in 0..3 {
        step_zero(&mut batch, no);
    }
    let before: Vec<f64> = batch.envs().map(|e| e.time()).collect();
    let mut o = vec![0.0; n * no];
    batch
        .reset_masked(
            Some(&[false, true, false]),
            Some(1),
            &Overrides::default(),
            &mut o,
        )
        .unwrap();
    let after: Vec<f64> = batch.envs().map(|e| e.time()).collect();
    assert_eq!((after[0], after[1], after[2]), (before[0], 0.0, before[2]));
    assert!(o[..no].iter().all(|&v| v == 0.0) && o[2 * no..].iter().all(|&v| v == 0.0));
    let mut fresh = TaskEnv::new(task.clone(), 0).unwrap();
    fresh.reset(Some(2), &Overrides::default()).unwrap();
    let mut one = vec![0.0; no];
    fresh.observe(&mut one);
    assert_eq!(&o[no..2 * no], &one[..]);
    let e = batch
        .reset_masked(Some(&[true]), None, &Overrides::default(), &mut o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("reset_mask"), "{e}");
}

/// Runs `policy` (step index → action) for one whole episode of `env`; returns the return
/// and whether the episode terminated.
fn episode_return(env: &mut TaskEnv, policy: impl Fn(&TaskEnv) -> Vec<f64>) -> (f64, bool) {
    let mut total = 0.0;
    loop {
        let a = policy(env);
        let s = env.step(&a).unwrap();
        total += s.reward;
        if s.terminated || s.truncated {
            return (total, s.terminated);
        }
    }
}

/// Actuator mode: a constant hover command survives and earns more than crashing, whether
/// by full thrust on one rotor or by cutting every rotor; returns stay within [−10, 0] per
/// second.
#[test]
fn in_actuator_mode_a_hover_earns_more_than_any_crash() {
    let task = task(ActionMode::Actuators);
    let hover = task.neutral_action();
    let run = |a: Vec<f64>| {
        let mut env = TaskEnv::new(task.clone(), 3).unwrap();
        episode_return(&mut env, |_| a.clone())
    };
    let (h, h_term) = run(hover.clone());
    assert!(!h_term);
    let t = task.config().time_limit;
    assert!(h <= 0.0 && h >= -10.0 * t, "hover return {h}");
    let mut one_rotor = hover.clone();
    one_rotor[0] = 1.0;
    let mut cut = hover.clone();
    cut[..4].fill(-1.0);
    for (name, a) in [
        ("one rotor at full thrust", one_rotor),
        ("all rotors off", cut),
    ] {
        let (r, term) = run(a);
        assert!(term, "{name}: did not crash");
        assert!(r < h, "{name}: return {r} against hover {h}");
    }
}

/// Setpoint mode: the scripted policy (a 0.5-s ramp, then F_d exactly) earns more than an
/// instant policy that goes straight to the wall with a force reference 9 % too high.
#[test]
fn in_setpoint_mode_holding_the_force_outweighs_a_fast_biased_approach() {
    let task = task(ActionMode::Setpoint);
    let config = task.config().clone();
    for seed in 0..2 {
        let mut env = TaskEnv::new(task.clone(), seed).unwrap();
        let (scripted_return, term) = episode_return(&mut env, |e| scripted(e, &config).to_vec());
        assert!(!term);
        let mut env = TaskEnv::new(task.clone(), seed).unwrap();
        let (biased_return, term) = episode_return(&mut env, |e| {
            let p = e.parameters();
            let f = 1.09 * p.force_desired;
            vec![
                2.0 * (p.wall_distance + f / p.stiffness) / config.tip_range - 1.0,
                2.0 * f / config.force_range - 1.0,
            ]
        });
        assert!(!term);
        assert!(
            scripted_return > biased_return,
            "seed {seed}: scripted {scripted_return}, biased {biased_return}"
        );
        assert!(scripted_return >= -10.0 * config.time_limit);
    }
}

fn actuator_task(realism: Realism) -> Arc<WallContactTask> {
    let sc = builtin("force-tracking").unwrap();
    let config = TaskConfig {
        realism,
        ..WallContactTask::default_config(&sc, ActionMode::Actuators).unwrap()
    };
    Arc::new(WallContactTask::new(&sc, config).unwrap())
}

fn every_realism_option() -> Realism {
    let levels = SensorLevels {
        attitude: 0.01,
        position: 0.005,
        joint: 0.01,
        gyro: 0.02,
        velocity: 0.02,
        joint_rate: 0.02,
        force: 0.05,
    };
    let r = |lo, hi| Range { lo, hi };
    Realism {
        observation_noise: levels,
        observation_bias_walk: levels,
        observation_delay: 2,
        action_delay: 1,
        motor_time_constant: Some(0.03),
        randomize: Randomization {
            vehicle_mass: r(0.9, 1.1),
            vehicle_inertia: r(0.8, 1.2),
            arm_mass: r(0.8, 1.2),
            k_t: r(0.95, 1.05),
            k_q: r(0.9, 1.1),
            motor_time_constant: r(0.5, 1.5),
        },
    }
}

/// Observations and rewards of two episodes of `env` (reset with `seed`) under a fixed
/// sequence of actions near hover, as bits.
fn two_episodes(env: &mut TaskEnv, seed: u64) -> Vec<u64> {
    let na = env.task().action_dim();
    let hover = env.task().neutral_action();
    let mut obs = vec![0.0; env.task().observation_dim()];
    let mut out = Vec::new();
    env.reset(Some(seed), &Overrides::default()).unwrap();
    for episode in 0..2 {
        if episode > 0 {
            env.reset(None, &Overrides::default()).unwrap();
        }
        env.observe(&mut obs);
        out.extend(obs.iter().map(|v| v.to_bits()));
        for k in 0..40 {
            let a: Vec<f64> = (0..na)
                .map(|i| hover[i] + 0.05 * ((k * 3 + i) as f64).sin())
                .collect();
            let s = env.step(&a).unwrap();
            env.observe(&mut obs);
            out.extend(obs.iter().map(|v| v.to_bits()));
            out.push(s.reward.to_bits());
        }
    }
    out
}

/// With every realism option on, a repeated seed repeats the episodes bit for bit, another
/// seed does not, and the noise, bias, delays, lag and randomisation all change something.
#[test]
fn realism_options_are_seeded() {
    let task = actuator_task(every_realism_option());
    let mut a = TaskEnv::new(task.clone(), 0).unwrap();
    let mut b = TaskEnv::new(task.clone(), 1).unwrap();
    let (x, y) = (two_episodes(&mut a, 21), two_episodes(&mut b, 21));
    assert_eq!(x, y);
    assert_ne!(x, two_episodes(&mut b, 22));
    let plain = actuator_task(Realism::default());
    let mut c = TaskEnv::new(plain, 0).unwrap();
    assert_ne!(x, two_episodes(&mut c, 21));
}

/// The motor lag starts at hover speed, so the hover command still hovers exactly.
#[test]
fn with_motor_lag_the_hover_command_still_hovers() {
    let task = actuator_task(Realism {
        motor_time_constant: Some(0.05),
        ..Realism::default()
    });
    let mut env = TaskEnv::new(task.clone(), 1).unwrap();
    let hover = task.neutral_action();
    let start = env.state().to_vec();
    let hover_speed = env.system().rotor_speeds()[0];
    assert!(hover_speed > 0.0);
    for _ in 0..50 {
        assert!(!env.step(&hover).unwrap().terminated);
    }
    for (k, (x, x0)) in env.state().iter().zip(&start).enumerate() {
        assert!((x - x0).abs() < 1e-6, "state {k}: {x} vs {x0}");
    }
    assert!((env.system().rotor_speeds()[0] - hover_speed).abs() < 1e-6 * hover_speed);
}

/// An action delay of k periods acts the hover thrusts first; an observation delay of d
/// periods shows what an undelayed environment showed d steps before.
#[test]
fn delays_shift_actions_and_observations_by_whole_periods() {
    let cut = vec![-1.0, -1.0, -1.0, -1.0, 0.0];
    let delayed = actuator_task(Realism {
        action_delay: 3,
        ..Realism::default()
    });
    let mut env = TaskEnv::new(delayed.clone(), 4).unwrap();
    let start = env.state().to_vec();
    for _ in 0..3 {
        env.step(&cut).unwrap();
    }
    for (x, x0) in env.state().iter().zip(&start) {
        assert!((x - x0).abs() < 1e-9);
    }
    env.step(&cut).unwrap();
    assert!(
        env.state()[12].abs() > 0.01,
        "the cut rotors act after three periods"
    );

    let seen = actuator_task(Realism {
        observation_delay: 2,
        ..Realism::default()
    });
    let (mut late, mut now) = (
        TaskEnv::new(seen.clone(), 4).unwrap(),
        TaskEnv::new(actuator_task(Realism::default()), 4).unwrap(),
    );
    let no = seen.observation_dim();
    let (mut o_late, mut o_now) = (vec![0.0; no], vec![0.0; no]);
    let mut history = Vec::new();
    now.observe(&mut o_now);
    history.push(o_now.clone());
    history.push(o_now.clone());
    history.push(o_now.clone());
    for k in 0..10 {
        let a: Vec<f64> = (0..5)
            .map(|i| -0.5 + 0.1 * ((k + i) as f64).cos())
            .collect();
        late.step(&a).unwrap();
        now.step(&a).unwrap();
        late.observe(&mut o_late);
        now.observe(&mut o_now);
        history.push(o_now.clone());
        assert_eq!(o_late, history[history.len() - 3], "step {k}");
    }
}

/// The task's motor lag belongs to actuator mode, and setpoint mode randomises a motor time
/// constant only where the scenario has one; bad ranges name their field.
#[test]
fn realism_options_are_checked() {
    let sc = builtin("force-tracking").unwrap();
    let base = WallContactTask::default_config(&sc, ActionMode::Setpoint).unwrap();
    let with = |realism: Realism, mode: ActionMode| {
        let c = TaskConfig {
            realism,
            action_mode: mode,
            ..base.clone()
        };
        WallContactTask::new(&sc, c).unwrap_err().to_string()
    };
    let mut r = Realism::default();
    r.randomize.motor_time_constant = Range { lo: 0.9, hi: 1.1 };
    assert!(with(r.clone(), ActionMode::Setpoint).contains("randomize.motor_time_constant"));
    r.motor_time_constant = Some(0.03);
    assert!(with(r, ActionMode::Setpoint).contains("motor_time_constant"));
    let mut r = Realism::default();
    r.randomize.vehicle_mass = Range { lo: 1.1, hi: 0.9 };
    assert!(with(r, ActionMode::Actuators).contains("randomize.vehicle_mass"));
    let mut r = Realism::default();
    r.observation_noise.gyro = -1.0;
    assert!(with(r, ActionMode::Actuators).contains("observation_noise.gyro"));
}

/// In setpoint mode the randomised plant is flown by controllers that keep the nominal
/// model: a vehicle 20 % heavier than the position loop's feedforward assumes sinks below
/// the nominal one's height in the first half second (where the integral action has not yet
/// made up the missing thrust), and a repeated seed repeats the episode bit for bit.
#[test]
fn in_setpoint_mode_randomisation_meets_the_nominal_controllers() {
    let sc = builtin("force-tracking").unwrap();
    let with = |vehicle_mass: Range| {
        let config = TaskConfig {
            realism: Realism {
                randomize: Randomization {
                    vehicle_mass,
                    ..Randomization::default()
                },
                ..Realism::default()
            },
            ..WallContactTask::default_config(&sc, ActionMode::Setpoint).unwrap()
        };
        Arc::new(WallContactTask::new(&sc, config).unwrap())
    };
    let height = |task: &Arc<WallContactTask>| {
        let mut env = TaskEnv::new(task.clone(), 3).unwrap();
        run_scripted(&mut env, 0.5);
        env.state()[5]
    };
    let heavy = with(Range { lo: 1.2, hi: 1.2 });
    let (nominal, heavier) = (height(&with(Range::ONE)), height(&heavy));
    assert!(
        heavier < nominal - 1e-3,
        "heavier {heavier} m, nominal {nominal} m"
    );
    assert_eq!(height(&heavy).to_bits(), heavier.to_bits());
}
