//! The pendulum plant: parameters, state, equation of motion, energy, kinematics,
//! linearisation and the Taylor-approximated plant.
//!
//! Equation of motion (reference manual ch. 5, `PendulumPlant.forward_dynamics`):
//!
//! ```text
//! I·θ̈ = τ − m·g·l·sin θ − b·θ̇ − sign(θ̇)·F_c          sign(0) = 0
//! ```
//!
//! with θ = 0 hanging down and θ = π upright. The reference's plant clips τ to its τmax first
//! ([`ReferencePlant`]); the controllers' and the motor loop's limit is `actuator::TorqueLimit`.
//! Everything here is pure, `f64`, allocation free.

pub mod angle;
pub mod dynamics;
pub mod energy;
pub mod integrate;
pub mod kinematics;
pub mod linearize;
pub mod params;
pub mod reference_plant;
pub mod state;
pub mod taylor;

pub use angle::wrap_pi;
pub use dynamics::{forward_dynamics, inverse_dynamics, rhs};
pub use energy::{kinetic_energy_j, potential_energy_j, total_energy_j};
pub use integrate::Scheme;
pub use kinematics::{forward_kinematics, inverse_kinematics};
pub use linearize::linearize;
pub use params::PendulumParams;
pub use reference_plant::ReferencePlant;
pub use state::{State, StateDerivative};
pub use taylor::TaylorPlant;
