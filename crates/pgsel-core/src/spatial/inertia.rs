use crate::math::{skew, Mat3, Matrix6, Real, Vec3};

use super::motion::{Force, Motion};
use super::se3::Se3;

/// A rigid body's spatial inertia in some frame: its mass, its centre of mass and its
/// rotational inertia about the centre of mass, both expressed in that frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: Real,
    /// Centre of mass.
    pub com: Vec3,
    /// Rotational inertia about the centre of mass (kg m²), symmetric.
    pub inertia_com: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The massless body.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia_com: Mat3::zeros(),
        }
    }

    /// From mass, centre of mass and the inertia about it.
    pub fn new(mass: Real, com: Vec3, inertia_com: Mat3) -> Self {
        Self {
            mass,
            com,
            inertia_com,
        }
    }

    /// A point mass.
    pub fn point_mass(mass: Real, at: Vec3) -> Self {
        Self::new(mass, at, Mat3::zeros())
    }

    /// The same body expressed in frame `a`, given in frame `b`, with `m = a_M_b`.
    pub fn transformed(&self, m: &Se3) -> Inertia {
        Inertia {
            mass: self.mass,
            com: m.act_point(&self.com),
            inertia_com: m.rot * self.inertia_com * m.rot.transpose(),
        }
    }

    /// The rigid union of two bodies expressed in the same frame.
    pub fn add(&self, o: &Inertia) -> Inertia {
        let mass = self.mass + o.mass;
        if mass <= 0.0 {
            return Inertia {
                mass: 0.0,
                com: Vec3::zeros(),
                inertia_com: self.inertia_com + o.inertia_com,
            };
        }
        let com = (self.com * self.mass + o.com * o.mass) / mass;
        let d1 = self.com - com;
        let d2 = o.com - com;
        let par = |m: Real, d: &Vec3| (Mat3::identity() * d.norm_squared() - d * d.transpose()) * m;
        Inertia {
            mass,
            com,
            inertia_com: self.inertia_com + o.inertia_com + par(self.mass, &d1) + par(o.mass, &d2),
        }
    }

    /// Rotational inertia about the frame origin.
    pub fn inertia_origin(&self) -> Mat3 {
        let c = self.com;
        self.inertia_com + (Mat3::identity() * c.norm_squared() - c * c.transpose()) * self.mass
    }

    /// The 6×6 spatial inertia matrix acting on `[v; w]`.
    pub fn matrix(&self) -> Matrix6 {
        let h = skew(&self.com) * self.mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Mat3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_origin());
        m
    }

    /// The compact form used by the algorithms.
    pub fn to_origin_form(&self) -> OriginInertia {
        OriginInertia {
            mass: self.mass,
            h: self.com * self.mass,
            i_o: self.inertia_origin(),
        }
    }

    /// `I · v`, the momentum of the body moving with `v`.
    pub fn apply(&self, v: &Motion) -> Force {
        self.to_origin_form().apply(v)
    }
}

/// The smallest eigenvalue of a symmetric rotational inertia when it is negative beyond
/// round-off (`-1e-12` relative to its largest entry, at least 1), i.e. when the tensor is
/// not positive semi-definite; `None` when it is.
pub(crate) fn psd_defect(i: &Mat3) -> Option<Real> {
    let scale = i.abs().max().max(1.0);
    let e = i.symmetric_eigenvalues().min();
    (e < -1e-12 * scale).then_some(e)
}

/// Spatial inertia as `(m, h = m c, I_o)` with `I_o` the rotational inertia about the
/// frame origin: what RNEA and CRBA add up and apply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OriginInertia {
    /// Mass.
    pub mass: Real,
    /// First mass moment `m c`.
    pub h: Vec3,
    /// Rotational inertia about the origin.
    pub i_o: Mat3,
}

impl Default for OriginInertia {
    fn default() -> Self {
        Self {
            mass: 0.0,
            h: Vec3::zeros(),
            i_o: Mat3::zeros(),
        }
    }
}

impl OriginInertia {
    /// `I · v`.
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            lin: v.lin * self.mass - crate::math::cross(&self.h, &v.ang),
            ang: crate::math::mat_vec(&self.i_o, &v.ang) + crate::math::cross(&self.h, &v.lin),
        }
    }

    /// Sum of two inertias in the same frame.
    #[inline]
    pub fn add_assign(&mut self, o: &OriginInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }

    /// Expressed in frame `a`, given in frame `b`, with `m = a_M_b`.
    #[inline]
    pub fn transformed(&self, m: &Se3) -> OriginInertia {
        // I_o about a's origin: rotate, then shift by t with the parallel-axis rule
        // written in terms of h (no division by m, so massless bodies are fine).
        let r = &m.rot;
        let t = &m.trans;
        let h_r = r * self.h;
        let i_r = r * self.i_o * r.transpose();
        // I_a = I_r - [t]x[h_r]x - [h_r]x[t]x - m [t]x[t]x
        let tx = skew(t);
        let hx = skew(&h_r);
        OriginInertia {
            mass: self.mass,
            h: h_r + t * self.mass,
            i_o: i_r - tx * hx - hx * tx - tx * tx * self.mass,
        }
    }
}
