//! What `muav lyapunov` analyses: a scenario's closed loop or open-loop plant, a built-in
//! reference system, or a user's equation file — with sensible default settings for each.

use super::{
    Linearization, OpenLoop, PeriodMap, default_vehicle_options, floquet, linearize,
    period_map_spectrum,
};
use crate::closed_loop::JointReferenceMode;
use crate::error::{Error, Result};
use crate::lyapunov::{
    AdSystem, DynamicalSystem, EquationSystem, GenericRhs, Integrator, JacobianMethod, Lorenz,
    LyapunovOptions, Rossler, Spectrum, TangentScheme, default_reference_options,
    lyapunov_spectrum_with_progress,
};
use crate::scenario::Scenario;

/// What the analyses of a closed loop are called in the message refusing a sampled-data loop.
const ANALYSIS: &str = "the Lyapunov analysis and the linearization";

/// A system to analyse.
#[derive(Clone, Debug)]
pub enum Target {
    /// The closed loop of a scenario (plant + controller states).
    ClosedLoop(Box<Scenario>),
    /// The open-loop plant of a scenario: constant hover thrust, the joint driven by its
    /// own loop towards the scenario's direct joint reference.
    Plant(Box<Scenario>),
    /// Lorenz (σ = 10, ρ = 28, β = 8/3).
    Lorenz,
    /// Rössler (a = b = 0.2, c = 5.7).
    Rossler,
    /// A user-defined system from an equation file.
    Equations(Box<EquationSystem>, String),
}

impl Target {
    /// A built-in reference system by name.
    pub fn reference(name: &str) -> Result<Self> {
        match name {
            "lorenz" => Ok(Target::Lorenz),
            "rossler" => Ok(Target::Rossler),
            _ => Err(Error::input(
                "--system",
                format!("unknown system '{name}' (built-in: lorenz, rossler)"),
            )),
        }
    }

    /// A name for messages and files.
    pub fn name(&self) -> String {
        match self {
            Target::ClosedLoop(s) => s.name.clone(),
            Target::Plant(s) => format!("{} (open-loop plant)", s.name),
            Target::Lorenz => "lorenz".into(),
            Target::Rossler => "rossler".into(),
            Target::Equations(_, n) => n.clone(),
        }
    }

    /// Dimension of the system's state (the most exponents it has).
    pub fn dim(&self) -> Result<usize> {
        Ok(match self {
            Target::ClosedLoop(sc) if sc.system.options.rate > 0.0 => period_map(sc)?.dim(),
            Target::ClosedLoop(sc) => sc.continuous_closed_loop(ANALYSIS)?.dim(),
            Target::Plant(sc) => sc.initial_plant_state().len() + sc.system.model.n_joints(),
            Target::Lorenz | Target::Rossler => 3,
            Target::Equations(e, _) => GenericRhs::dim(e.as_ref()),
        })
    }

    /// Default settings: for the vehicle [`default_vehicle_options`] over the scenario's
    /// duration; for Lorenz and Rössler [`default_reference_options`]; for equation files
    /// [`LyapunovOptions::default`] with the DOP853 integrator (the augmented scheme at 1e-8,
    /// since nothing is known there about how smooth `J` is, where DOP853 needs about half
    /// DOPRI5's evaluations).
    pub fn default_options(&self) -> LyapunovOptions {
        match self {
            Target::ClosedLoop(s) | Target::Plant(s) => LyapunovOptions {
                t_end: s.t_end,
                ..default_vehicle_options()
            },
            Target::Lorenz | Target::Rossler => default_reference_options(),
            Target::Equations(..) => LyapunovOptions {
                integrator: Integrator::Dop853,
                ..LyapunovOptions::default()
            },
        }
    }

    /// Default settings for a chosen tangent scheme: [`default_options`](Self::default_options)
    /// if it is the target's own; otherwise the times and QR interval of those defaults with
    /// the tangent tolerance reset to the state's (a Magnus tolerance bounds a commutator
    /// term, not a Runge–Kutta error), and, for Lorenz and Rössler by the augmented scheme,
    /// DOP853 at 1e-8 (the accuracy that scheme needs for Liouville's identity).
    pub fn default_options_for(&self, scheme: TangentScheme) -> LyapunovOptions {
        let own = self.default_options();
        if own.tangent_scheme == scheme {
            return own;
        }
        let base = match self {
            Target::Lorenz | Target::Rossler => LyapunovOptions {
                integrator: Integrator::Dop853,
                ..LyapunovOptions::default()
            },
            _ => own.clone(),
        };
        LyapunovOptions {
            t_end: own.t_end,
            transient: own.transient,
            dt_qr: own.dt_qr,
            tangent_scheme: scheme,
            tangent_rtol: None,
            tangent_atol: None,
            ..base
        }
    }

    /// Computes the spectrum; `progress(fraction)` is called along the way, and its error (a
    /// cancellation) stops the run.
    pub fn spectrum(
        &self,
        options: &LyapunovOptions,
        progress: &mut dyn FnMut(f64) -> Result<()>,
    ) -> Result<Spectrum> {
        fn go<S: DynamicalSystem>(
            mut s: S,
            x0: &[f64],
            o: &LyapunovOptions,
            p: &mut dyn FnMut(f64) -> Result<()>,
        ) -> Result<Spectrum> {
            lyapunov_spectrum_with_progress(&mut s, x0, o, p)
        }
        match self {
            Target::ClosedLoop(sc) if sc.system.options.rate > 0.0 => {
                sc.validate()?;
                let mut map = period_map(sc)?;
                let x0 = map.closed_loop().initial_state(&sc.initial_plant_state());
                period_map_spectrum(&mut map, &x0, options, progress)
            }
            Target::ClosedLoop(sc) => {
                sc.validate()?;
                let sys = sc.continuous_closed_loop(ANALYSIS)?;
                let x0 = sys.initial_state(&sc.initial_plant_state());
                go(AdSystem::new(sys), &x0, options, progress)
            }
            Target::Plant(sc) => {
                sc.validate()?;
                let joint_reference = match &sc.system.options.joint_reference {
                    JointReferenceMode::Direct(v) => v.clone(),
                    JointReferenceMode::InverseKinematics | JointReferenceMode::Clik => {
                        return Err(Error::input(
                            "--plant",
                            "the open-loop plant needs a scenario with a direct joint reference (lyapunov-hold, lyapunov-sine, coupling)",
                        ));
                    }
                };
                let sys = sc.closed_loop(None)?;
                let plant = OpenLoop {
                    plant: sys.plant().clone(),
                    joint_gains: sys.joint_gains().clone(),
                    joint_reference,
                };
                let mut x0 = sc.initial_plant_state();
                x0.extend(vec![0.0; sc.system.model.n_joints()]);
                go(AdSystem::new(plant), &x0, options, progress)
            }
            Target::Lorenz => {
                let l = Lorenz::default();
                go(AdSystem::new(l), &l.initial_state(), options, progress)
            }
            Target::Rossler => {
                let r = Rossler::default();
                go(AdSystem::new(r), &r.initial_state(), options, progress)
            }
            Target::Equations(e, _) => go(
                AdSystem::new((**e).clone()),
                &e.initial_state(),
                options,
                progress,
            ),
        }
    }

    /// The exact Jacobian at the initial state and its eigenvalues (`muav linearize`); the
    /// open-loop plant is not offered.
    pub fn linearize(&self) -> Result<Linearization> {
        match self {
            Target::ClosedLoop(sc) if sc.system.options.rate > 0.0 => {
                let mut map = period_map(sc)?;
                let x0 = map.closed_loop().initial_state(&sc.initial_plant_state());
                floquet(&mut map, 0, &x0)
            }
            Target::ClosedLoop(sc) => {
                let sys = sc.continuous_closed_loop(ANALYSIS)?;
                let x0 = sys.initial_state(&sc.initial_plant_state());
                linearize(&mut AdSystem::new(sys), 0.0, &x0)
            }
            Target::Lorenz => {
                let l = Lorenz::default();
                linearize(&mut AdSystem::new(l), 0.0, &l.initial_state())
            }
            Target::Rossler => {
                let r = Rossler::default();
                linearize(&mut AdSystem::new(r), 0.0, &r.initial_state())
            }
            Target::Equations(e, _) => {
                linearize(&mut AdSystem::new((**e).clone()), 0.0, &e.initial_state())
            }
            Target::Plant(_) => Err(Error::input(
                "--plant",
                "linearize the closed loop (drop --plant)",
            )),
        }
    }

    /// The closed loop's linearization at the state `x` at time `t` (one entry per closed-loop
    /// state, [`dim`](Self::dim)); only a closed-loop target has such states. A sampled-data
    /// loop's `x` holds its period map's states (the others zero), `t` the nearest sample.
    pub fn linearize_at(&self, t: f64, x: &[f64]) -> Result<Linearization> {
        let sc = self.closed_loop_scenario()?;
        if sc.system.options.rate > 0.0 {
            let map = period_map(sc)?;
            let mut full = vec![0.0; map.closed_loop().dim()];
            for (&i, &v) in map.states().iter().zip(x) {
                full[i] = v;
            }
            let mut map = PeriodMap::new(map.closed_loop().clone(), &full)?;
            let k = (t / map.period()).round().max(0.0) as u64;
            return floquet(&mut map, k, &full);
        }
        linearize(
            &mut AdSystem::new(sc.continuous_closed_loop(ANALYSIS)?),
            t,
            x,
        )
    }

    /// The time and closed-loop state at the end of the scenario's run (the settled state,
    /// e.g. the contact equilibrium), to linearize at.
    pub fn end_state(&self) -> Result<(f64, Vec<f64>)> {
        let sc = self.closed_loop_scenario()?;
        let run = crate::scenario::simulate(sc, None, None)?;
        if sc.system.options.rate > 0.0 {
            let map = period_map(sc)?;
            let x = map.states().iter().map(|&i| run.final_state[i]).collect();
            return Ok((run.summary.t_end, x));
        }
        Ok((run.summary.t_end, run.final_state))
    }

    /// The scenario of a closed-loop target.
    fn closed_loop_scenario(&self) -> Result<&Scenario> {
        match self {
            Target::ClosedLoop(sc) => Ok(sc),
            _ => Err(Error::input(
                "target",
                "needs a closed-loop scenario (--scenario or --config)",
            )),
        }
    }
}

/// The period map of a sampled-data scenario's closed loop, its controller memory started at
/// the initial state.
fn period_map(sc: &Scenario) -> Result<PeriodMap> {
    let sys = sc.closed_loop(None)?;
    let x0 = sys.initial_state(&sc.initial_plant_state());
    PeriodMap::new(sys, &x0)
}

/// Settings that replace a [`Target`]'s defaults, as `muav lyapunov`'s flags and the Python
/// package's keywords give them (`None` and `false`: the default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OptionOverrides {
    /// End time (s).
    pub t_end: Option<f64>,
    /// Re-orthonormalisation interval (s).
    pub dt_qr: Option<f64>,
    /// Transient discarded (s, may be 0).
    pub transient: Option<f64>,
    /// Number of exponents.
    pub k: Option<usize>,
    /// Relative tolerance of the state.
    pub rtol: Option<f64>,
    /// Absolute tolerance of the state.
    pub atol: Option<f64>,
    /// Relative and absolute tolerance of the tangent vectors.
    pub tangent_rtol: Option<f64>,
    /// Tangent scheme (its own default tolerances, see [`Target::default_options_for`]).
    pub scheme: Option<TangentScheme>,
    /// Jacobian by central finite differences.
    pub finite_difference: bool,
    /// Attribution by Gram–Schmidt vectors instead of covariant Lyapunov vectors.
    pub no_clv: bool,
    /// Most points of the convergence history (≥ 1).
    pub history: Option<usize>,
    /// Integrate on after the vehicle leaves the flight envelope.
    pub through_lost_control: bool,
}

impl OptionOverrides {
    /// The options for `target` with these overrides; `name` turns a setting's name
    /// (`"t_end"`) into the one the user typed (`"--t-end"`) for error messages.
    pub fn apply(&self, target: &Target, name: &dyn Fn(&str) -> String) -> Result<LyapunovOptions> {
        let positive = |field: &str, v: Option<f64>, allow_zero: bool| match v {
            Some(x) if !x.is_finite() || x < 0.0 || (!allow_zero && x == 0.0) => Err(Error::input(
                &name(field),
                format!("must be a positive number (got {x})"),
            )),
            v => Ok(v),
        };
        // a positive relative tolerance the integrators can meet
        let tolerance = |field: &str, v: Option<f64>| {
            let v = positive(field, v, false)?;
            match v.and_then(crate::ode::rtol_problem) {
                Some(problem) => Err(Error::input(&name(field), problem)),
                None => Ok(v),
            }
        };
        let mut o = match self.scheme {
            Some(s) => target.default_options_for(s),
            None => target.default_options(),
        };
        if let Some(v) = positive("t_end", self.t_end, false)? {
            o.t_end = v;
        }
        if let Some(v) = positive("dt_qr", self.dt_qr, false)? {
            o.dt_qr = v;
        }
        if let Some(v) = positive("transient", self.transient, true)? {
            o.transient = v;
        }
        if let Some(v) = tolerance("rtol", self.rtol)? {
            o.rtol = v;
        }
        if let Some(v) = positive("atol", self.atol, false)? {
            o.atol = v;
        }
        if let Some(v) = tolerance("tangent_rtol", self.tangent_rtol)? {
            o.tangent_rtol = Some(v);
            o.tangent_atol = Some(v);
        }
        o.k = self.k;
        if self.finite_difference {
            o.jacobian = JacobianMethod::FiniteDifference;
        }
        if self.no_clv {
            o.clv = false;
        }
        match self.history {
            Some(0) => return Err(Error::input(&name("history"), "must be at least 1 (got 0)")),
            Some(h) => o.history_max = h,
            None => {}
        }
        if self.through_lost_control {
            o.stop_at_envelope = false;
        }
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_scheme_gets_its_own_tolerances() {
        let own = Target::Lorenz.default_options();
        assert_eq!(own.tangent_scheme, TangentScheme::Magnus);
        assert_eq!(
            Target::Lorenz.default_options_for(TangentScheme::Magnus),
            own
        );
        let aug = Target::Rossler.default_options_for(TangentScheme::Augmented);
        assert_eq!(aug.tangent_scheme, TangentScheme::Augmented);
        assert_eq!(aug.integrator, Integrator::Dop853);
        assert_eq!((aug.rtol, aug.tangent_rtol), (1e-8, None));
        assert_eq!(
            (aug.t_end, aug.transient, aug.dt_qr),
            (own.t_end, own.transient, own.dt_qr)
        );
        let sc = crate::scenario::builtin("lyapunov-hold").unwrap();
        let vehicle = Target::ClosedLoop(Box::new(sc));
        let v = vehicle.default_options_for(TangentScheme::Augmented);
        assert_eq!((v.rtol, v.tangent_rtol), (1e-6, None));
        assert_eq!(v.dt_qr, vehicle.default_options().dt_qr);
    }
}
