//! Lyapunov studies of the manipulating UAV (paper Sec. 3): the spectra of a scenario's closed
//! loop and of its open-loop plant, stability maps over two parameters (in parallel or in
//! cluster shards, and their merge), the linearization at one state, and the reports of each.
//!
//! This layer sits above [`scenario`](crate::scenario): it turns scenarios into systems for the
//! generic engine of [`lyapunov`](crate::lyapunov) ([`ClosedLoop`](crate::closed_loop::ClosedLoop)
//! and [`OpenLoop`] as [`GenericRhs`](crate::lyapunov::GenericRhs)), chooses the vehicle's
//! default settings ([`default_vehicle_options`]) and writes the results with
//! [`output`](crate::output).
//!
//! ```
//! use muav::analysis::Target;
//! let target = Target::ClosedLoop(Box::new(muav::scenario::builtin("lyapunov-hold")?));
//! let options = muav::lyapunov::LyapunovOptions { t_end: 2.0, ..target.default_options() };
//! let s = target.spectrum(&options, &mut |_| Ok(()))?;
//! assert!(s.exponents[0] < 0.0); // the hover is stable
//! # Ok::<(), muav::error::Error>(())
//! ```
mod linearize;
mod period_map;
mod period_spectrum;
mod report;
pub mod sweep;
mod target;
mod vehicle;

pub use linearize::{Floquet, Linearization, floquet, linearize};
pub use period_map::{MAX_SUBSTEP, PeriodMap};
pub use period_spectrum::period_map_spectrum;
pub use report::{SpectrumReport, exponent_index_of_state, write_spectrum};
pub use target::{OptionOverrides, Target};
pub use vehicle::{OpenLoop, OpenLoopWorkspace, default_vehicle_options};
