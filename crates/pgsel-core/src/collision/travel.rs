//! The travel bounds of the motion between samples and the certifier's buffers
//! (`between.rs`, `docs/method.md#between-samples`).

use super::bodies::Body;
use super::shape::Core;
use super::warm::PairWarmStarts;
use crate::math::{Real, Vec3};
use crate::model::{JointKind, Model};

/// Per moving body (or rigid group) `j` and joint `i`: `r_ij` (`between.rs`), and which
/// joints are prismatic.
#[derive(Clone, Debug, Default)]
pub(crate) struct TravelBounds {
    pub(super) nq: usize,
    /// `num_moving × nq`, row `j`: `r_ij` with the prismatic joints at `q = 0`; 0 for the
    /// joints after body `j`'s model body.
    pub(super) r: Vec<Real>,
    /// Per row: its model body (`usize::MAX`: the base).
    pub(super) body: Vec<usize>,
    pub(super) prismatic: Vec<bool>,
    pub(super) any_prismatic: bool,
    /// Per row (bodies only, else empty): the body's own rate across the next joint's
    /// axis (`INFINITY`: none, or prismatic), which bounds that joint's term in the
    /// travel of a pair with this body below ([`TravelBounds::pair`]).
    pub(super) next: Vec<Real>,
}

/// The distance of `t` from the line through the origin along the unit vector `a`.
fn perp(t: &Vec3, a: &Vec3) -> Real {
    (t - a * t.dot(a)).norm()
}

/// The largest distance from joint `i`'s axis of the origin of model body `mb`'s frame
/// (`i < mb`): the next joint's origin's distance (constant in joint `i`'s frame) plus
/// the joint offsets down to `mb`.
fn lever(model: &Model, i: usize, mb: usize) -> Real {
    let next = perp(&model.joints[i + 1].placement.trans, &model.joints[i].axis);
    let chain: Real = model.joints[i + 2..=mb]
        .iter()
        .map(|j| j.placement.trans.norm())
        .sum();
    next + chain
}

/// How a body's set moves with a joint (`between.rs`): it stays within
/// `max_p ρ(p) + extra` of where it was per radian, `p` over `points` (in the model
/// body's frame), `ρ` the distance from the joint's axis. A sphere moves with its centre,
/// a capsule with its segment (the dilation turns into itself), a cylinder with its axis
/// segment plus its disk's tilt (`radius · |u × a|`, `u` the joint's axis, `a` the
/// cylinder's); a box or hull with its bounding-sphere centre plus its core's bound.
struct Skeleton {
    points: [Vec3; 2],
    count: usize,
    /// A cylinder's axis direction and radius: its disk adds `radius · |u × a|`.
    disk: Option<(Vec3, Real)>,
    /// What a box or hull adds (its core's bounding radius).
    extra: Real,
}

impl Skeleton {
    fn of(b: &Body) -> Self {
        let end = |z: Real| b.offset.act_point(&Vec3::new(0.0, 0.0, z));
        let none = Vec3::zeros();
        match &b.shape.core {
            Core::Point => Self {
                points: [end(0.0), none],
                count: 1,
                disk: None,
                extra: 0.0,
            },
            Core::Segment { half } => Self {
                points: [end(-half), end(*half)],
                count: 2,
                disk: None,
                extra: 0.0,
            },
            Core::Cylinder { radius, half } => Self {
                points: [end(-half), end(*half)],
                count: 2,
                disk: Some((b.axis, *radius)),
                extra: 0.0,
            },
            Core::Cuboid { .. } | Core::Hull(_) => Self {
                points: [b.center, none],
                count: 1,
                disk: None,
                extra: (b.shape.bound_radius - b.shape.radius).max(0.0),
            },
        }
    }

    fn points(&self) -> &[Vec3] {
        &self.points[..self.count]
    }

    /// Per radian about the line through `o` along the unit `u`.
    fn about(&self, o: &Vec3, u: &Vec3) -> Real {
        let spoke = self
            .points()
            .iter()
            .map(|p| perp(&(p - o), u))
            .fold(0.0, Real::max);
        let disk = self
            .disk
            .map_or(0.0, |(a, r)| r * u.cross(&a).norm().min(1.0));
        spoke + disk + self.extra
    }

    /// Per radian about any axis at most `lever` from the body frame's origin.
    fn within(&self, lever: Real) -> Real {
        let reach = self.points().iter().map(|p| p.norm()).fold(0.0, Real::max);
        lever + reach + self.disk.map_or(0.0, |(_, r)| r) + self.extra
    }
}

impl TravelBounds {
    /// The bodies' bounds: per joint, the smaller of the bounding sphere's (every point
    /// of it, as [`TravelBounds::of_spheres`] gives) and the body's set's (`Skeleton`);
    /// and per body its set's across the next joint's axis (`next`).
    pub(crate) fn new(model: &Model, bodies: &[Body]) -> Self {
        let mut t = Self::of_spheres(
            model,
            bodies
                .iter()
                .map(|b| (b.body, b.center, b.shape.bound_radius)),
        );
        let nq = t.nq;
        t.next = vec![Real::INFINITY; bodies.len()];
        for (j, b) in bodies.iter().enumerate() {
            let Some(mb) = b.body.filter(|&b| b < nq) else {
                continue;
            };
            let sk = Skeleton::of(b);
            for i in 0..=mb {
                if t.prismatic[i] {
                    continue;
                }
                let v = if i == mb {
                    sk.about(&Vec3::zeros(), &model.joints[i].axis)
                } else {
                    sk.within(lever(model, i, mb))
                };
                let r = &mut t.r[j * nq + i];
                *r = r.min(v);
            }
            // The next joint turns everything after this body about a line fixed in its
            // frame: for a pair with this body below, that joint's rate is at most this
            // body's own about that line.
            if let Some(next) = model.joints.get(mb + 1) {
                if next.kind != JointKind::Prismatic {
                    let u = next.placement.rot * next.axis;
                    t.next[j] = sk.about(&next.placement.trans, &(u / u.norm()));
                }
            }
        }
        t
    }

    /// Per sphere `(model body, centre in its frame, radius)`; `None`: fixed to the base
    /// (never travels).
    pub(crate) fn of_spheres(
        model: &Model,
        spheres: impl Iterator<Item = (Option<usize>, Vec3, Real)>,
    ) -> Self {
        let nq = model.nq();
        let prismatic: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.kind == JointKind::Prismatic)
            .collect();
        let mut r = Vec::new();
        let mut body = Vec::new();
        for (b, center, radius) in spheres {
            let Some(mb) = b.filter(|&b| b < nq) else {
                body.push(usize::MAX);
                r.extend(std::iter::repeat_n(0.0, nq));
                continue;
            };
            body.push(mb);
            // The distance of the sphere's points from its own frame's origin.
            let reach = center.norm() + radius;
            for i in 0..nq {
                let joint = &model.joints[i];
                let v = if i > mb {
                    0.0
                } else if prismatic[i] {
                    1.0
                } else if i == mb {
                    perp(&center, &joint.axis) + radius
                } else {
                    lever(model, i, mb) + reach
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
            next: Vec::new(),
        }
    }

    /// `Σ_{i ∈ [first, b_j]} |dq_i| r_ij` over an interval whose prismatic joints stay
    /// within `|q_m| ≤ qmax_m`.
    #[inline]
    pub(super) fn travel(&self, j: usize, first: usize, dq: &[Real], qmax: &[Real]) -> Real {
        self.travel_capped(j, first, dq, qmax, Real::INFINITY)
    }

    /// The travel of self pair `(lower, upper)`'s distance: [`TravelBounds::travel`] of
    /// `upper` from the joint after `lower`'s model body (`first`), that joint's rate
    /// capped by `lower`'s own across its axis (`next`): the joint turns `upper` about a
    /// line fixed to `lower`, which is the same as turning `lower` the other way.
    #[inline]
    pub(super) fn pair(
        &self,
        (lower, upper): (usize, usize),
        first: usize,
        dq: &[Real],
        qmax: &[Real],
    ) -> Real {
        let cap = self.next.get(lower).copied().unwrap_or(Real::INFINITY);
        self.travel_capped(upper, first, dq, qmax, cap)
    }

    /// [`TravelBounds::travel`] with joint `first`'s rate at most `cap`.
    #[inline]
    fn travel_capped(&self, j: usize, first: usize, dq: &[Real], qmax: &[Real], cap: Real) -> Real {
        let mb = self.body[j];
        if self.nq == 0 || mb == usize::MAX {
            return 0.0;
        }
        let row = &self.r[j * self.nq..(j + 1) * self.nq];
        let last = mb.min(self.nq - 1);
        if !self.any_prismatic {
            // The same sum in the same order, without the prismatic terms' branches.
            let (Some(r), Some(d)) = (row.get(first..=last), dq.get(first..=last)) else {
                return 0.0;
            };
            let mut t = 0.0;
            for (k, (r, d)) in r.iter().zip(d).enumerate() {
                let r = if k == 0 { r.min(cap) } else { *r };
                t += d.abs() * r;
            }
            return t;
        }
        let mut t = 0.0;
        for i in first..=last {
            let mut r = row[i];
            if self.any_prismatic && !self.prismatic[i] {
                // Prismatic joints between joint i and the body lengthen the chain.
                for m in i + 1..=mb {
                    if self.prismatic[m] {
                        r += qmax[m];
                    }
                }
            }
            if i == first {
                r = r.min(cap);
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
    /// Per body and per rigid group: the bounding-sphere centres at the two ends.
    pub(super) centers_a: Vec<Vec3>,
    pub(super) centers_b: Vec<Vec3>,
    /// Self pairs whose spheres do not clear an interval.
    pub(super) pending: Vec<(usize, Real)>,
    /// Blocks of intervals (`between.rs`): the summed `|Δq|` and the largest `|q|` over
    /// the block's rows.
    pub(super) block_dq: Vec<Real>,
    pub(super) block_qmax: Vec<Real>,
    /// Every row's per-body distances to the obstacles (`rows × num_moving`).
    pub(super) row_d: Vec<Real>,
    /// The moving bodies whose block does not clear.
    pub(super) failing: Vec<usize>,
    /// The bounding-sphere centres at the block's two ends.
    pub(super) block_centers_a: Vec<Vec3>,
    pub(super) block_centers_b: Vec<Vec3>,
    pub(super) block_groups_a: Vec<Vec3>,
    pub(super) block_groups_b: Vec<Vec3>,
    /// Per self pair: the warm start of its pair queries within one certification.
    pub(super) warm: PairWarmStarts,
    /// The self pairs that do not clear the block, and their bodies (listed once).
    pub(super) block_pairs: Vec<usize>,
    /// Per self pair: its pair query at the last block end it was queried at
    /// (`block_d`, at row `block_row`, `usize::MAX`: none yet), the one at the current
    /// block's last row (`block_d_b`), and those queries' warm starts.
    pub(super) block_d: Vec<Real>,
    pub(super) block_d_b: Vec<Real>,
    /// Per self pair: its travel over the current block (`NaN`: both on the base).
    pub(super) block_travel: Vec<Real>,
    pub(super) block_row: Vec<usize>,
    pub(super) block_warm: PairWarmStarts,
    pub(super) block_bodies: Vec<usize>,
    pub(super) body_listed: Vec<bool>,
}

impl BetweenScratch {
    pub(crate) fn new(
        (num_moving, num_bodies, num_groups): (usize, usize, usize),
        num_self_pairs: usize,
        nq: usize,
    ) -> Self {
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
            centers_a: vec![Vec3::zeros(); num_bodies],
            centers_b: vec![Vec3::zeros(); num_bodies],
            pending: Vec::with_capacity(num_self_pairs),
            block_dq: vec![0.0; nq],
            block_qmax: vec![0.0; nq],
            failing: Vec::with_capacity(num_moving),
            block_centers_a: vec![Vec3::zeros(); num_bodies],
            block_centers_b: vec![Vec3::zeros(); num_bodies],
            block_groups_a: vec![Vec3::zeros(); num_groups],
            block_groups_b: vec![Vec3::zeros(); num_groups],
            block_pairs: Vec::with_capacity(num_self_pairs),
            block_bodies: Vec::with_capacity(num_bodies),
            body_listed: vec![false; num_bodies],
            ..Self::default()
        }
    }

    /// Forget the recorded rows.
    pub(crate) fn forget(&mut self) {
        self.rec_ok.iter_mut().for_each(|r| *r = false);
    }
}
