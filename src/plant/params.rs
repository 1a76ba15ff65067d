//! Physical parameters of the pendulum (point mass on a massless rod, `docs/reference.md#parameters`).
//!
//! Only physics lives here: the actuator's torque limit is `actuator::TorqueLimit` (the
//! controllers' and the loop's clamp), and the reference model's own clip is
//! [`super::ReferencePlant`].

use serde::Serialize;

/// The parameters of the pendulum plant, resolved (inertia already defaulted to m·l²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PendulumParams {
    /// Point mass at the tip, kg.
    pub mass_kg: f64,
    /// Distance of the mass from the axis, m.
    pub length_m: f64,
    /// Viscous friction coefficient b, N·m·s/rad.
    pub damping_nms: f64,
    /// Coulomb friction torque F_c, N·m.
    pub coulomb_nm: f64,
    /// Gravitational acceleration, m/s² (positive downwards).
    pub gravity_m_s2: f64,
    /// Moment of inertia about the axis, kg·m² (reference default: m·l²).
    pub inertia_kgm2: f64,
}

impl PendulumParams {
    /// Build parameters; `inertia_kgm2 = None` means the point-mass inertia m·l².
    pub fn new(
        mass_kg: f64,
        length_m: f64,
        damping_nms: f64,
        coulomb_nm: f64,
        gravity_m_s2: f64,
        inertia_kgm2: Option<f64>,
    ) -> Self {
        Self {
            mass_kg,
            length_m,
            damping_nms,
            coulomb_nm,
            gravity_m_s2,
            inertia_kgm2: inertia_kgm2.unwrap_or(mass_kg * length_m * length_m),
        }
    }

    /// The setup of the reference's controller benchmark (`benchmark_controller.py`,
    /// `docs/reference.md#benchmark-setup`):
    /// m 0.57288 kg, l 0.5 m, b 0.10, F_c 0, g 9.81, I = m·l² (its τmax 2.5 N·m is
    /// [`super::ReferencePlant::reference_benchmark`]'s and the controllers' limit).
    pub fn reference_benchmark() -> Self {
        Self::new(0.57288, 0.5, 0.10, 0.0, 9.81, None)
    }

    /// The gravity torque amplitude m·g·l, N·m.
    #[inline]
    pub fn mgl(&self) -> f64 {
        self.mass_kg * self.gravity_m_s2 * self.length_m
    }
}
