//! Spatial algebra (Featherstone 2008, ch. 2) in Pinocchio's conventions:
//! motion and force vectors as [linear; angular], rigid transforms M = (R, p)
//! mapping coordinates of a child frame into its parent (x_parent = R·x + p).

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

pub type V3 = Vector3<f64>;
pub type M3 = Matrix3<f64>;

/// A spatial motion (twist): linear velocity of the frame origin and
/// angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub lin: V3,
    pub ang: V3,
}

/// A spatial force (wrench): force and moment about the frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    pub lin: V3,
    pub ang: V3,
}

impl Motion {
    pub fn new(lin: V3, ang: V3) -> Self {
        Motion { lin, ang }
    }
    pub fn zero() -> Self {
        Motion::default()
    }
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z)
    }
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Motion { lin: V3::new(v[0], v[1], v[2]), ang: V3::new(v[3], v[4], v[5]) }
    }
    /// Motion cross product m × n.
    pub fn cross(&self, n: &Motion) -> Motion {
        Motion { lin: self.ang.cross(&n.lin) + self.lin.cross(&n.ang), ang: self.ang.cross(&n.ang) }
    }
    /// Dual cross product m ×* f.
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { lin: self.ang.cross(&f.lin), ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin) }
    }
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    fn add(self, o: Motion) -> Motion {
        Motion { lin: self.lin + o.lin, ang: self.ang + o.ang }
    }
}
impl std::ops::Sub for Motion {
    type Output = Motion;
    fn sub(self, o: Motion) -> Motion {
        Motion { lin: self.lin - o.lin, ang: self.ang - o.ang }
    }
}
impl std::ops::Mul<f64> for Motion {
    type Output = Motion;
    fn mul(self, s: f64) -> Motion {
        Motion { lin: self.lin * s, ang: self.ang * s }
    }
}

impl Force {
    pub fn zero() -> Self {
        Force::default()
    }
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z)
    }
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Force { lin: V3::new(v[0], v[1], v[2]), ang: V3::new(v[3], v[4], v[5]) }
    }
}
impl std::ops::Add for Force {
    type Output = Force;
    fn add(self, o: Force) -> Force {
        Force { lin: self.lin + o.lin, ang: self.ang + o.ang }
    }
}
impl std::ops::Sub for Force {
    type Output = Force;
    fn sub(self, o: Force) -> Force {
        Force { lin: self.lin - o.lin, ang: self.ang - o.ang }
    }
}
impl std::ops::AddAssign for Force {
    fn add_assign(&mut self, o: Force) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

/// A rigid transform: child coordinates to parent (x_p = R·x_c + p).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3 {
    pub rot: M3,
    pub pos: V3,
}

impl Default for Se3 {
    fn default() -> Self {
        Se3::identity()
    }
}

pub fn skew(v: &V3) -> M3 {
    M3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Se3 {
    pub fn identity() -> Self {
        Se3 { rot: M3::identity(), pos: V3::zeros() }
    }
    pub fn new(rot: M3, pos: V3) -> Self {
        Se3 { rot, pos }
    }
    /// URDF's fixed-axis roll–pitch–yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll).
    pub fn from_xyz_rpy(xyz: V3, rpy: V3) -> Self {
        let r = UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z).to_rotation_matrix().into_inner();
        Se3 { rot: r, pos: xyz }
    }
    pub fn compose(&self, o: &Se3) -> Se3 {
        Se3 { rot: self.rot * o.rot, pos: self.rot * o.pos + self.pos }
    }
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3 { rot: rt, pos: -(rt * self.pos) }
    }
    pub fn transform_point(&self, x: &V3) -> V3 {
        self.rot * x + self.pos
    }
    /// A child-frame motion in the parent frame.
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion { lin: self.rot * m.lin + self.pos.cross(&ang), ang }
    }
    /// A parent-frame motion in the child frame.
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rot.transpose();
        Motion { lin: rt * (m.lin - self.pos.cross(&m.ang)), ang: rt * m.ang }
    }
    /// A child-frame force in the parent frame.
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force { lin, ang: self.rot * f.ang + self.pos.cross(&lin) }
    }
    /// A parent-frame force in the child frame.
    pub fn act_inv_force(&self, f: &Force) -> Force {
        let rt = self.rot.transpose();
        Force { lin: rt * f.lin, ang: rt * (f.ang - self.pos.cross(&f.lin)) }
    }
    /// 6×6 matrix of `act_motion`: [R, [p]×R; 0, R].
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let pr = skew(&self.pos) * self.rot;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&pr);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x
    }
}

/// A rigid body's spatial inertia: mass, centre of mass and rotational
/// inertia about the centre of mass, in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    pub mass: f64,
    pub com: V3,
    pub rot_inertia: M3,
}

impl Default for Inertia {
    fn default() -> Self {
        Inertia::zero()
    }
}

impl Inertia {
    pub fn zero() -> Self {
        Inertia { mass: 0.0, com: V3::zeros(), rot_inertia: M3::zeros() }
    }
    /// I·m: momentum of the body moving with m.
    pub fn apply(&self, m: &Motion) -> Force {
        let lin = (m.lin - self.com.cross(&m.ang)) * self.mass;
        Force { lin, ang: self.rot_inertia * m.ang + self.com.cross(&lin) }
    }
    /// This inertia seen from the parent frame of `x`.
    pub fn transformed(&self, x: &Se3) -> Inertia {
        Inertia { mass: self.mass, com: x.transform_point(&self.com), rot_inertia: x.rot * self.rot_inertia * x.rot.transpose() }
    }
    /// The sum of two inertias in one frame.
    pub fn add(&self, o: &Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia { mass: 0.0, com: V3::zeros(), rot_inertia: self.rot_inertia + o.rot_inertia };
        }
        let c = (self.com * self.mass + o.com * o.mass) / m;
        let shift = |i: &Inertia| {
            let d = i.com - c;
            i.rot_inertia + (M3::identity() * d.norm_squared() - d * d.transpose()) * i.mass
        };
        Inertia { mass: m, com: c, rot_inertia: shift(self) + shift(o) }
    }
    /// The 6×6 matrix ([linear; angular] ordering).
    pub fn matrix(&self) -> Matrix6<f64> {
        let c = skew(&self.com);
        let mut i = Matrix6::zeros();
        i.fixed_view_mut::<3, 3>(0, 0).copy_from(&(M3::identity() * self.mass));
        i.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c * self.mass));
        i.fixed_view_mut::<3, 3>(3, 0).copy_from(&(c * self.mass));
        i.fixed_view_mut::<3, 3>(3, 3).copy_from(&(self.rot_inertia - c * c * self.mass));
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_are_consistent() {
        let x = Se3::from_xyz_rpy(V3::new(0.1, -0.2, 0.3), V3::new(0.4, -0.5, 0.6));
        let m = Motion::new(V3::new(1.0, 2.0, 3.0), V3::new(-0.5, 0.2, 0.9));
        let f = Force { lin: V3::new(0.3, -1.0, 2.0), ang: V3::new(0.7, 0.1, -0.4) };
        // Power is frame-invariant.
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-13);
        let back = x.act_inv_motion(&x.act_motion(&m));
        assert!((back.lin - m.lin).norm() < 1e-14 && (back.ang - m.ang).norm() < 1e-14);
        assert!((x.motion_matrix() * m.to_vector() - x.act_motion(&m).to_vector()).norm() < 1e-13);
        let inertia =
            Inertia { mass: 2.0, com: V3::new(0.1, 0.2, -0.1), rot_inertia: M3::new(0.3, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.1) };
        assert!((inertia.matrix() * m.to_vector() - inertia.apply(&m).to_vector()).norm() < 1e-13);
        // Transforming the inertia commutes with transforming the motion.
        let moved = inertia.transformed(&x);
        let lhs = moved.apply(&x.act_motion(&m));
        let rhs = x.act_force(&inertia.apply(&m));
        assert!((lhs.to_vector() - rhs.to_vector()).norm() < 1e-12);
    }
}
