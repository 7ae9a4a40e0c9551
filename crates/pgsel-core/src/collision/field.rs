//! The per-sample field (`docs/method.md#collision`, paper eq. 2) and the overlap checks
//! of `docs/method.md#feasibility`.
//!
//! Per moving body the nearest obstacle is found exactly, with tricks that do not change
//! the result: a lower bound on each pair's distance lets a pair be skipped once the
//! body's best exact distance is below it. The bound is the pair's last distance less how
//! far the body can have moved since (`|Δc| + ρ · turn`), or, when that is too weak or
//! there is no last sample, the body's bounding sphere against the obstacle's box (with
//! the box's separating axes), or bounding sphere. Every (body, obstacle) pair keeps its
//! warm start (GJK direction, cylinder–box or box–box route) from the previous sample.
//! Ties go to the lower obstacle index, as in the plain loop.
//!
//! When every obstacle is a box the bodies go in three passes, each writing its bodies'
//! nearest obstacle; the cost is then summed in body order, as the plain loop sums it:
//! - spheres (without allowed contacts) four at a time in SIMD lanes against every box
//!   (one AVX register where the CPU has AVX, else two SSE2 ones, chosen at run time),
//!   with the operations of the point–box closed form (the same distances), no carried
//!   state: three exact distances cost less than the bookkeeping that would skip two;
//! - cylinders, with carried bounds and the cylinder–box routes in each box's frame;
//! - the rest (boxes, capsules, hulls) through the general loop.
//!
//! Otherwise every body goes through the general loop.
//!
//! The overlap checks are in `self_collision.rs` and `object_check.rs`, the plain
//! reference field in `reference.rs`.

use super::bodies::Body;
use super::closest::clamp_box;
use super::distance::distance_unchecked;
use super::distance_ball_cuboid::distance_ball_cuboid_dist;
use super::distance_cuboid_cuboid::distance_cuboid_cuboid_dist;
use super::distance_cylinder_cuboid::{distance_cylinder_cuboid_local, LocalCylinder};
use super::field_state::{BodyState, PairState};
use super::obstacles::Obstacle;
use super::shape::{ConvexShape, Core, CONTACT_TOLERANCE};
use super::warm::{turn, WarmStart, CARRY_MARGIN};
use super::world::{CollisionScratch, CollisionWorld, SampleField};
use crate::math::{Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// A lower bound on the distance between a body (shape `shape` placed by `pose()`,
/// inside the sphere `(c, r)`) and `o`. Against a box, also the body's separation along
/// each of the box's axes (the separating-axis bound; a hull's by its bounding box),
/// which is tight for elongated bodies facing a box face; for spheres the point–box bound is already exact (and
/// needs no placement).
#[inline]
pub(super) fn lower_bound(
    c: &Vec3,
    r: Real,
    shape: &ConvexShape,
    pose: &mut dyn FnMut() -> Se3,
    o: &Obstacle,
) -> Real {
    match &o.shape.core {
        Core::Cuboid { half } => {
            let mut lb = distance_ball_cuboid_dist(c, &o.pose, half) - r;
            if let Core::Hull(hull) = &shape.core {
                // The hull's bounding box (hull frame) along each box axis.
                let pose = pose();
                let offset = pose.act_point(&hull.box_center) - o.pose.trans;
                for k in 0..3 {
                    let u = o.pose.rot.column(k).into_owned();
                    let local = pose.rot.tr_mul(&u);
                    let extent = local.abs().dot(&hull.box_half) + shape.radius;
                    lb = lb.max(u.dot(&offset).abs() - half[k] - extent);
                }
            } else if !matches!(shape.core, Core::Point) {
                // Centrally symmetric about the shape origin `pose.trans`.
                let pose = pose();
                let offset = pose.trans - o.pose.trans;
                for k in 0..3 {
                    let u = o.pose.rot.column(k).into_owned();
                    let local = pose.rot.tr_mul(&u);
                    let extent = shape.core.support(&local).dot(&local) + shape.radius;
                    lb = lb.max(u.dot(&offset).abs() - half[k] - extent);
                }
            }
            lb - o.shape.radius
        }
        _ => (o.center - c).norm() - r - o.shape.bound_radius,
    }
}

/// A distance as the pair query reports it: 0 within [`CONTACT_TOLERANCE`].
#[inline(always)]
fn touching_is_zero(d: Real) -> Real {
    if d <= CONTACT_TOLERANCE {
        0.0
    } else {
        d
    }
}

#[inline]
pub(crate) fn accumulate(
    field: &mut SampleField,
    j: usize,
    best: Real,
    best_h: usize,
    delta: Real,
) {
    field.cost += 1.0 / (best + delta);
    if best < field.min_clearance {
        field.min_clearance = best;
        field.closest = Some((j, best_h));
    }
    if best == 0.0 && field.contact.is_none() {
        field.contact = Some((j, best_h));
    }
}

pub(crate) fn empty_field() -> SampleField {
    SampleField {
        cost: 0.0,
        min_clearance: Real::INFINITY,
        closest: None,
        contact: None,
    }
}

/// The exact distance of moving body `j` (bounding centre `c`, world placement
/// `pose()`) to obstacle `o`, as the pair query gives it: spheres and cylinders against
/// boxes go straight to their closed forms and certified routes in the box frame (the
/// same operations as the pair query, without its world closest points), the rest to
/// the pair query.
#[inline(always)]
fn exact(
    body: &Body,
    c: &Vec3,
    axis: &Vec3,
    pose: &mut dyn FnMut() -> Se3,
    o: &Obstacle,
    warm: &mut WarmStart,
) -> Real {
    if let Core::Cuboid { half } = &o.shape.core {
        let margin = body.shape.radius + o.shape.radius;
        match body.shape.core {
            Core::Point => {
                return touching_is_zero(distance_ball_cuboid_dist(c, &o.pose, half) - margin)
            }
            Core::Cylinder { radius, half: h } => {
                let cyl = LocalCylinder::from_world(c, axis, radius, h, &o.pose);
                if let Some(p) = distance_cylinder_cuboid_local(&cyl, half, &mut warm.hint) {
                    return touching_is_zero(p.dist - margin);
                }
            }
            Core::Cuboid { half: ha } => {
                let (a, b) = (
                    (&body.shape.core, &ha, &pose()),
                    (&o.shape.core, half, &o.pose),
                );
                return touching_is_zero(distance_cuboid_cuboid_dist(a, b, warm) - margin);
            }
            _ => {}
        }
    }
    distance_unchecked(&body.shape, &pose(), &o.shape, &o.pose, warm).distance
}

/// The nearest obstacle of one body and its distance, `(inf, usize::MAX)` when every
/// obstacle is allowed (the caller has stored the body's new bounding centre with
/// [`BodyState::set_center`]). `moved`: how far any point of the body can have moved
/// since the last query (`None`: cold). `query(o, Some(warm))` is the
/// exact distance to `o`, `query(o, None)` a cheap lower bound on it.
///
/// Warm, the bound on pair `h` is its carried value less the body's travel since, and
/// last time's nearest obstacle (the smallest bound) is queried first; cold, the cheap
/// bounds order them. A pair is queried only when its bound is not above the best
/// distance so far; with `warm_bound`, the cheap bound is tried before that. Ties go to
/// the lower obstacle index, as in the plain loop.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn nearest_obstacle<Q>(
    state: &mut BodyState,
    moved: Option<Real>,
    obstacles: &[Obstacle],
    skip: &[bool],
    pairs: &mut [PairState],
    warm_bound: bool,
    mut query: Q,
) -> (Real, usize)
where
    Q: FnMut(&Obstacle, Option<&mut WarmStart>) -> Real,
{
    let (first, travel) = match moved {
        Some(m) => (state.nearest, state.travel + m),
        None => {
            let mut first = usize::MAX;
            let mut first_bound = Real::INFINITY;
            for (h, ((o, &sk), p)) in obstacles.iter().zip(skip).zip(pairs.iter_mut()).enumerate() {
                if sk {
                    p.carried = Real::INFINITY;
                    continue;
                }
                let b = query(o, None);
                p.carried = b;
                if b < first_bound || first == usize::MAX {
                    first_bound = b;
                    first = h;
                }
            }
            (first, 0.0)
        }
    };
    state.travel = travel;
    let (Some(o), Some(p)) = (obstacles.get(first), pairs.get_mut(first)) else {
        state.nearest = usize::MAX;
        return (Real::INFINITY, usize::MAX); // every obstacle allowed: adds 1/(inf + δ) = 0
    };
    let mut best = query(o, Some(&mut p.warm));
    p.carried = best + travel;
    let mut best_h = first;
    for (h, ((o, &sk), p)) in obstacles.iter().zip(skip).zip(pairs.iter_mut()).enumerate() {
        if h == first || sk || p.carried - travel > best {
            continue;
        }
        if warm_bound && moved.is_some() {
            // The carried bound is too weak: try the cheap one before the query.
            let b = query(o, None);
            if b > best {
                p.carried = p.carried.max(b + travel);
                continue;
            }
        }
        let d = query(o, Some(&mut p.warm));
        p.carried = d + travel;
        if d < best || (d == best && h < best_h) {
            best = d;
            best_h = h;
        }
    }
    state.nearest = best_h;
    (best, best_h)
}

/// Moving body `j`'s rows: the body, its allowed-contact flags and pair states (one per
/// obstacle), its carried state and its result slot.
#[allow(clippy::type_complexity)]
#[inline(always)]
fn body_rows<'a>(
    w: &'a CollisionWorld,
    pairs: &'a mut [PairState],
    states: &'a mut [BodyState],
    best: &'a mut [(Real, usize)],
    j: usize,
) -> Option<(
    &'a Body,
    &'a [bool],
    &'a mut [PairState],
    &'a mut BodyState,
    &'a mut (Real, usize),
)> {
    let nh = w.obstacles.len();
    Some((
        w.bodies.get(j)?,
        w.skip.get(j * nh..(j + 1) * nh)?,
        pairs.get_mut(j * nh..(j + 1) * nh)?,
        states.get_mut(j)?,
        best.get_mut(j)?,
    ))
}

/// The cylinder pass: each cylinder's nearest box by [`nearest_obstacle`], the exact
/// distances by the cylinder–box routes in the box frame, the cheap bounds computed
/// there too: the bounding sphere against the box and the cylinder's separation along
/// each box axis (`|c_k| − h_k − (half |a_k| + r |e_k × a|)`).
fn cylinder_pass(w: &CollisionWorld, data: &Data, scratch: &mut CollisionScratch, placed: bool) {
    let nh = w.obstacles.len();
    let obstacles = &w.obstacles[..nh];
    for row in &w.field_rows.cylinders {
        let rows = body_rows(
            w,
            &mut scratch.pairs,
            &mut scratch.states,
            &mut scratch.best,
            row.j,
        );
        let (Some((body, skip, pairs, state, out)), Some(omi)) = (rows, data.omi.get(row.body))
        else {
            continue;
        };
        let c = omi.act_point(&row.center);
        let axis = omi.rot * row.axis;
        let bound_radius = body.shape.bound_radius;
        let moved = placed.then(|| {
            let turn = scratch
                .turns
                .get(row.body)
                .copied()
                .unwrap_or(Real::INFINITY);
            (c - state.prev_center).norm() + bound_radius * turn + CARRY_MARGIN
        });
        state.set_center(&c);
        let mut pose = || omi.mul(&body.offset);
        let query = |o: &Obstacle, warm: Option<&mut WarmStart>| -> Real {
            if let Some(wh) = warm {
                return exact(body, &c, &axis, &mut pose, o, wh);
            }
            let Core::Cuboid { half } = &o.shape.core else {
                return Real::NEG_INFINITY; // (the pass runs only when all are boxes)
            };
            let cyl = LocalCylinder::from_world(&c, &axis, row.radius, row.half, &o.pose);
            let mut lb = (cyl.centre - clamp_box(&cyl.centre, half)).norm() - bound_radius;
            for k in 0..3 {
                let mut e = Vec3::zeros();
                e[k] = 1.0;
                let extent = row.half * cyl.axis[k].abs() + row.radius * e.cross(&cyl.axis).norm();
                lb = lb.max(cyl.centre[k].abs() - half[k] - extent);
            }
            lb - o.shape.radius
        };
        *out = nearest_obstacle(state, moved, obstacles, skip, pairs, true, query);
    }
}

/// Spheres per step of the sphere pass.
const SPHERE_LANES: usize = 4;

/// The sphere pass: the distance of each sphere row to every box, four spheres at a
/// time, lane by lane the same IEEE operations as [`distance_ball_cuboid_dist`] (so the same
/// values), nearest kept with ties to the lower obstacle index. Written once over
/// `[f64; 4]`; compiled for the baseline (two SSE2 registers) and, where the CPU has it,
/// for AVX (one register), chosen at run time: the same operations either way.
fn sphere_pass(w: &CollisionWorld, data: &Data, best: &mut [(Real, usize)]) {
    #[cfg(target_arch = "x86_64")]
    if w.field_rows.avx {
        // SAFETY: `avx` is set only where `is_x86_feature_detected!("avx")` said so
        // (`field_rows`), so the CPU running this has the feature the function is
        // compiled for.
        #[allow(unsafe_code)]
        unsafe {
            sphere_pass_avx(w, data, best)
        };
        return;
    }
    sphere_pass_lanes(w, data, best);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn sphere_pass_avx(w: &CollisionWorld, data: &Data, best: &mut [(Real, usize)]) {
    sphere_pass_lanes(w, data, best);
}

#[inline(always)]
fn sphere_pass_lanes(w: &CollisionWorld, data: &Data, best: &mut [(Real, usize)]) {
    const L: usize = SPHERE_LANES;
    let rows = &w.field_rows.spheres;
    for chunk in rows.chunks(L) {
        // A short last chunk repeats its last row in the spare lanes (results unused).
        let Some(last) = chunk.last() else { continue };
        let row = |i: usize| chunk.get(i).unwrap_or(last);
        let mut c = [[0.0; L]; 3];
        let mut radius = [0.0; L];
        let mut all_placed = true;
        for i in 0..L {
            let s = row(i);
            let Some(omi) = data.omi.get(s.body) else {
                all_placed = false;
                break;
            };
            let p = omi.act_point(&s.center);
            (c[0][i], c[1][i], c[2][i]) = (p.x, p.y, p.z);
            radius[i] = s.radius;
        }
        if !all_placed {
            continue;
        }
        let mut near = [Real::INFINITY; L];
        let mut near_h = [usize::MAX; L];
        for (h, o) in w.field_rows.boxes.iter().enumerate() {
            let mut dist = [0.0; L];
            for i in 0..L {
                // `rot.tr_mul(p − trans)`, then `(local − clamp_box(local)).norm()`.
                let d = [
                    c[0][i] - o.trans.x,
                    c[1][i] - o.trans.y,
                    c[2][i] - o.trans.z,
                ];
                let out = |k: usize| {
                    let v = d[0] * o.rot[(0, k)] + d[1] * o.rot[(1, k)] + d[2] * o.rot[(2, k)];
                    // `minpd` / `maxpd`: the clamp's values for finite `v`.
                    let hi = if v < o.half[k] { v } else { o.half[k] };
                    let clamped = if hi > -o.half[k] { hi } else { -o.half[k] };
                    v - clamped
                };
                let (ex, ey, ez) = (out(0), out(1), out(2));
                dist[i] = (ex * ex + ey * ey + ez * ez).sqrt() - (radius[i] + o.radius);
            }
            for i in 0..L {
                let d = touching_is_zero(dist[i]);
                if d < near[i] {
                    near[i] = d;
                    near_h[i] = h;
                }
            }
        }
        for (i, s) in chunk.iter().enumerate() {
            if let Some(b) = best.get_mut(s.j) {
                *b = (near[i], near_h[i]);
            }
        }
    }
}

pub(crate) fn sample(
    w: &CollisionWorld,
    _model: &Model,
    data: &Data,
    scratch: &mut CollisionScratch,
    delta: Real,
) -> SampleField {
    if !data.omi.iter().all(Se3::is_finite) {
        return SampleField::non_finite();
    }
    let nh = w.obstacles.len();
    let mut field = empty_field();
    if nh == 0 {
        return field;
    }
    // The largest displacement of any point of a body since the last query is at most
    // `|Δc| + ρ · turn` (`c` its bounding centre, `ρ` its core's bounding radius: the
    // dilation radius turns unchanged), `inf` without a last query.
    let placed = scratch.placed;
    for (b, omi) in data.omi.iter().enumerate() {
        scratch.turns[b] = if placed {
            turn(&omi.rot, &scratch.prev_rot[b])
        } else {
            Real::INFINITY
        };
        scratch.prev_rot[b] = omi.rot;
    }
    scratch.placed = true;
    // Each body's nearest obstacle into `best` (a body every obstacle is allowed to
    // touch adds nothing), then the sum in body order, as the plain loop adds it.
    scratch
        .best
        .iter_mut()
        .for_each(|b| *b = (Real::INFINITY, usize::MAX));
    sphere_pass(w, data, &mut scratch.best);
    cylinder_pass(w, data, scratch, placed);
    let turns = &scratch.turns;
    let obstacles = &w.obstacles[..nh];
    for &j in &w.field_rows.general {
        let rows = body_rows(
            w,
            &mut scratch.pairs,
            &mut scratch.states,
            &mut scratch.best,
            j,
        );
        let Some((body, skip, pairs, state, out)) = rows else {
            continue;
        };
        let Some(mb) = body.body else { continue };
        let Some(omi) = data.omi.get(mb) else {
            continue;
        };
        // The bounding centre is the shape's origin for every core but a hull's.
        let c = omi.act_point(&body.center);
        let axis = if matches!(body.shape.core, Core::Cylinder { .. }) {
            omi.rot * body.axis
        } else {
            Vec3::zeros()
        };
        let mut placement = None;
        let mut pose = || *placement.get_or_insert_with(|| omi.mul(&body.offset));
        let r = body.shape.bound_radius;
        let rho = r - body.shape.radius;
        let moved = placed.then(|| {
            let t = if rho > 0.0 {
                rho * turns.get(mb).copied().unwrap_or(Real::INFINITY)
            } else {
                0.0
            };
            (c - state.prev_center).norm() + t + CARRY_MARGIN
        });
        state.set_center(&c);
        let point = matches!(body.shape.core, Core::Point);
        let query = |o: &Obstacle, warm: Option<&mut WarmStart>| match warm {
            Some(wh) => exact(body, &c, &axis, &mut pose, o, wh),
            None => lower_bound(&c, r, &body.shape, &mut pose, o),
        };
        *out = nearest_obstacle(state, moved, obstacles, skip, pairs, !point, query);
    }
    for (j, &(best, best_h)) in scratch.best.iter().enumerate() {
        if best_h != usize::MAX {
            accumulate(&mut field, j, best, best_h, delta);
        }
    }
    field
}

impl CollisionWorld {
    /// The field at the configuration whose forward kinematics is in `data.omi`.
    /// Non-finite placements give a NaN `cost` and `min_clearance` (use
    /// [`CollisionWorld::try_sample`] for an error instead).
    pub fn sample(
        &self,
        model: &Model,
        data: &Data,
        scratch: &mut CollisionScratch,
        delta: Real,
    ) -> SampleField {
        sample(self, model, data, scratch, delta)
    }

    /// [`CollisionWorld::sample`], with non-finite placements an error.
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] when a body placement in `data.omi` is not finite.
    pub fn try_sample(
        &self,
        model: &Model,
        data: &Data,
        scratch: &mut CollisionScratch,
        delta: Real,
    ) -> crate::Result<SampleField> {
        if !data.omi.iter().all(Se3::is_finite) {
            return Err(crate::Error::NonFinite {
                what: "body placements (data.omi)".into(),
            });
        }
        Ok(self.sample(model, data, scratch, delta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::forward_kinematics;
    use crate::collision::{CollisionOptions, ObstacleSpec, ShapeSpec};
    use crate::math::Mat3;

    /// The sphere pass's builds (baseline, and AVX where the CPU has it) give the same
    /// bits as each other and as the scalar point–box closed form, over boxes turned
    /// about oblique axes and configurations across the joint ranges.
    #[test]
    fn sphere_pass_builds_agree_with_the_closed_form() {
        let (model, geometry) =
            crate::io::urdf::panda_with_geometry(&crate::io::ModelOptions::default())
                .expect("panda");
        let turned = |axis: [Real; 3], angle: Real| {
            *nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Unit::new_normalize(Vec3::from(axis)),
                angle,
            )
            .matrix()
        };
        let b = |id: &str, size: [Real; 3], p: [Real; 3], rot: Mat3| ObstacleSpec {
            id: id.into(),
            shape: ShapeSpec::Box { size },
            pose: Se3::new(rot, Vec3::from(p)),
        };
        let boxes = [
            b(
                "table",
                [1.2, 1.2, 0.04],
                [0.45, 0.0, -0.02],
                Mat3::identity(),
            ),
            b(
                "wall",
                [0.04, 1.0, 1.0],
                [0.7, 0.0, 0.5],
                turned([0.3, 1.0, 0.2], 0.4),
            ),
            b(
                "shelf",
                [0.3, 0.2, 0.02],
                [0.45, 0.35, 0.55],
                turned([1.0, 0.0, 0.0], 0.3),
            ),
            b(
                "crate",
                [0.2, 0.3, 0.25],
                [0.3, -0.3, 0.4],
                turned([0.2, 0.5, 1.0], 0.7),
            ),
        ];
        // One body point more: a short last step of lanes.
        let mut options = CollisionOptions::default();
        options
            .body_points
            .insert("panda_link5".into(), vec![[0.0, 0.03, -0.1, 0.05]]);
        let mut world = CollisionWorld::new(&model, &geometry, &boxes, &options).expect("world");
        let rows = world.field_rows.spheres.clone();
        assert!(
            rows.len() > 20 && !rows.len().is_multiple_of(SPHERE_LANES),
            "{}",
            rows.len()
        );
        let (lo, hi) = (model.lower_limits(), model.upper_limits());
        let mut data = Data::new(&model);
        let n = world.num_bodies();
        let avx = world.field_rows.avx;
        let mut compared = 0;
        for k in 0..500 {
            let q: Vec<Real> = (0..model.nq())
                .map(|i| {
                    let t = 0.5 + 0.5 * ((k * (i + 3)) as Real * 0.37 + i as Real).sin();
                    lo[i] + t * (hi[i] - lo[i])
                })
                .collect();
            forward_kinematics(&model, &mut data, &q).expect("fk");
            let mut builds = Vec::new();
            for use_avx in [false, true] {
                if use_avx && !avx {
                    continue;
                }
                world.field_rows.avx = use_avx;
                let mut best = vec![(Real::INFINITY, usize::MAX); n];
                sphere_pass(&world, &data, &mut best);
                builds.push(best);
            }
            for best in &builds {
                for s in &rows {
                    let c = data.omi[s.body].act_point(&s.center);
                    let mut near = (Real::INFINITY, usize::MAX);
                    for (h, o) in world.obstacles.iter().enumerate() {
                        let Core::Cuboid { half } = &o.shape.core else {
                            unreachable!()
                        };
                        let d = touching_is_zero(
                            distance_ball_cuboid_dist(&c, &o.pose, half)
                                - (s.radius + o.shape.radius),
                        );
                        if d < near.0 {
                            near = (d, h);
                        }
                    }
                    let (d, h) = best[s.j];
                    assert_eq!(
                        (d.to_bits(), h),
                        (near.0.to_bits(), near.1),
                        "sphere {}",
                        s.j
                    );
                    compared += 1;
                }
            }
        }
        world.field_rows.avx = avx;
        assert!(compared >= 500 * rows.len());
    }
}
