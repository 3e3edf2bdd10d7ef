//! The DOPRI5 integrator: the shared [`Integrator`] step loop with the Dormand–Prince 5(4)
//! stages of [`stages`](super::stages) (see the [module docs](super) for the method).

use super::integrator::Integrator;
use super::stages::Dopri5Stages;

/// The Dormand–Prince 5(4) integrator (Hairer's `dopri5`) with its 4th-order dense output
/// and event location, for systems of a fixed dimension.
pub type Dopri5 = Integrator<Dopri5Stages>;
