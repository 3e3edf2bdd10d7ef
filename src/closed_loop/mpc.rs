//! Model predictive control as a controller of the closed loop (`controller.kind = "mpc"`).
//!
//! At each sample instant `t_k` the controller sets its receding-horizon problem's initial
//! state to the measured plant state `x_k`, moves the knots (and so the targets that follow
//! the references) to start at `t_k`, and runs a few Box-FDDP iterations warm-started from
//! the previous solution shifted by one sample period (one knot when `dt` is the period). Between samples it holds the feedback law of
//! the backward pass, `u(t) = clamp(u_0 + K_0 (x(t) − x_0))`, thrusts and joint torques
//! clamped to the actuator bounds. The controller itself is immutable: the solver, its
//! trajectory and the step statistics live in the run's [`MpcMemory`].

use super::cascade::Cascade;
use super::controller::Controller;
use super::{ClosedLoopWorkspace, ImpedanceMode, JointReferenceMode, StateLayout};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::optimal_control::{BoxFddp, MpcSpec, StopReason, Target, TargetDefaults};
use crate::plant::{Observation, Plant, PlantWorkspace};
use crate::scalar::Scalar;
use crate::vehicle::{MAX_ROTORS, RotorSet};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The MPC's settings: the `[controller.mpc]` table and, with `model_file`, the MPC's own
/// model and rotors (model mismatch: the flown plant stays the scenario's).
#[derive(Clone, Debug, PartialEq)]
pub struct MpcConfig {
    /// The receding-horizon problem, rate and iterations.
    pub spec: MpcSpec,
    /// The model the MPC predicts with, when not the flown one.
    pub model: Option<(Model, RotorSet)>,
}

/// The MPC controller: the horizon's settings, the model it predicts with, and a [`Cascade`]
/// for the references, the state layout and the options it shares with the other
/// controllers (its own states stay at zero).
#[derive(Clone, Debug)]
pub struct Mpc {
    cascade: Cascade,
    spec: MpcSpec,
    /// The MPC's own plant (`model_file`); `None`: the controller's nominal plant.
    own: Option<Plant>,
}

impl Mpc {
    /// The MPC of `plant` with the references and options of `cascade`; checks the horizon
    /// and its cost terms once (errors name `controller.mpc.<key>`), and that the MPC's own
    /// model, if any, has the flown plant's states and actuators.
    pub fn new(plant: &Plant, cascade: Cascade, config: MpcConfig) -> Result<Self> {
        let regularised = config.spec.friction_velocity;
        let own = match (config.model, regularised) {
            (None, None) => None,
            (model, _) => {
                let (model, rotors) =
                    model.unwrap_or_else(|| (plant.model().clone(), plant.rotors().clone()));
                let (wall, environment) = contact_of(plant, regularised)?;
                let p = Plant::new(model, rotors, wall)?.with_environment(environment)?;
                if (p.n_state(), p.n_controls()) != (plant.n_state(), plant.n_controls()) {
                    return Err(Error::input(
                        "controller.mpc.model_file",
                        format!(
                            "the MPC's model needs the flown plant's {} states and {} actuators (got {} and {})",
                            plant.n_state(),
                            plant.n_controls(),
                            p.n_state(),
                            p.n_controls()
                        ),
                    ));
                }
                Some(p)
            }
        };
        let mpc = Self {
            cascade,
            spec: config.spec,
            own,
        };
        let x = vec![0.0; plant.n_state()];
        mpc.memory(plant, &x)?;
        Ok(mpc)
    }

    /// The cascade whose references, options and layout this controller uses.
    pub fn cascade(&self) -> &Cascade {
        &self.cascade
    }

    /// The cascade, to change its references while the layout stays.
    pub fn cascade_mut(&mut self) -> &mut Cascade {
        &mut self.cascade
    }

    /// The receding-horizon settings.
    pub fn spec(&self) -> &MpcSpec {
        &self.spec
    }

    /// Knots the warm start moves per control step: the sample period in knots (one when
    /// `dt` is the period), at least one.
    fn shift(&self) -> usize {
        let period = 1.0 / self.cascade.options().rate;
        ((period / self.spec.dt).round() as usize).max(1)
    }

    /// The plant the MPC predicts with: its own model, or `nominal` (the controller's).
    fn model_plant<'a>(&'a self, nominal: &'a Plant) -> &'a Plant {
        self.own.as_ref().unwrap_or(nominal)
    }

    /// The targets of the cost terms that give none: the tip at the position reference plus
    /// the tip reference, the vehicle at the position reference (both evaluated at each
    /// knot's time), and F_d (`force_reference`) for the contact force.
    fn target_defaults(&self, force_target: Option<&Arc<AtomicU64>>) -> TargetDefaults {
        let refs = self.cascade.references();
        let (position, tip) = (Arc::new(refs.position.clone()), Arc::new(refs.tip.clone()));
        let p = position.clone();
        let position_fn = move |t: f64, out: &mut [f64]| {
            for (o, s) in out.iter_mut().zip(p.iter()) {
                *o = s.eval(t)[0];
            }
        };
        let tip_fn = move |t: f64, out: &mut [f64]| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = position[k].eval(t)[0] + tip[k].eval(t)[0];
            }
        };
        let force = match (self.cascade.options().impedance, force_target) {
            (ImpedanceMode::Force { .. }, Some(cell)) => {
                let cell = cell.clone();
                Some(Target::Moving(Arc::new(move |_: f64, out: &mut [f64]| {
                    out[0] = f64::from_bits(cell.load(Ordering::Relaxed));
                })))
            }
            (ImpedanceMode::Force { f_d }, None) => Some(Target::Fixed(vec![f_d])),
            (ImpedanceMode::Trajectory, _) => None,
        };
        TargetDefaults {
            tip: Some(Target::Moving(Arc::new(tip_fn))),
            position: Some(Target::Moving(Arc::new(position_fn))),
            force,
            state: self.joint_state_reference(),
        }
    }

    /// With a direct joint reference, the state term's moving components: each joint's
    /// angle and rate (`a_d`, `ȧ_d`) at the knot's time; `None` with inverse kinematics or
    /// CLIK, whose joint references come from the tip.
    fn joint_state_reference(&self) -> Option<Target> {
        let JointReferenceMode::Direct(signals) = &self.cascade.options().joint_reference else {
            return None;
        };
        let signals = Arc::new(signals.clone());
        let n = signals.len();
        let nq = 6 + n;
        Some(Target::Moving(Arc::new(move |t: f64, r: &mut [f64]| {
            for (k, s) in signals.iter().enumerate() {
                let [a, da, _] = s.eval(t);
                r[6 + k] = a;
                r[nq + 6 + k] = da;
            }
        })))
    }

    /// The offset-free force action of `controller.mpc.force_integral` in force tracking,
    /// its integral at zero and the force target at F_d; `None` otherwise.
    fn force_integral(&self, plant: &Plant) -> Option<ForceIntegral> {
        let gain = self.spec.force_integral.filter(|&k| k > 0.0)?;
        let ImpedanceMode::Force { f_d } = self.cascade.options().impedance else {
            return None;
        };
        Some(ForceIntegral {
            gain,
            f_d,
            period: 1.0 / self.cascade.options().rate,
            integral: 0.0,
            target: Arc::new(AtomicU64::new(f_d.to_bits())),
            ws: crate::dynamics::ControlledDynamics::workspace(plant),
        })
    }

    /// A run's memory: the solver of the horizon from the plant state `x` (the state
    /// reference's default), over the MPC's model or `nominal`.
    pub fn memory(&self, nominal: &Plant, x: &[f64]) -> Result<MpcMemory> {
        let plant = self.model_plant(nominal);
        let force_integral = self.force_integral(plant);
        let cell = force_integral.as_ref().map(|i| &i.target);
        let solver = self.spec.solver(plant, x, &self.target_defaults(cell))?;
        let (lb, ub) = plant.control_bounds();
        Ok(MpcMemory {
            solver,
            force_integral,
            started: false,
            x: vec![0.0; plant.n_state()],
            feedback: Feedback {
                u0: vec![0.0; lb.len()],
                gain: vec![0.0; lb.len() * x.len()],
                x0: vec![0.0; x.len()],
                lb,
                ub,
            },
            stats: MpcStats::default(),
        })
    }

    /// One control step at the sample instant `t` from the closed-loop state `x` (its plant
    /// states at the offsets of `layout`): the warm start shifted by one knot (after the
    /// first step), the measured state and the knots' times set, the iterations run; the
    /// feedback law to hold is left in `mem.feedback`.
    pub fn step<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        layout: &StateLayout,
        mem: &mut MpcMemory,
    ) -> Result<()> {
        let shift = mem.started;
        gather_plant_state(layout, x, &mut mem.x);
        if let Some(fi) = &mut mem.force_integral {
            let plant = mem.solver.problem().running()[0].dynamics();
            fi.update(plant, &mem.x)?;
        }
        self.solve_step(t, x, layout, mem, self.spec.iterations(), shift)
    }

    /// The control step at `t` from `x` run to convergence (at most
    /// [`Self::CONVERGED_ITERATIONS`] iterations) without shifting the warm start: the
    /// converged step whose gain `K_0` is the control's derivative in the period map.
    pub fn converged_step<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        layout: &StateLayout,
        mem: &mut MpcMemory,
    ) -> Result<()> {
        self.solve_step(t, x, layout, mem, Self::CONVERGED_ITERATIONS, false)
    }

    /// Most iterations of [`Self::converged_step`].
    pub const CONVERGED_ITERATIONS: usize = 200;

    /// One control step of at most `iterations` iterations, the warm start shifted first
    /// when `shift`; see [`Self::step`].
    fn solve_step<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        layout: &StateLayout,
        mem: &mut MpcMemory,
        iterations: usize,
        shift: bool,
    ) -> Result<()> {
        let started = Instant::now();
        gather_plant_state(layout, x, &mut mem.x);
        if shift {
            mem.solver.shift_trajectory(self.shift());
        }
        mem.started = true;
        let problem = mem.solver.problem_mut();
        problem.set_x0(&mem.x)?;
        problem.set_start_time(t);
        let (reason, iterations) = mem.solver.iterate(iterations)?;
        let fb = &mut mem.feedback;
        fb.u0.copy_from_slice(mem.solver.us()[0].as_slice());
        fb.x0.copy_from_slice(mem.solver.xs()[0].as_slice());
        let k = &mem.solver.gains()[0];
        let nx = fb.x0.len();
        for i in 0..fb.u0.len() {
            for j in 0..nx {
                fb.gain[i * nx + j] = k[(i, j)];
            }
        }
        mem.stats.record(
            started.elapsed().as_secs_f64(),
            iterations,
            reason == StopReason::MaxIterations,
        );
        Ok(())
    }
}

impl Controller for Mpc {
    /// MPC runs at sample instants only ([`super::ClosedLoop::sample_command`]): a
    /// continuous evaluation is refused, naming `controller.kind`.
    fn command<T: Scalar>(
        &self,
        _: &Plant,
        _: f64,
        _: &[T],
        _: &Observation<T>,
        _: &mut ClosedLoopWorkspace<T>,
        _: &mut [T],
    ) -> Result<()> {
        Err(Error::input(
            "controller.kind",
            "\"mpc\" is sampled-data control: it runs only at the sample instants of controller.mpc.rate",
        ))
    }
}

/// The wall and environment of `plant`, their friction regularised at `friction_velocity`
/// when given (the MPC's model); errors name `controller.mpc.friction_velocity`.
fn contact_of(
    plant: &Plant,
    friction_velocity: Option<f64>,
) -> Result<(Option<crate::environment::Wall>, crate::plant::Environment)> {
    let (mut wall, mut environment) = (plant.wall().copied(), plant.environment().clone());
    let Some(v) = friction_velocity else {
        return Ok((wall, environment));
    };
    let field = |e: Error| match e {
        Error::Input { message, .. } => Error::input("controller.mpc.friction_velocity", message),
        e => e,
    };
    if let Some(w) = wall {
        wall = Some(w.with_friction(w.friction(), v).map_err(field)?);
    }
    for s in &mut environment.surfaces {
        let law = s
            .law()
            .with_friction(s.law().friction(), v)
            .map_err(field)?;
        *s = s.clone().with_law(law);
    }
    Ok((wall, environment))
}

/// The plant state (model state, then rotor speeds with the motor lag) of the closed-loop
/// state `x` into `out`.
fn gather_plant_state<T: Scalar>(layout: &StateLayout, x: &[T], out: &mut [f64]) {
    let (n, o) = (layout.n_plant, layout.rotor_speeds);
    for (j, v) in out.iter_mut().enumerate() {
        *v = if j < n { x[j] } else { x[o + j - n] }.val();
    }
}

/// The feedback law held between two samples, `u = clamp(u_0 + K_0 (x − x_0))`, in f64.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Feedback {
    u0: Vec<f64>,
    /// `K_0`, row-major (`nu × nx`).
    gain: Vec<f64>,
    x0: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
}

impl Feedback {
    /// The clamped command at the closed-loop state `x` (plant states at the offsets of
    /// `layout`): the thrusts of `n_rotors` rotors and the joint torques into `torques`;
    /// returns the thrusts and whether a thrust sits at a bound. In scalar `T`, the held
    /// values constants: `∂u/∂x = K_0` where no bound is active.
    pub(crate) fn command<T: Scalar>(
        &self,
        layout: &StateLayout,
        x: &[T],
        n_rotors: usize,
        torques: &mut [T],
    ) -> ([T; MAX_ROTORS], bool) {
        let nx = self.x0.len();
        let (n, o) = (layout.n_plant, layout.rotor_speeds);
        let state = |j: usize| if j < n { x[j] } else { x[o + j - n] };
        let mut thrusts = [T::zero(); MAX_ROTORS];
        let mut saturated = false;
        for i in 0..self.u0.len() {
            let row = &self.gain[i * nx..(i + 1) * nx];
            let mut u = T::c(self.u0[i]);
            for (j, (&k, &x0)) in row.iter().zip(&self.x0).enumerate() {
                if k != 0.0 {
                    u += (state(j) - T::c(x0)) * T::c(k);
                }
            }
            let (lb, ub) = (self.lb[i], self.ub[i]);
            let clamped = if u.val() > ub {
                Some(ub)
            } else if u.val() < lb {
                Some(lb)
            } else {
                None
            };
            if let Some(b) = clamped {
                u = T::c(b);
                saturated |= i < n_rotors;
            }
            if i < n_rotors {
                thrusts[i] = u;
            } else {
                torques[i - n_rotors] = u;
            }
        }
        (thrusts, saturated)
    }
}

/// What a run's MPC remembers from one sample to the next: the solver (problem, trajectory
/// for the warm start, workspace), the feedback law to hold, and the step statistics.
pub struct MpcMemory {
    solver: BoxFddp<Plant>,
    /// The offset-free force action, when on.
    force_integral: Option<ForceIntegral>,
    /// Whether a step ran (the next one shifts the warm start).
    started: bool,
    /// The measured plant state.
    x: Vec<f64>,
    /// The law to hold until the next sample.
    pub(crate) feedback: Feedback,
    /// Step times and iterations so far.
    pub stats: MpcStats,
}

/// Offset-free force action: the integral z_f of F_d − f over the sample instants in contact
/// (rectangle rule, one sample period each) and the force target F_d + K_fi z_f it sets.
struct ForceIntegral {
    /// K_fi (1/s).
    gain: f64,
    f_d: f64,
    /// The sample period (s).
    period: f64,
    /// z_f (N·s).
    integral: f64,
    /// The contact-force term's target (N), as `f64` bits, read at each knot.
    target: Arc<AtomicU64>,
    ws: PlantWorkspace<f64>,
}

impl ForceIntegral {
    /// Adds the force error at the measured plant state `x` (the normal force of the MPC's
    /// model `plant`, whose contact geometry and stiffness are the flown plant's) and sets
    /// the target; out of contact the integral holds.
    fn update(&mut self, plant: &Plant, x: &[f64]) -> Result<()> {
        let n = 2 * plant.model().nv();
        let contact = plant.observe(&x[..n], &mut self.ws)?.contact;
        if contact.in_contact {
            self.integral += self.period * (self.f_d - contact.f);
        }
        let target = self.f_d + self.gain * self.integral;
        self.target.store(target.to_bits(), Ordering::Relaxed);
        Ok(())
    }
}

impl std::fmt::Debug for MpcMemory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpcMemory")
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

/// The per-run memory of a closed loop's controller: the MPC's solver and statistics; empty
/// for the other controllers, which remember nothing between samples.
#[derive(Debug, Default)]
pub struct ControllerMemory {
    pub(crate) mpc: Option<MpcMemory>,
}

impl ControllerMemory {
    /// The MPC's step statistics so far (`None` for other controllers).
    pub fn mpc_stats(&self) -> Option<&MpcStats> {
        self.mpc.as_ref().map(|m| &m.stats)
    }
}

/// The MPC's control steps of a run: wall time and iterations of each, and how many used
/// the iteration limit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MpcStats {
    /// Wall time of each step (s).
    pub step_times: Vec<f64>,
    /// Iterations of each step.
    pub iterations: Vec<usize>,
    /// Steps that stopped at the iteration limit.
    pub hit_limit: usize,
}

impl MpcStats {
    fn record(&mut self, time: f64, iterations: usize, hit_limit: bool) {
        self.step_times.push(time);
        self.iterations.push(iterations);
        self.hit_limit += usize::from(hit_limit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::OptionalStates;
    use crate::optimal_control::Dual;

    fn eps(d: &Dual, k: usize) -> f64 {
        d.eps.0.as_ref().map_or(0.0, |e| e[k])
    }

    /// Between samples the law's derivative with respect to the state is the gain `K_0`
    /// (zero on a row clamped to its bound), as the period map's Jacobian needs.
    #[test]
    fn the_held_law_has_the_gain_as_its_derivative_and_clamps() {
        let layout = StateLayout::new(0, OptionalStates::default(), 0);
        let nx = layout.n_plant;
        let mut gain = vec![0.0; 2 * nx];
        gain[3] = -2.0; // first thrust on x
        gain[nx + 5] = 40.0; // second thrust on z, pushed past its bound
        let fb = Feedback {
            u0: vec![1.0, 1.5],
            gain,
            x0: vec![0.0; nx],
            lb: vec![0.0; 2],
            ub: vec![2.0; 2],
        };
        let mut x = vec![Dual::from_re(0.0); nx];
        x[3] = Dual::from_re(0.1).derivative(0);
        x[5] = Dual::from_re(0.1).derivative(1);
        let (thrusts, saturated) = fb.command(&layout, &x, 2, &mut []);
        assert!((thrusts[0].re - 0.8).abs() < 1e-15);
        assert_eq!((eps(&thrusts[0], 0), eps(&thrusts[0], 1)), (-2.0, 0.0));
        assert_eq!(thrusts[1].re, 2.0);
        assert_eq!((eps(&thrusts[1], 0), eps(&thrusts[1], 1)), (0.0, 0.0));
        assert!(saturated);
    }
}
