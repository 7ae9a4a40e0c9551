use crate::error::Result;
use crate::math::Mat3;
use crate::math::{DMat, Real, Vec3};
use crate::model::{AxisRot, Data, Model, Step, StepRot};
use crate::spatial::{Force, OriginInertia};

use super::kinematics::axis_rots;
#[cfg(test)]
use super::kinematics::fk_axes_unchecked;
use super::payload::Payload;
use super::perm::{
    force_to_parent, force_to_parent_const, force_to_parent_prismatic, with_rot, ConstRot, General,
};
use super::shared::check_len;
use super::shared::check_payload;
#[cfg(test)]
use super::shared::world_inertias;
use crate::simd::F64x2;

/// Composite rigid-body algorithm: the joint-space mass matrix `M(q)` (both triangles),
/// payload included, in `data.m`.
///
/// # Errors
/// [`crate::Error::Dimension`] when `q` does not have `nq` entries.
pub fn crba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    payload: Option<&Payload>,
) -> Result<&'d DMat> {
    check_len(model, "q", q)?;
    check_payload(model, payload)?;
    crba_unchecked(model, data, q, payload);
    Ok(&data.m)
}

/// CRBA into `data.m` (inputs checked by the caller), in aligned body frames
/// ([`crba_z_chain`]) for every chain.
pub(crate) fn crba_unchecked(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    payload: Option<&Payload>,
) {
    if model.plain_chain {
        crba_z_chain::<true>(model, data, q, payload);
    } else {
        crba_z_chain::<false>(model, data, q, payload);
    }
}

/// The general CRBA, in the world frame: forward kinematics with the joint axes, every
/// body inertia rotated to the world, composite inertias as a plain sum down the chain
/// and `M_ij = S_j · (Ic_i S_i)`. The tests' reference.
#[cfg(test)]
pub(crate) fn crba_world(model: &Model, data: &mut Data, q: &[Real], payload: Option<&Payload>) {
    fk_axes_unchecked(model, data, q);
    world_inertias(model, data, payload);
    let n = model.nq();
    // Composite inertias, all in the world frame: a plain sum down the chain.
    for i in (1..n).rev() {
        let c = data.iw[i];
        data.iw[i - 1].add_assign(&c);
    }
    let m = data.m.as_mut_slice();
    for (i, (iw, si)) in data.iw.iter().zip(&data.s).enumerate() {
        let f = iw.apply(si);
        for (j, sj) in data.s[..=i].iter().enumerate() {
            let mij = sj.dot(&f);
            m[i * n + j] = mij;
            m[j * n + i] = mij;
        }
    }
}

/// A spatial inertia about a frame's origin with its rotational part stored as the six
/// entries of a symmetric matrix.
#[derive(Clone, Copy, Debug)]
struct SymInertia {
    mass: Real,
    /// First moment `m c`.
    h: Vec3,
    /// Rotational inertia about the origin: `[xx, yy, zz, xy, xz, yz]`.
    i: [Real; 6],
}

impl SymInertia {
    #[inline(always)]
    fn of(o: &OriginInertia) -> Self {
        let m = &o.i_o;
        Self {
            mass: o.mass,
            h: o.h,
            i: [
                m[(0, 0)],
                m[(1, 1)],
                m[(2, 2)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 2)],
            ],
        }
    }

    #[inline(always)]
    fn add(&self, o: &SymInertia) -> Self {
        Self {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i: std::array::from_fn(|k| self.i[k] + o.i[k]),
        }
    }

    /// `Ic S` for `S` the unit angular motion about `+z`: the momentum `(-h_y, h_x, 0)`
    /// and the third column of the rotational inertia.
    #[inline(always)]
    fn apply_z(&self) -> Force {
        Force {
            lin: Vec3::new(-self.h.y, self.h.x, 0.0),
            ang: Vec3::new(self.i[4], self.i[5], self.i[2]),
        }
    }

    /// `Ic S` for `S` the unit linear motion along `+z`: `(m e_z, h × e_z)`.
    #[inline(always)]
    fn apply_z_lin(&self) -> Force {
        Force {
            lin: Vec3::new(0.0, 0.0, self.mass),
            ang: Vec3::new(self.h.y, -self.h.x, 0.0),
        }
    }

    /// The same body seen from a frame displaced by `-τ e_a` (the body moved by `τ`
    /// along axis `a`): the parallel-axis shift written in `h` (no division by the
    /// mass): the diagonal entries but `a`'s grow by `2 τ h_a + m τ²`, the off-diagonal
    /// ones of row `a` lose `τ h_b`, and `h_a` grows by `m τ`.
    #[inline(always)]
    fn shift(&mut self, a: usize, tau: Real) {
        const OTHERS: [(usize, usize, usize, usize); 3] =
            [(1, 2, 3, 4), (0, 2, 3, 5), (0, 1, 4, 5)];
        let (b, c, ab, ac) = OTHERS[a];
        let (h, i) = (&mut self.h, &mut self.i);
        let d = tau * (2.0 * h[a] + self.mass * tau);
        i[b] += d;
        i[c] += d;
        i[ab] -= tau * h[b];
        i[ac] -= tau * h[c];
        h[a] += self.mass * tau;
    }

    /// The body expressed in the parent's aligned frame of step `st` (constant rotation
    /// `p`): turned by `r` about `z` (double-angle form) for a revolute joint, or moved
    /// by `d` along `z` for a prismatic one, rotated by `p`, then moved to the parent
    /// origin one non-zero entry of the step's origin at a time (translations compose).
    #[inline(always)]
    fn in_parent<P: ConstRot>(
        &self,
        p: P,
        r: AxisRot,
        d: Real,
        st: &Step,
        prismatic: bool,
    ) -> Self {
        let mut body = *self;
        let (rotated, h) = if prismatic {
            body.shift(2, d);
            let [xx, yy, zz, xy, xz, yz] = body.i;
            ([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]], body.h)
        } else {
            let [xx, yy, zz, xy, xz, yz] = self.i;
            let (c, s) = (r.c, r.s);
            let (c2, s2) = (c * c - s * s, 2.0 * c * s);
            let avg = 0.5 * (xx + yy);
            let dif = 0.5 * (xx - yy);
            let e = c2 * dif - s2 * xy;
            (
                [
                    [avg + e, s2 * dif + c2 * xy, c * xz - s * yz],
                    [s2 * dif + c2 * xy, avg - e, s * xz + c * yz],
                    [c * xz - s * yz, s * xz + c * yz, zz],
                ],
                rot_z(r, &self.h),
            )
        };
        self.placed(&rotated, &h, p, st)
    }

    /// The tail of [`SymInertia::in_parent`]: the body, already turned (`rotated`,
    /// `h`), rotated by `p` and moved by the step's origin.
    #[inline(always)]
    fn placed<P: ConstRot>(&self, rotated: &[[Real; 3]; 3], h: &Vec3, p: P, st: &Step) -> Self {
        let q = p.congruence(rotated);
        let h = p.rot([h.x, h.y, h.z]);
        let mut out = Self {
            mass: self.mass,
            h: Vec3::new(h[0], h[1], h[2]),
            i: [q[0][0], q[1][1], q[2][2], q[0][1], q[0][2], q[1][2]],
        };
        for a in 0..3 {
            if st.trans_nonzero[a] {
                out.shift(a, st.trans[a]);
            }
        }
        out
    }
}

/// `Rz v` for the rotation `r` about `z`.
#[inline(always)]
fn rot_z(r: AxisRot, v: &Vec3) -> Vec3 {
    Vec3::new(r.c * v.x - r.s * v.y, r.s * v.x + r.c * v.y, v.z)
}

/// Featherstone's CRBA in aligned body frames ([`Step`]): every joint's motion axis is
/// its body's `z` (angular for revolute joints, linear for prismatic ones), so
/// `F_i = Ic_i S_i` is read off the composite inertia and `S_k · F` is one entry of the
/// force, and each step to the parent body is a rotation about (or a shift along) `z`,
/// a constant rotation (free for permutations known at compile time) and a shift.
/// Walking from the tip, each joint `k` moves the composite inertia and the forces of
/// all the bodies beyond to its parent together, two chains per SSE2 register (chain
/// `i` in pair `(n-1-i)/2`, lane `(n-1-i)%2`). `PLAIN` ([`Model::plain_chain`]): every
/// joint revolute without offsets, so those cases are not looked at.
fn crba_z_chain<const PLAIN: bool>(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    payload: Option<&Payload>,
) {
    let n = model.nq();
    if n == 0 {
        return;
    }
    let steps = &model.steps;
    let payload_body = payload.and_then(|p| p.body);
    let payload_aligned = payload
        .zip(payload_body)
        .map(|(p, b)| SymInertia::of(&crate::model::aligned_inertia(&p.inertia, &steps[b])));
    let body = |k: usize| {
        let b = SymInertia::of(&model.inertias_aligned[k]);
        match &payload_aligned {
            Some(p) if payload_body == Some(k) => b.add(p),
            _ => b,
        }
    };
    axis_rots(&model.joints, q, &mut data.axis_rot);
    let rot = &data.axis_rot[..n];
    let pairs = &mut data.force_pairs[..n.div_ceil(2)];
    let m = data.m.as_mut_slice();
    let mut ic = body(n - 1);
    for k in (0..n).rev() {
        let sk = &steps[k];
        // Chain k starts: F_k = Ic_k S_k in body k, M_kk = S_k · F_k.
        let prismatic = !PLAIN && sk.prismatic;
        let (f, mkk) = if prismatic {
            (ic.apply_z_lin() * sk.sign, ic.mass)
        } else {
            (ic.apply_z() * sk.sign, ic.i[2])
        };
        let fk = [f.lin.x, f.lin.y, f.lin.z, f.ang.x, f.ang.y, f.ang.z];
        let (pk, lane) = ((n - 1 - k) / 2, (n - 1 - k) % 2);
        let pair = &mut pairs[pk];
        if lane == 0 {
            *pair = fk.map(|x| F64x2::new(x, 0.0));
        } else {
            for (e, &x) in pair.iter_mut().zip(&fk) {
                *e = F64x2::new(e.lo(), x);
            }
        }
        m[k * n + k] = mkk;
        if k == 0 {
            break;
        }
        let r = if PLAIN {
            rot[k]
        } else {
            rot[k].turned(sk.offset)
        };
        let d = sk.sign * q[k];
        let cs = (F64x2::splat(r.c), F64x2::splat(r.s));
        let dd = F64x2::splat(d);
        let sign = steps[k - 1].sign;
        let prev_prismatic = !PLAIN && steps[k - 1].prismatic;
        // M_{k-1, i} = S_{k-1} · F_i for the chains of pair `pi` (the second lane of
        // the last pair is not a chain yet when k is its first). Constant indices
        // only, so the forces stay in registers.
        // M_{k-1, i} = S_{k-1} · F_i for the chains of pair `pi` (`put_entries`;
        // constant indices only, so the forces stay in registers).
        if !PLAIN && !prismatic && sk.rot.class == StepRot::General {
            // A general rotation: `P Rz` formed once (two columns of `P` mixed), so the
            // forces and the composite inertia are turned by one matrix.
            let pm = &sk.rot.m;
            let (c0, c1) = (pm.column(0), pm.column(1));
            let prz = Mat3::from_columns(&[
                c0 * r.c + c1 * r.s,
                c1 * r.c - c0 * r.s,
                pm.column(2).into(),
            ]);
            let p = General(&prz);
            for (pi, v) in pairs[..=pk].iter_mut().enumerate() {
                *v = force_to_parent_const(p, sk, v);
                put_entries(m, n, k, pi, if prev_prismatic { v[2] } else { v[5] }, sign);
            }
            let [xx, yy, zz, xy, xz, yz] = ic.i;
            let s = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]];
            ic = body(k - 1).add(&ic.placed(&s, &ic.h, p, sk));
            continue;
        }
        with_rot!(sk.rot, p => {
            if prismatic {
                for (pi, v) in pairs[..=pk].iter_mut().enumerate() {
                    *v = force_to_parent_prismatic(p, dd, sk, v);
                    put_entries(m, n, k, pi, if prev_prismatic { v[2] } else { v[5] }, sign);
                }
            } else {
                for (pi, v) in pairs[..=pk].iter_mut().enumerate() {
                    *v = force_to_parent(p, cs, sk, v);
                    put_entries(m, n, k, pi, if prev_prismatic { v[2] } else { v[5] }, sign);
                }
            }
            ic = body(k - 1).add(&ic.in_parent(p, r, d, sk, prismatic));
        });
    }
}

/// `M_{k-1, i} = S_{k-1} · F_i` (both triangles) for the chains of pair `pi`, `e` their
/// forces' entry along `S_{k-1}` (the second lane of the last pair is not a chain yet
/// when `k` is its first). A function, not a closure: closures are not always inlined,
/// and one called out of line spills the forces.
#[inline(always)]
fn put_entries(m: &mut [Real], n: usize, k: usize, pi: usize, e: F64x2, sign: Real) {
    let i = n - 1 - 2 * pi;
    let mki = e.lo() * sign;
    m[i * n + k - 1] = mki;
    m[(k - 1) * n + i] = mki;
    if i > k {
        let mki = e.hi() * sign;
        m[(i - 1) * n + k - 1] = mki;
        m[(k - 1) * n + i - 1] = mki;
    }
}

/// In-place Cholesky `m = L Lᵀ` into the lower triangle of `l`; false when `m` is not
/// positive definite.
pub(crate) fn cholesky(m: &DMat, l: &mut DMat) -> bool {
    let n = m.nrows();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return false;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    true
}

/// Solve `L y = b` in place (forward substitution with the lower triangle of `l`).
pub(crate) fn forward_substitute(l: &DMat, b: &mut [Real]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::math::Mat3;
    use crate::spatial::Se3;

    /// The aligned body-frame CRBA against the world-frame one, with and without a
    /// payload, on random configurations.
    fn matches_the_world_frame_crba(model: &Model, tol: Real) {
        let payload = Payload::new(
            model,
            model.tcp_frame,
            0.8,
            &Se3::from_xyz_rpy([0.01, -0.02, 0.05], [0.1, 0.2, 0.3]),
            &Mat3::from_diagonal(&Vec3::new(2e-3, 3e-3, 1e-3)),
        )
        .expect("payload");
        let mut data = Data::new(model);
        let mut x: Real = 0.3;
        for case in 0..200 {
            let q: Vec<Real> = model
                .joints
                .iter()
                .map(|j| {
                    x = (x * 7.31 + 0.17).fract();
                    j.lower + x * (j.upper - j.lower)
                })
                .collect();
            let pl = (case % 2 == 1).then_some(&payload);
            crba_unchecked(model, &mut data, &q, pl);
            let fast = data.m.clone();
            crba_world(model, &mut data, &q, pl);
            let err = (&fast - &data.m).abs().max();
            assert!(err <= tol * data.m.abs().max(), "case {case}: {err:e}");
        }
    }

    #[test]
    fn panda_steps_match_the_world_frame_crba() {
        let models = crate::algorithm::panda_fast_path_variants();
        use crate::model::StepRot;
        assert!(models[0]
            .steps
            .iter()
            .all(|s| s.rot.class != StepRot::General));
        for m in &models {
            matches_the_world_frame_crba(m, 1e-13);
        }
    }

    #[test]
    fn random_arms_match_the_world_frame_crba() {
        for (n, seed) in [(6, 1), (7, 2), (7, 3), (9, 4)] {
            let m = crate::algorithm::random_arm(n, seed);
            assert_eq!(m.nq(), n);
            assert!(m.steps.iter().any(|s| s.prismatic));
            assert!(m.steps.iter().any(|s| s.align.is_some()));
            matches_the_world_frame_crba(&m, 1e-12);
        }
    }
}
