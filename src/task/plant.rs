//! The plant alone under commanded rotor thrusts and joint torques (actuator mode), through
//! the one plant right-hand side ([`crate::plant::Plant::derivative`]).

use crate::closed_loop::ClosedLoop;
use crate::error::Result;
use crate::plant::{PlantWorkspace, RotorInput};

/// Buffers of [`plant_rhs`].
#[derive(Clone, Debug)]
pub struct PlantBuffers {
    /// The plant's workspace.
    pub plant: PlantWorkspace<f64>,
}

impl PlantBuffers {
    /// Buffers for the plant of `sys`.
    pub fn new(sys: &ClosedLoop) -> Self {
        Self {
            plant: PlantWorkspace::new(sys.plant()),
        }
    }
}

/// The force-sensor reading f (N) at plant state `x`: the wall's normal force on the tip.
pub fn contact_force(sys: &ClosedLoop, b: &mut PlantBuffers, x: &[f64]) -> f64 {
    let n = sys.model().n_state();
    sys.plant()
        .observe(&x[..n], &mut b.plant)
        .map_or(0.0, |o| o.contact.f)
}

/// The plant state derivative with rotor thrusts `thrusts` (N, one per rotor) and joint
/// torques `torques`; returns the measured contact force f (N). The task's plant has no motor
/// lag (the thrusts act at once).
pub fn plant_rhs(
    sys: &ClosedLoop,
    b: &mut PlantBuffers,
    thrusts: &[f64],
    torques: &[f64],
    x: &[f64],
    dx: &mut [f64],
) -> Result<f64> {
    let plant = sys.plant();
    let obs = plant.observe(x, &mut b.plant)?;
    let rotors = RotorInput::Thrusts(thrusts);
    plant.derivative(x, &[], &obs, rotors, torques, &mut b.plant, dx, &mut [])?;
    Ok(obs.contact.f)
}
