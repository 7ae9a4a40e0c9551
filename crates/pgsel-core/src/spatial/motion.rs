use crate::math::{cross, mat_t_vec, mat_vec, Vec3, Vector6};

use super::se3::Se3;

/// A spatial motion vector (twist or spatial acceleration) `(v, w)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Linear part: the velocity of the point at the frame origin.
    pub lin: Vec3,
    /// Angular part.
    pub ang: Vec3,
}

/// A spatial force vector (wrench) `(f, n)`, the moment taken about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Force.
    pub lin: Vec3,
    /// Moment about the origin.
    pub ang: Vec3,
}

impl Motion {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self {
            lin: Vec3::zeros(),
            ang: Vec3::zeros(),
        }
    }
    /// From its parts.
    #[inline]
    pub fn new(lin: Vec3, ang: Vec3) -> Self {
        Self { lin, ang }
    }
    /// Motion cross product `self ×ₘ m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            lin: cross(&self.ang, &m.lin) + cross(&self.lin, &m.ang),
            ang: cross(&self.ang, &m.ang),
        }
    }
    /// Force cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: cross(&self.ang, &f.lin),
            ang: cross(&self.ang, &f.ang) + cross(&self.lin, &f.lin),
        }
    }
    /// Re-express a motion given in frame `b` in frame `a`, with `m = a_M_b`.
    #[inline]
    pub fn act(&self, m: &Se3) -> Motion {
        let ang = mat_vec(&m.rot, &self.ang);
        Motion {
            lin: mat_vec(&m.rot, &self.lin) + cross(&m.trans, &ang),
            ang,
        }
    }
    /// Re-express a motion given in frame `a` in frame `b`, with `m = a_M_b`.
    #[inline]
    pub fn inv_act(&self, m: &Se3) -> Motion {
        Motion {
            lin: mat_t_vec(&m.rot, &(self.lin - cross(&m.trans, &self.ang))),
            ang: mat_t_vec(&m.rot, &self.ang),
        }
    }
    /// The pairing `⟨m, f⟩` (power).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
    /// As a 6-vector `[lin; ang]`.
    pub fn to_vector(&self) -> Vector6 {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl std::ops::Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }
}

impl Force {
    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Self {
            lin: Vec3::zeros(),
            ang: Vec3::zeros(),
        }
    }
    /// Re-express a force given in frame `b` in frame `a`, with `m = a_M_b`.
    #[inline]
    pub fn act(&self, m: &Se3) -> Force {
        let lin = mat_vec(&m.rot, &self.lin);
        Force {
            lin,
            ang: mat_vec(&m.rot, &self.ang) + cross(&m.trans, &lin),
        }
    }
    /// As a 6-vector `[lin; ang]`.
    pub fn to_vector(&self) -> Vector6 {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl std::ops::Mul<f64> for Force {
    type Output = Force;
    #[inline]
    fn mul(self, s: f64) -> Force {
        Force {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}
