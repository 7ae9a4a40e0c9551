//! The per-sample field (SPEC.md section 4.1, paper eq. 2) and the overlap checks of
//! section 5.
//!
//! Per moving body the nearest obstacle is found exactly, with two tricks that do not
//! change the result: a lower bound on each pair's distance (the body's bounding sphere
//! against the obstacle's box, or bounding sphere) lets a pair be skipped once the
//! body's best exact distance is below it, and every (body, obstacle) pair keeps its
//! GJK search direction from the previous sample. Ties go to the lower obstacle index,
//! as in the plain loop.

use super::distance::{distance_unchecked, ConvexShape, Core, WarmStart};
use super::distance_ball_cuboid::point_cuboid;
use super::obstacles::Obstacle;
use super::{
    CollisionScratch, CollisionWorld, ObjectShape, SampleField, SelfCollisionFilter,
    CONTACT_TOLERANCE,
};
use crate::math::{Mat3, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// A lower bound on the distance between a body (shape `shape` at `pose`, inside the
/// sphere `(c, r)`) and `o`. Against a box, also the body's separation along each of the
/// box's axes (the separating-axis bound), which is tight for elongated bodies facing a
/// box face; for spheres the point–box bound is already exact.
#[inline]
fn lower_bound(c: &Vec3, r: Real, shape: &ConvexShape, pose: &Se3, o: &Obstacle) -> Real {
    match &o.shape.core {
        Core::Cuboid { half } => {
            let mut lb = point_cuboid(c, &o.pose, half).dist - r;
            if !matches!(shape.core, Core::Point | Core::Hull { .. }) {
                // Centrally symmetric about the shape origin `pose.trans`.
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

#[inline]
fn accumulate(field: &mut SampleField, j: usize, best: Real, best_h: usize, delta: Real) {
    field.cost += 1.0 / (best + delta);
    if best < field.min_clearance {
        field.min_clearance = best;
        field.closest = Some((j, best_h));
    }
    if best == 0.0 && field.contact.is_none() {
        field.contact = Some((j, best_h));
    }
}

fn empty_field() -> SampleField {
    SampleField {
        cost: 0.0,
        min_clearance: Real::INFINITY,
        closest: None,
        contact: None,
    }
}

/// Margin (m) taken off the carried lower bounds: stored exact distances may sit up to
/// [`super::SMOOTH_GJK_PRECISION`] above the true ones (GJK on a cylinder).
const CARRY_MARGIN: Real = 1e-10;

/// The largest displacement of any point of body `j` since the placement stored in
/// `scratch` (`inf` without one): `|Δc| + ρ ‖ΔR‖_F`, `c` its bounding centre and `ρ` the
/// bounding radius of its core (the dilation radius turns with the body unchanged).
#[inline]
fn displacement(scratch: &CollisionScratch, j: usize, c: &Vec3, rot: &Mat3, rho: Real) -> Real {
    if !scratch.placed[j] {
        return Real::INFINITY;
    }
    let turn = if rho > 0.0 {
        rho * (rot - scratch.prev_rot[j]).norm()
    } else {
        0.0
    };
    (c - scratch.prev_center[j]).norm() + turn + CARRY_MARGIN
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
    for j in 0..w.num_moving {
        let body = &w.bodies[j];
        let Some(mb) = body.body else { continue };
        let omi = &data.omi[mb];
        let c = omi.act_point(&body.center);
        let point = matches!(body.shape.core, Core::Point);
        // A sphere's core has support 0 in every direction: its orientation never enters.
        let pose = if point {
            Se3::new(omi.rot, c)
        } else {
            omi.mul(&body.offset)
        };
        let r = body.shape.bound_radius;
        let moved = displacement(scratch, j, &c, &omi.rot, r - body.shape.radius);
        scratch.placed[j] = true;
        scratch.prev_center[j] = c;
        scratch.prev_rot[j] = omi.rot;
        let skip = &w.skip[j * nh..(j + 1) * nh];
        let carried = &mut scratch.carried[j * nh..(j + 1) * nh];
        let warm = &mut scratch.warm[j * nh..(j + 1) * nh];
        // `bound[h]`: a lower bound on the pair's distance now, either carried from the
        // last sample (its bound or exact distance, less how far the body moved) or,
        // without one, the geometric bound; `exact_bound[h]` when it is the distance.
        let mut first = usize::MAX;
        let mut first_bound = Real::INFINITY;
        for h in 0..nh {
            let b = if skip[h] {
                Real::INFINITY
            } else if moved.is_finite() {
                carried[h] - moved
            } else {
                lower_bound(&c, r, &body.shape, &pose, &w.obstacles[h])
            };
            carried[h] = b;
            if b < first_bound || (first == usize::MAX && !skip[h]) {
                first_bound = b;
                first = h;
            }
        }
        if first == usize::MAX {
            continue; // every obstacle allowed: the body adds 1/(inf + δ) = 0
        }
        let mut exact = |h: usize| -> Real {
            let o = &w.obstacles[h];
            if point {
                if let Core::Cuboid { half } = &o.shape.core {
                    // Sphere against box: the same operations as the pair query's closed form.
                    let d = point_cuboid(&c, &o.pose, half).dist - r - o.shape.radius;
                    return if d <= CONTACT_TOLERANCE { 0.0 } else { d };
                }
            }
            distance_unchecked(&body.shape, &pose, &o.shape, &o.pose, &mut warm[h]).distance
        };
        let mut best = exact(first);
        carried[first] = best;
        let mut best_h = first;
        for h in 0..nh {
            if h == first || skip[h] || carried[h] > best {
                continue;
            }
            if moved.is_finite() && !point {
                // The carried bound is too weak: try the geometric one before the query.
                let b = lower_bound(&c, r, &body.shape, &pose, &w.obstacles[h]);
                carried[h] = carried[h].max(b);
                if carried[h] > best {
                    continue;
                }
            }
            let d = exact(h);
            carried[h] = d;
            if d < best || (d == best && h < best_h) {
                best = d;
                best_h = h;
            }
        }
        accumulate(&mut field, j, best, best_h, delta);
    }
    field
}

pub(crate) fn sample_reference(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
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
    for j in 0..w.num_moving {
        let body = &w.bodies[j];
        let pose = body.pose(model, &data.omi);
        let mut best = Real::INFINITY;
        let mut best_h = usize::MAX;
        for (h, o) in w.obstacles.iter().enumerate() {
            if w.skip[j * nh + h] {
                continue;
            }
            let d = distance_unchecked(
                &body.shape,
                &pose,
                &o.shape,
                &o.pose,
                &mut WarmStart::cold(),
            )
            .distance;
            if d < best {
                best = d;
                best_h = h;
            }
        }
        if best_h != usize::MAX {
            accumulate(&mut field, j, best, best_h, delta);
        }
    }
    field
}

/// World placements of every body (moving, then fixed) into `poses`; false when one is
/// not finite.
fn all_poses(w: &CollisionWorld, model: &Model, data: &Data, poses: &mut [Se3]) -> bool {
    if !data.omi.iter().all(Se3::is_finite) {
        return false;
    }
    for (j, b) in w.bodies[..w.num_moving].iter().enumerate() {
        poses[j] = b.pose(model, &data.omi);
    }
    poses[w.num_moving..].copy_from_slice(&w.fixed_poses);
    true
}

/// True when `a` at `pa` and `b` at `pb` touch or overlap (bounding spheres first).
#[inline]
fn overlapping(a: &ConvexShape, pa: &Se3, b: &ConvexShape, pb: &Se3) -> bool {
    let ca = pa.act_point(&a.bound_center);
    let cb = pb.act_point(&b.bound_center);
    if (cb - ca).norm() - a.bound_radius - b.bound_radius > super::CONTACT_TOLERANCE {
        return false;
    }
    distance_unchecked(a, pa, b, pb, &mut WarmStart::cold()).penetrating
}

pub(crate) fn self_collision_filter(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
) -> SelfCollisionFilter {
    let mut poses = vec![Se3::identity(); w.bodies.len()];
    if !all_poses(w, model, data, &mut poses) {
        return SelfCollisionFilter::default();
    }
    let allowed = w
        .self_pairs
        .iter()
        .map(|&(a, b)| overlapping(&w.bodies[a].shape, &poses[a], &w.bodies[b].shape, &poses[b]))
        .collect();
    SelfCollisionFilter { allowed }
}

pub(crate) fn self_collision(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    scratch: &mut CollisionScratch,
    filter: &SelfCollisionFilter,
) -> Option<(usize, usize)> {
    let poses = &mut scratch.poses;
    if !all_poses(w, model, data, poses) {
        return None;
    }
    w.self_pairs.iter().enumerate().find_map(|(i, &(a, b))| {
        if filter.allowed.get(i).copied().unwrap_or(false) {
            return None;
        }
        overlapping(&w.bodies[a].shape, &poses[a], &w.bodies[b].shape, &poses[b]).then_some((a, b))
    })
}

pub(crate) fn object_overlap(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    _scratch: &mut CollisionScratch,
    shape: &ObjectShape,
    pose: &Se3,
) -> Option<usize> {
    if !data.omi.iter().all(Se3::is_finite) || !pose.is_finite() {
        return None;
    }
    (0..w.num_moving).find(|&j| {
        !w.hand[j]
            && overlapping(
                &w.bodies[j].shape,
                &w.bodies[j].pose(model, &data.omi),
                &shape.shape,
                pose,
            )
    })
}
