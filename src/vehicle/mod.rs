//! The multirotor: rotors, the paper's eq. (4) mixer, wrench allocation with saturation and
//! the optional motor lag.
//!
//! Rotor `i` at body position `r_i` with unit axis `a_i` pushes `F_i = k_T w_i²` along `a_i`
//! and twists the body by `s_i k_Q w_i² a_i` ([`Spin::reaction_sign`] `s_i`). The body wrench
//! `[U1, tau_x, tau_y, tau_z]` (thrust along body z, torque about the centre of mass) is
//! `B F` with the allocation matrix `B` of [`RotorSet`]; for the paper's "+" quad this is
//! eq. (4) with `tau_x = L·U2`, `tau_y = L·U3`, `tau_z = (k_Q/k_T)·U4`. The full 6×n
//! allocation (body force and torque) serves fully actuated layouts such as
//! [`RotorSet::hexa_tilted`] (`wrench_allocation.rs`).
//!
//! Everything on the closed-loop right-hand side is generic over [`crate::scalar::Scalar`]
//! so that the Lyapunov analysis can differentiate it with dual numbers.

mod allocation;
mod file;
pub mod mixer;
mod motor_lag;
mod rotor;
mod rotor_set;
mod wrench_allocation;

pub use allocation::{Allocation, ProducedWrench};
pub use file::{ROTORS_DOCS, RotorEntry, RotorsSpec};
pub use rotor::{Aero, Rotor, Spin};
pub use rotor_set::{DEFAULT_W_MAX, MAX_ROTORS, PAPER_ARM_LENGTH, PAPER_K_Q, PAPER_K_T, RotorSet};
pub use wrench_allocation::WrenchAllocation;
