//! What a query carries to the next one of the same pair: the warm start (GJK's last
//! direction and simplex, the hull vertices its supports ended on, the route that
//! decided a cylinder–box or box–box pair, the box edges it named), and the margin and
//! rotation bound the carried lower bounds are taken with.

use super::hull_support::NO_HINT;
use crate::math::{Mat3, Real, Vec3};

/// Cached state for a pair of shapes queried again and again (the GJK direction and
/// simplex of the last query, the hull vertices its supports ended on, and for a
/// cylinder and a box the route that decided it). A fresh one makes the query a plain,
/// cold one.
#[derive(Clone, Copy, Debug)]
pub struct WarmStart {
    pub(crate) dir: Vec3,
    pub(crate) hint: Hint,
    /// The last support vertex of each side (hull vertex indices, where the climbs of
    /// the next query start; [`NO_HINT`]: none).
    pub(crate) support: [u32; 2],
    /// The simplex GJK ended on, as points of each shape in the shape's own frame: the
    /// next query starts from them, re-placed (`gjk.rs`).
    pub(crate) simplex: WarmSimplex,
}

impl Default for WarmStart {
    fn default() -> Self {
        Self {
            dir: Vec3::zeros(),
            hint: Hint::None,
            support: [NO_HINT; 2],
            simplex: WarmSimplex::default(),
        }
    }
}

impl WarmStart {
    /// No cached state.
    pub fn cold() -> Self {
        Self::default()
    }
}

/// The last GJK simplex, `len` points (0: none), each a point of either shape: a hull
/// vertex's index in `ids` (else [`NO_HINT`]), and for the other cores the point in
/// `a` / `b` (the shape's own frame; `gjk.rs` clamps it into the core when it
/// re-places it).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WarmSimplex {
    pub(crate) len: u8,
    pub(crate) ids: [[u32; 2]; 4],
    pub(crate) a: [Vec3; 4],
    pub(crate) b: [Vec3; 4],
}

/// Which route certified a cylinder–box or box–box pair last time: tried first at the
/// next query of the pair (every route is certified, so the hint never changes the
/// answer beyond [`GJK_TOLERANCE`](super::GJK_TOLERANCE)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) enum Hint {
    /// No previous query.
    #[default]
    None,
    /// The lateral surface (the axis closed form).
    Lateral,
    /// The box face normal to axis `k` on side `sign` against the cylinder's support
    /// point (box–box: a face of the second box).
    Face(usize, Real),
    /// Box–box: face `k` of the first box, side `sign`.
    FaceOfA(usize, Real),
    /// Box–box: an edge of each.
    Edges(Edge, Edge),
    /// Alternating projections from this box point (box frame): a vertex ends in one.
    Project(Vec3),
    /// Hull–box: a hull vertex decided the pair (`distance_hull_cuboid.rs`).
    HullVertex,
    /// Hull–box: GJK decided the pair, with an edge or a face of the hull (more than one
    /// hull vertex in its simplex).
    Gjk,
    /// The search along the box edge through this point (box frame), free coordinate `k`,
    /// and how far the root moved along it at the last query (the next guess goes on as
    /// far again).
    Edge(usize, Vec3, Real),
}

/// An edge of a box: its free axis, and the signs of the two fixed coordinates (bit `j`
/// set: coordinate `j` at `-half_j`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Edge {
    axis: u8,
    negative: u8,
}

impl Edge {
    #[inline]
    fn sign(self, j: usize) -> Real {
        if self.negative & (1 << j) != 0 {
            -1.0
        } else {
            1.0
        }
    }

    /// The edge's `-half` end and its full extent, in the box's own frame.
    #[inline]
    pub(crate) fn segment(self, half: &Vec3) -> (Vec3, Vec3) {
        let k = self.axis as usize;
        let mut p = Vec3::zeros();
        for j in 0..3 {
            p[j] = if j == k {
                -half[j]
            } else {
                self.sign(j) * half[j]
            };
        }
        let mut d = Vec3::zeros();
        d[k] = 2.0 * half[k];
        (p, d)
    }

    /// The edge through the box point `local` (own frame) along its free coordinate, or
    /// for a vertex along `prefer`; `None` when the point is inside a face.
    pub(crate) fn through(local: &Vec3, half: &Vec3, prefer: usize) -> Option<Self> {
        let free = |j: usize| local[j].abs() < half[j] * (1.0 - 1e-9);
        let axis = match (free(0), free(1), free(2)) {
            (false, false, false) => prefer,
            (true, false, false) => 0,
            (false, true, false) => 1,
            (false, false, true) => 2,
            _ => return None,
        };
        let negative = (0..3)
            .filter(|&j| j != axis && local[j] < 0.0)
            .fold(0u8, |m, j| m | (1 << j));
        Some(Self {
            axis: axis as u8,
            negative,
        })
    }
}

/// Margin (m) taken off the carried lower bounds: stored exact distances may sit up to
/// [`SMOOTH_GJK_PRECISION`](super::SMOOTH_GJK_PRECISION) above the true ones (GJK on a cylinder).
pub(crate) const CARRY_MARGIN: Real = 1e-10;

/// `‖R − R'‖₂ = 2 sin(θ/2) <= θ` for rotations, the Frobenius norm over √2: how far a
/// point at unit distance from the rotation centre moves (with a rounding margin).
#[inline]
pub(crate) fn turn(r: &Mat3, prev: &Mat3) -> Real {
    (r - prev).norm() * (std::f64::consts::FRAC_1_SQRT_2 * (1.0 + 1e-12))
}

/// Warm starts per pair, made cold again in time proportional to the pairs used: only
/// the pairs used since the last [`Self::cool`] have one (a warm start is 312 bytes; the
/// bundled Panda has 1,086 self pairs, of which a certification uses a few dozen, and a
/// dense table per worker and use cost a third of a megabyte of fresh pages each).
#[derive(Clone, Debug, Default)]
pub(crate) struct PairWarmStarts {
    /// Per pair: its index in `pool` ([`NO_SLOT`]: cold).
    slot: Vec<u32>,
    pool: Vec<WarmStart>,
    /// The pairs with a slot.
    dirty: Vec<usize>,
}

/// A pair without a warm start of its own.
const NO_SLOT: u32 = u32::MAX;

impl PairWarmStarts {
    /// Every warm start cold, for `n` pairs.
    pub(crate) fn cool(&mut self, n: usize) {
        for &i in &self.dirty {
            self.slot[i] = NO_SLOT;
        }
        self.dirty.clear();
        self.pool.clear();
        if self.slot.len() != n {
            self.slot = vec![NO_SLOT; n];
        }
    }

    /// Pair `i`'s warm start, to be used (and so made cold at the next [`Self::cool`]).
    pub(crate) fn start(&mut self, i: usize) -> &mut WarmStart {
        let mut k = self.slot[i];
        if k == NO_SLOT {
            k = self.pool.len() as u32;
            self.pool.push(WarmStart::cold());
            self.slot[i] = k;
            self.dirty.push(i);
        }
        &mut self.pool[k as usize]
    }
}
