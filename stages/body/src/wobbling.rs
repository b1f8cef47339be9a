//! Wobbling masses (soft tissue): a point mass on three prismatic joints
//! (x, y, z of its host segment) held by linear spring–dampers. With mass m,
//! undamped natural frequency f_n and damping rate σ (the free oscillation's
//! envelope decays as e^{−σt}), k = m(2πf_n)² and c = 2mσ; the free
//! oscillation then rings at √((2πf_n)² − σ²). McLean et al. 2008: 90 % of the pelvis
//! mass, f_n = 15 Hz, σ = 30 s⁻¹.

use crate::model::{JointKind, Model, ModelError};
use crate::spatial::{Inertia, M3, Se3, V3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wobble {
    /// Indices of the x, y, z prismatic joints in the model.
    pub joints: [usize; 3],
    pub stiffness: f64,
    pub damping: f64,
}

/// Add a wobbling mass to `host` at `position` (host frame). The host keeps
/// the rest of its mass; returns the spring–damper to apply each step.
pub fn add_wobbling_mass(
    model: &mut Model,
    name: &str,
    host: usize,
    position: V3,
    mass: f64,
    natural_frequency_hz: f64,
    damping_rate: f64,
) -> Result<Wobble, ModelError> {
    if !(mass > 0.0 && natural_frequency_hz > 0.0 && damping_rate >= 0.0) {
        return Err(ModelError::Body {
            body: name.into(),
            message: format!("wobbling mass {mass} kg, {natural_frequency_hz} Hz, {damping_rate} 1/s: expected positive values"),
        });
    }
    let place = Se3::new(M3::identity(), position);
    let jx = model.add_joint(&format!("{name}_x"), JointKind::Prismatic { axis: V3::x() }, Some(host), place, Inertia::zero())?;
    let jy = model.add_joint(&format!("{name}_y"), JointKind::Prismatic { axis: V3::y() }, Some(jx), Se3::identity(), Inertia::zero())?;
    // A small rotational inertia keeps the point mass's frame well defined.
    let r2 = 1e-6;
    let inertia = Inertia { mass, com: V3::zeros(), rot_inertia: M3::identity() * (mass * r2) };
    let jz = model.add_joint(&format!("{name}_z"), JointKind::Prismatic { axis: V3::z() }, Some(jy), Se3::identity(), inertia)?;
    let w = 2.0 * std::f64::consts::PI * natural_frequency_hz;
    Ok(Wobble { joints: [jx, jy, jz], stiffness: mass * w * w, damping: 2.0 * mass * damping_rate })
}

impl Wobble {
    /// Add the spring–damper generalized forces to `tau`.
    pub fn apply(&self, model: &Model, q: &[f64], v: &[f64], tau: &mut [f64]) {
        for &j in &self.joints {
            let (iq, iv) = (model.joints[j].idx_q, model.joints[j].idx_v);
            tau[iv] -= self.stiffness * q[iq] + self.damping * v[iv];
        }
    }
}
