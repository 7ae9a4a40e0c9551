//! The travel bounds of the motion between samples and the certifier's buffers
//! (`between.rs`, `docs/method.md#between-samples`).

use super::bodies::Body;
use crate::math::{Real, Vec3};
use crate::model::{JointKind, Model};

/// Per moving body `j` and joint `i`: `r_ij` (module docs), and which joints are prismatic.
#[derive(Clone, Debug, Default)]
pub(crate) struct TravelBounds {
    pub(super) nq: usize,
    /// `num_moving × nq`, row `j`: `r_ij` with the prismatic joints at `q = 0`; 0 for the
    /// joints after body `j`'s model body.
    pub(super) r: Vec<Real>,
    /// Per moving body: its model body.
    pub(super) body: Vec<usize>,
    pub(super) prismatic: Vec<bool>,
    pub(super) any_prismatic: bool,
}

/// The distance of `t` from the line through the origin along the unit vector `a`.
fn perp(t: &Vec3, a: &Vec3) -> Real {
    (t - a * t.dot(a)).norm()
}

impl TravelBounds {
    pub(crate) fn new(model: &Model, bodies: &[Body]) -> Self {
        let nq = model.nq();
        let prismatic: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.kind == JointKind::Prismatic)
            .collect();
        let mut r = Vec::with_capacity(bodies.len() * nq);
        let mut body = Vec::with_capacity(bodies.len());
        for b in bodies {
            let mb = b.body.unwrap_or(0).min(nq.saturating_sub(1));
            body.push(mb);
            // The distance of the body's points from its own frame's origin.
            let reach = b.center.norm() + b.shape.bound_radius;
            for i in 0..nq {
                let joint = &model.joints[i];
                let v = if i > mb {
                    0.0
                } else if prismatic[i] {
                    1.0
                } else if i == mb {
                    perp(&b.center, &joint.axis) + b.shape.bound_radius
                } else {
                    let next = perp(&model.joints[i + 1].placement.trans, &joint.axis);
                    let chain: Real = model.joints[i + 2..=mb]
                        .iter()
                        .map(|j| j.placement.trans.norm())
                        .sum();
                    next + chain + reach
                };
                r.push(v);
            }
        }
        Self {
            nq,
            r,
            body,
            any_prismatic: prismatic.iter().any(|&p| p),
            prismatic,
        }
    }

    /// `Σ_{i ∈ [first, b_j]} |dq_i| r_ij` over an interval whose prismatic joints stay
    /// within `|q_m| ≤ qmax_m`.
    #[inline]
    pub(super) fn travel(&self, j: usize, first: usize, dq: &[Real], qmax: &[Real]) -> Real {
        if self.nq == 0 {
            return 0.0;
        }
        let mb = self.body[j];
        let row = &self.r[j * self.nq..(j + 1) * self.nq];
        let mut t = 0.0;
        for i in first..=mb.min(self.nq.saturating_sub(1)) {
            let mut r = row[i];
            if self.any_prismatic && !self.prismatic[i] {
                // Prismatic joints between joint i and the body lengthen the chain.
                for m in i + 1..=mb {
                    if self.prismatic[m] {
                        r += qmax[m];
                    }
                }
            }
            t += dq[i].abs() * r;
        }
        t
    }
}

/// The certifier's per-thread buffers (in `CollisionScratch`).
#[derive(Clone, Debug, Default)]
pub(crate) struct BetweenScratch {
    pub(super) q: Vec<Real>,
    pub(super) dq: Vec<Real>,
    pub(super) qmax: Vec<Real>,
    /// Rows recorded by `record_sample`: each row's `q` (bits compared) and per moving
    /// body its distance to its nearest obstacle.
    pub(super) rec_q: Vec<Real>,
    pub(super) rec_d: Vec<Real>,
    pub(super) rec_ok: Vec<bool>,
    /// Per moving body (obstacles) or self pair: lower bounds at the interval's two
    /// ends, and whether each is the pair query's (not the bounding spheres').
    pub(super) end_a: Vec<Real>,
    pub(super) end_b: Vec<Real>,
    pub(super) exact_a: Vec<bool>,
    pub(super) exact_b: Vec<bool>,
    pub(super) stack: Vec<[Real; 4]>,
}

impl BetweenScratch {
    pub(crate) fn new(num_moving: usize, num_self_pairs: usize, nq: usize) -> Self {
        let units = num_moving.max(num_self_pairs);
        Self {
            q: vec![0.0; nq],
            dq: vec![0.0; nq],
            qmax: vec![0.0; nq],
            end_a: vec![0.0; units],
            end_b: vec![0.0; units],
            exact_a: vec![false; units],
            exact_b: vec![false; units],
            stack: Vec::with_capacity(64),
            ..Self::default()
        }
    }

    /// Forget the recorded rows.
    pub(crate) fn forget(&mut self) {
        self.rec_ok.iter_mut().for_each(|r| *r = false);
    }
}
