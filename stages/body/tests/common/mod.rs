//! The falling block the contact tests share.

use stance_body::contact::ContactParameters;
use stance_body::model::{JointKind, Model};
use stance_body::spatial::{Inertia, M3, Se3, V3};
use stance_body::system::{ContactPoint, SystemModel};

/// A free rigid block of `mass` (kg), inertia diag(0.05, 0.08, 0.1) kg m².
pub fn block(mass: f64) -> Model {
    let mut m = Model::new(V3::new(0.0, 0.0, -9.81));
    let i = Inertia { mass, com: V3::zeros(), rot_inertia: M3::from_diagonal(&V3::new(0.05, 0.08, 0.1)) };
    m.add_joint("block", JointKind::Free, None, Se3::identity(), i).unwrap();
    m
}

/// The block on four contacts at the corners of its 20 × 10 cm base, 5 cm
/// below its centre: k = 2e6 N/m^1.5, c = 5 s/m, μ = 0.8, and friction
/// regularised at `slip_velocity` (m/s).
pub fn block_on_corners(mass: f64, slip_velocity: f64) -> SystemModel {
    let mut sys = SystemModel::new(block(mass));
    for (x, y) in [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)] {
        sys.contacts.push(ContactPoint { body: 0, point: V3::new(x, y, -0.05) });
    }
    sys.contact = ContactParameters { stiffness: 2.0e6, exponent: 1.5, damping: 5.0, friction: 0.8, slip_velocity };
    sys
}
