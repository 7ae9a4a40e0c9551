//! The between-sample certifier's geometry (`between.rs`): the joints' motion over an
//! interval or a block of intervals, the travel bounds of a group pair, a run and a self
//! pair under it, and the bounding-sphere centres the bounds are taken between.

use super::travel::BetweenScratch;
use super::world::CollisionWorld;
use crate::math::{Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

impl CollisionWorld {
    /// The interval `qa → qb`: `Δq` and the largest `|q|` into the scratch; false when a
    /// row is not finite.
    pub(super) fn interval_motion(bs: &mut BetweenScratch, qa: &[Real], qb: &[Real]) -> bool {
        for (((d, m), a), b) in bs.dq.iter_mut().zip(bs.qmax.iter_mut()).zip(qa).zip(qb) {
            *d = b - a;
            *m = a.abs().max(b.abs());
        }
        bs.dq.iter().all(|d| d.is_finite())
    }

    /// The block `rows[0] ..= rows[last]`: summed `|Δq|` and largest `|q|` into the
    /// scratch; false when a row is not finite.
    pub(super) fn block_motion(bs: &mut BetweenScratch, rows: &[Vec<Real>]) -> bool {
        let Some(first) = rows.first() else {
            return false;
        };
        for ((d, m), a) in bs
            .block_dq
            .iter_mut()
            .zip(bs.block_qmax.iter_mut())
            .zip(first)
        {
            *d = 0.0;
            *m = a.abs();
        }
        for w in rows.windows(2) {
            for (((d, m), a), b) in bs
                .block_dq
                .iter_mut()
                .zip(bs.block_qmax.iter_mut())
                .zip(&w[0])
                .zip(&w[1])
            {
                *d += (b - a).abs();
                *m = m.max(b.abs());
            }
        }
        bs.block_dq.iter().all(|d| d.is_finite())
    }

    /// The bounding-sphere centres of every body and rigid group at the placement in
    /// `data.omi` (false: not finite).
    pub(super) fn place_centers(
        &self,
        model: &Model,
        data: &Data,
        bodies: &mut [Vec3],
        groups: &mut [Vec3],
    ) -> bool {
        if !data.omi.iter().all(Se3::is_finite) {
            return false;
        }
        let frame = |b: Option<usize>| b.and_then(|i| data.omi.get(i)).unwrap_or(&model.base);
        for (c, b) in bodies.iter_mut().zip(&self.bodies) {
            *c = frame(b.body).act_point(&b.center);
        }
        for (c, g) in groups.iter_mut().zip(&self.groups) {
            *c = frame(g.body).act_point(&g.center);
        }
        true
    }

    /// The bounding-sphere centres of the moving bodies `listed` at the placement in
    /// `data.omi` into `centers` (false: not finite).
    pub(super) fn place_listed(
        &self,
        model: &Model,
        data: &Data,
        listed: &[usize],
        centers: &mut [Vec3],
    ) -> bool {
        if !data.omi.iter().all(Se3::is_finite) {
            return false;
        }
        for &j in listed {
            let b = &self.bodies[j];
            let frame = b.body.and_then(|i| data.omi.get(i)).unwrap_or(&model.base);
            centers[j] = frame.act_point(&b.center);
        }
        true
    }

    /// Model body of world body `j` (`None`: fixed or on the base).
    pub(super) fn model_body(&self, j: usize) -> Option<usize> {
        if j < self.num_moving {
            self.bodies[j].body
        } else {
            None
        }
    }

    /// The travel bound of group pair `(ga, gb)` under the motion `(dq, qmax)`.
    pub(super) fn group_pair_travel(
        &self,
        (ga, gb): (usize, usize),
        dq: &[Real],
        qmax: &[Real],
    ) -> Real {
        let (ba, bb) = (self.groups[ga].body, self.groups[gb].body);
        let (lower, upper) = if ba <= bb { (ba, gb) } else { (bb, ga) };
        let first = lower.map_or(0, |b| b + 1);
        self.group_travel.travel(upper, first, dq, qmax)
    }

    /// The travel bound of a run's first body `x` against group `gy` (that sphere holds
    /// each second body's, so its travel bounds theirs).
    pub(super) fn run_travel(&self, (x, gy): (usize, usize), dq: &[Real], qmax: &[Real]) -> Real {
        let (bx, bg) = (self.model_body(x), self.groups[gy].body);
        if bx <= bg {
            let first = bx.map_or(0, |b| b + 1);
            self.group_travel.travel(gy, first, dq, qmax)
        } else {
            let first = bg.map_or(0, |b| b + 1);
            self.travel.travel(x, first, dq, qmax)
        }
    }

    /// The travel bound of self pair `p`; `None` when both bodies are on the base.
    pub(super) fn pair_travel(&self, p: usize, dq: &[Real], qmax: &[Real]) -> Option<Real> {
        let (x, y) = self.self_pairs[p];
        let (bx, by) = (self.model_body(x), self.model_body(y));
        let ((lower, low), upper) = if bx <= by { ((bx, x), y) } else { ((by, y), x) };
        self.model_body(upper)?;
        let first = lower.map_or(0, |b| b + 1);
        // A body on the base (or fixed) caps nothing.
        let low = if lower.is_some() { low } else { usize::MAX };
        Some(self.travel.pair((low, upper), first, dq, qmax))
    }
}
