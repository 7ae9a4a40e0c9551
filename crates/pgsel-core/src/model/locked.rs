//! Moving locked joints: the same model with some joints off the chain held at other
//! values (a gripper's fingers set to a grasp's width), their links' frames re-placed.

use super::chain::Model;
use crate::error::{Error, Result};
use crate::math::{Real, UnitQuat, Vec3};
use crate::spatial::Se3;

impl Model {
    /// This model with the locked joints `values` (name, value) moved: each value is
    /// clamped into its joint's limits, mimic joints follow their leaders, and the frames
    /// of every link below a moved joint are re-placed. Only frames change (bodies,
    /// inertias and the chain do not), so the result serves geometry queries such as
    /// the collision world's; the dynamics keep the model's own inertias.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming a joint that is not a locked (non-mimic) joint of
    /// the model, or a non-finite value.
    pub fn with_locked_values(&self, values: &[(String, Real)]) -> Result<Model> {
        let mut new: Vec<Real> = self.locked.iter().map(|j| j.value).collect();
        for (name, v) in values {
            let i = self
                .locked
                .iter()
                .position(|j| &j.name == name && j.mimic_of.is_none())
                .ok_or_else(|| Error::InvalidArgument {
                    what: format!("joint '{name}'"),
                    message: "is not a locked joint of the model (off the chain, not a mimic)"
                        .into(),
                })?;
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("value of joint '{name}'"),
                });
            }
            let (lo, hi) = self.locked[i].limits;
            new[i] = v.clamp(lo, hi);
        }
        for (i, j) in self.locked.iter().enumerate() {
            if let Some(leader) = &j.mimic_of {
                if let Some(l) = self.locked.iter().position(|k| &k.name == leader) {
                    let (m, o) = j.mimic;
                    new[i] = m * new[l] + o;
                }
            }
        }
        let mut out = self.clone();
        // Parents before children, so that nested locked joints compose.
        let depth = |mut l: usize| {
            let mut d = 0;
            while let Some(p) = self.links[l].parent {
                d += 1;
                l = p;
            }
            d
        };
        let mut order: Vec<usize> = (0..self.locked.len()).collect();
        order.sort_by_key(|&i| depth(self.locked[i].child));
        for i in order {
            let j = &self.locked[i];
            let delta = new[i] - j.value;
            out.locked[i].value = new[i];
            if delta == 0.0 {
                continue;
            }
            let motion = if j.prismatic {
                Se3::from_translation(j.axis * delta)
            } else {
                Se3::from_quaternion(
                    Vec3::zeros(),
                    &UnitQuat::from_axis_angle(&nalgebra::Unit::new_normalize(j.axis), delta),
                )
            };
            let c = self.links[j.child].frame;
            let before = out.frames[c].placement;
            // K = P_c' · P_c⁻¹, applied to the child and everything below it.
            let k = before * motion * before.inverse();
            for l in 0..self.links.len() {
                if self.is_below(l, j.child) {
                    let f = self.links[l].frame;
                    out.frames[f].placement = k * out.frames[f].placement;
                }
            }
        }
        Ok(out)
    }

    /// Whether link `l` is `ancestor` or below it in the URDF tree.
    fn is_below(&self, mut l: usize, ancestor: usize) -> bool {
        loop {
            if l == ancestor {
                return true;
            }
            match self.links[l].parent {
                Some(p) => l = p,
                None => return false,
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use crate::model::Model;

    #[test]
    fn panda_fingers_open_along_their_axes() {
        let m = Model::panda();
        let frame = |m: &Model, name: &str| {
            let l = m.links.iter().position(|l| l.name == name).unwrap();
            m.frames[m.links[l].frame].placement
        };
        let open = m
            .with_locked_values(&[("panda_finger_joint1".into(), 0.03)])
            .unwrap();
        // Left finger +0.03 along the hand's y, the right (mimic, axis -y) the other way;
        // in the hand body's frame (link8 turned -45° about z) both stay on the y line.
        for (name, sign) in [("panda_leftfinger", 1.0), ("panda_rightfinger", -1.0)] {
            let d = frame(&open, name).trans - frame(&m, name).trans;
            assert!((d.norm() - 0.03).abs() < 1e-15, "{name}: {d}");
            let hand = frame(&m, "panda_hand");
            let local = hand.rot.transpose() * d;
            assert!((local.y - sign * 0.03).abs() < 1e-15, "{name}: {local}");
        }
        // The TCP does not move; clamping at the upper limit 0.04.
        assert_eq!(frame(&open, "panda_hand_tcp"), frame(&m, "panda_hand_tcp"));
        let wide = m
            .with_locked_values(&[("panda_finger_joint1".into(), 0.5)])
            .unwrap();
        let d = frame(&wide, "panda_leftfinger").trans - frame(&m, "panda_leftfinger").trans;
        assert!((d.norm() - 0.04).abs() < 1e-15);
        assert!(m
            .with_locked_values(&[("panda_joint1".into(), 0.1)])
            .is_err());
        assert!(m
            .with_locked_values(&[("panda_finger_joint2".into(), 0.1)])
            .is_err());
    }
}
