//! The object's trajectory (`docs/method.md#trajectory-resampling`): keyframes, the validated
//! [`Trajectory`], uniform resampling with the `linear` or `min_jerk` time law, eq. (1)
//! `T_WG = T_WC · T_CG`, and the finite differences used for joint velocities and
//! accelerations.
use serde::{Deserialize, Serialize};

use crate::math::{Real, UnitQuat, Vec3};
use crate::spatial::Se3;

/// Time law inside each keyframe segment.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// Linear in the segment's normalised time.
    #[default]
    Linear,
    /// `10s³ - 15s⁴ + 6s⁵`: at rest at every keyframe.
    MinJerk,
}

/// A keyframe `T_WC(t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keyframe {
    /// Time (s).
    pub t: Real,
    /// `T_WC(t)`.
    pub pose: Se3,
}

/// A validated object trajectory: at least two keyframes with strictly increasing finite
/// times, a step `dt > 0` that gives at least 3 samples, and a time law. A [`crate::grasp::Scene`]
/// carries one; [`Trajectory::resample`] cannot fail.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    keyframes: Vec<Keyframe>,
    dt: Real,
    profile: Profile,
}

impl Trajectory {
    /// Validate keyframes, the resampling step and the time law.
    ///
    /// # Errors
    /// [`crate::Error::InvalidArgument`] when fewer than 2 keyframes, times not finite or
    /// not strictly increasing, a non-positive `dt` or fewer than 3 samples.
    pub fn new(keyframes: Vec<Keyframe>, dt: Real, profile: Profile) -> crate::Result<Self> {
        let bad = |m: String| crate::Error::InvalidArgument {
            what: "trajectory".into(),
            message: m,
        };
        if keyframes.len() < 2 {
            return Err(bad("needs at least 2 keyframes".into()));
        }
        if keyframes.iter().any(|k| !k.t.is_finite())
            || keyframes
                .windows(2)
                .any(|w| w[1].t.partial_cmp(&w[0].t) != Some(std::cmp::Ordering::Greater))
        {
            return Err(bad(
                "keyframe times must be finite and strictly increasing".into()
            ));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(bad(format!("dt must be finite and > 0, got {dt}")));
        }
        let n = sample_count(keyframes[0].t, keyframes[keyframes.len() - 1].t, dt);
        if n < 3 {
            return Err(bad(format!("{n} samples; at least 3 are needed")));
        }
        Ok(Self {
            keyframes,
            dt,
            profile,
        })
    }

    /// The keyframes.
    pub fn keyframes(&self) -> &[Keyframe] {
        &self.keyframes
    }

    /// The resampling step asked for (the effective one is [`ObjectTrajectory::dt`]).
    pub fn dt(&self) -> Real {
        self.dt
    }

    /// The time law.
    pub fn profile(&self) -> Profile {
        self.profile
    }

    /// The number of samples `N` of the uniform grid.
    pub fn sample_count(&self) -> usize {
        sample_count(
            self.keyframes[0].t,
            self.keyframes[self.keyframes.len() - 1].t,
            self.dt,
        )
    }

    /// Resample on the uniform grid (`docs/method.md#trajectory-resampling`).
    pub fn resample(&self) -> ObjectTrajectory {
        resample_valid(&self.keyframes, self.dt, self.profile)
    }
}

/// `N = floor((t_last - t_0)/dt + 0.5) + 1` (`docs/method.md#trajectory-resampling`).
///
/// ```
/// use pgsel_core::grasp::trajectory::sample_count;
/// assert_eq!(sample_count(0.0, 2.0, 0.02), 101);
/// assert_eq!(sample_count(-9.3e18, 1.5, 0.1), usize::MAX);
/// ```
pub fn sample_count(t0: Real, t_last: Real, dt: Real) -> usize {
    let x = ((t_last - t0) / dt + 0.5).floor();
    if x.is_finite() && x >= 0.0 {
        // Saturating: a span of 1e19 steps is usize::MAX samples, not an overflow.
        (x as usize).saturating_add(1)
    } else {
        0
    }
}

/// The resampled object trajectory `T_WC(t_k)` on the uniform grid.
#[derive(Clone, Debug)]
pub struct ObjectTrajectory {
    /// Sample times.
    pub t: Vec<Real>,
    /// `T_WC(t_k)`.
    pub poses: Vec<Se3>,
    /// The effective step `dt' = (t_last - t_0)/(N-1)`.
    pub dt: Real,
}

impl ObjectTrajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// CoM velocities `pd_k` by the finite-difference rule of `qd_k`.
    pub fn com_velocities(&self) -> Vec<Vec3> {
        let p: Vec<Vec3> = self.poses.iter().map(|x| x.trans).collect();
        let mut out = vec![Vec3::zeros(); p.len()];
        central_first_difference(&p, self.dt, &mut out);
        out
    }
}

/// Shortest-arc slerp from `a` to `b` at `s` in `[0, 1]`.
pub fn slerp(a: &UnitQuat, b: &UnitQuat, s: Real) -> UnitQuat {
    let qa = a.quaternion().coords;
    let mut qb = b.quaternion().coords;
    let mut d = qa.dot(&qb);
    if d < 0.0 {
        qb = -qb;
        d = -d;
    }
    let v = if d > 1.0 - 1e-12 {
        qa * (1.0 - s) + qb * s
    } else {
        let th = d.min(1.0).acos();
        let st = th.sin();
        qa * (((1.0 - s) * th).sin() / st) + qb * ((s * th).sin() / st)
    };
    UnitQuat::new_normalize(nalgebra::Quaternion::from(v))
}

fn resample_valid(keyframes: &[Keyframe], dt: Real, profile: Profile) -> ObjectTrajectory {
    let t0 = keyframes[0].t;
    let t1 = keyframes[keyframes.len() - 1].t;
    let n = sample_count(t0, t1, dt);
    let dte = (t1 - t0) / (n - 1) as Real;
    let quats: Vec<UnitQuat> = keyframes.iter().map(|k| k.pose.quaternion()).collect();
    let mut t = Vec::with_capacity(n);
    let mut poses = Vec::with_capacity(n);
    let mut seg = 0usize;
    for k in 0..n {
        let tk = if k == n - 1 { t1 } else { t0 + k as Real * dte };
        while seg + 2 < keyframes.len() && tk > keyframes[seg + 1].t {
            seg += 1;
        }
        let (a, b) = (&keyframes[seg], &keyframes[seg + 1]);
        let s = ((tk - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
        let s = match profile {
            Profile::Linear => s,
            Profile::MinJerk => s * s * s * (10.0 - 15.0 * s + 6.0 * s * s),
        };
        let p = a.pose.trans * (1.0 - s) + b.pose.trans * s;
        let r = slerp(&quats[seg], &quats[seg + 1], s);
        t.push(tk);
        poses.push(Se3::from_quaternion(p, &r));
    }
    ObjectTrajectory { t, poses, dt: dte }
}

/// Eq. (1): `T_WG(t_k) = T_WC(t_k) · T_CG`, into `out` (resized to the trajectory).
pub fn hand_targets(object: &ObjectTrajectory, t_cg: &Se3, out: &mut Vec<Se3>) {
    out.clear();
    out.extend(object.poses.iter().map(|p| p.mul(t_cg)));
}

/// Trait for the vector types the finite differences run over.
pub trait FdValue:
    Copy
    + std::ops::Sub<Output = Self>
    + std::ops::Add<Output = Self>
    + std::ops::Mul<Real, Output = Self>
{
}
impl FdValue for Real {}
impl FdValue for Vec3 {}

/// `x'_k = (x_{k+1} - x_{k-1}) / (2 dt)`, one-sided at both ends
/// (`docs/method.md#finite-differences`).
pub fn central_first_difference<T: FdValue>(x: &[T], dt: Real, out: &mut [T]) {
    let n = x.len();
    if n < 2 {
        return;
    }
    out[0] = (x[1] - x[0]) * (1.0 / dt);
    out[n - 1] = (x[n - 1] - x[n - 2]) * (1.0 / dt);
    for k in 1..n - 1 {
        out[k] = (x[k + 1] - x[k - 1]) * (0.5 / dt);
    }
}

/// Joint velocities and accelerations of a sampled joint trajectory (rows = samples):
/// `qd` as [`central_first_difference`], `qdd_k = (q_{k+1} - 2 q_k + q_{k-1}) / dt²` with
/// `qdd_0 = qdd_1`, `qdd_{N-1} = qdd_{N-2}`. `q` needs at least 3 rows; `qd` and `qdd`
/// must have the same shape as `q`.
pub fn joint_differences(q: &[Vec<Real>], dt: Real, qd: &mut [Vec<Real>], qdd: &mut [Vec<Real>]) {
    let n = q.len();
    if n < 3 {
        return;
    }
    let nq = q[0].len();
    let (i1, i2) = (1.0 / dt, 1.0 / (dt * dt));
    for j in 0..nq {
        qd[0][j] = (q[1][j] - q[0][j]) * i1;
        qd[n - 1][j] = (q[n - 1][j] - q[n - 2][j]) * i1;
        for k in 1..n - 1 {
            qd[k][j] = (q[k + 1][j] - q[k - 1][j]) * (0.5 * i1);
            qdd[k][j] = (q[k + 1][j] - 2.0 * q[k][j] + q[k - 1][j]) * i2;
        }
        qdd[0][j] = qdd[1][j];
        qdd[n - 1][j] = qdd[n - 2][j];
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn kf(t: Real, p: [Real; 3], yaw: Real) -> Keyframe {
        Keyframe {
            t,
            pose: Se3::from_quaternion(Vec3::from(p), &UnitQuat::from_euler_angles(0.0, 0.0, yaw)),
        }
    }

    #[test]
    fn grid_and_effective_dt() {
        let k = [kf(0.0, [0.0; 3], 0.0), kf(1.0, [1.0, 0.0, 0.0], 0.0)];
        // 1.0 / 0.3 = 3.33 -> N = floor(3.83) + 1 = 4, dt' = 1/3.
        let tr = Trajectory::new(k.to_vec(), 0.3, Profile::Linear)
            .unwrap()
            .resample();
        assert_eq!(tr.len(), 4);
        assert!((tr.dt - 1.0 / 3.0).abs() < 1e-15);
        assert_eq!(*tr.t.last().unwrap(), 1.0);
        assert!((tr.poses[1].trans.x - 1.0 / 3.0).abs() < 1e-15);
        assert!(Trajectory::new(k.to_vec(), 0.8, Profile::Linear).is_err()); // N = floor(1.75) + 1 = 2
    }

    #[test]
    fn slerp_is_shortest_arc_and_min_jerk_law() {
        // yaw 170° to -170°: the short way passes through 180°.
        let a = UnitQuat::from_euler_angles(0.0, 0.0, 170f64.to_radians());
        let b = UnitQuat::from_euler_angles(0.0, 0.0, -170f64.to_radians());
        let m = slerp(&a, &b, 0.5);
        assert!((m.angle() - std::f64::consts::PI).abs() < 1e-12);
        let k = [kf(0.0, [0.0; 3], 0.0), kf(1.0, [1.0, 0.0, 0.0], 1.0)];
        let tr = Trajectory::new(k.to_vec(), 0.25, Profile::MinJerk)
            .unwrap()
            .resample();
        let s: Real = 0.25;
        let law = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        assert!((tr.poses[1].trans.x - law).abs() < 1e-15);
        let yaw = tr.poses[1].quaternion().euler_angles().2;
        assert!((yaw - law).abs() < 1e-12);
    }

    #[test]
    fn finite_differences_exact_on_quadratics() {
        // q = t², sampled at dt: qd exact in the interior, qdd = 2 everywhere.
        let dt = 0.1;
        let q: Vec<Vec<Real>> = (0..6).map(|k| vec![(k as Real * dt).powi(2)]).collect();
        let mut qd = vec![vec![0.0]; 6];
        let mut qdd = vec![vec![0.0]; 6];
        joint_differences(&q, dt, &mut qd, &mut qdd);
        for k in 1..5 {
            assert!((qd[k][0] - 2.0 * k as Real * dt).abs() < 1e-12);
        }
        assert!((qd[0][0] - dt).abs() < 1e-12); // (dt² - 0) / dt
        for k in 0..6 {
            assert!((qdd[k][0] - 2.0).abs() < 1e-9);
        }
    }
}
