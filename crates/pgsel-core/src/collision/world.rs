//! The immutable collision world built from a model and a scene, its per-thread
//! scratch, and the results and filters its queries use.

use super::bodies::{build_bodies, Body, MeshFile};
use super::distance::{distance, PairDistance};
use super::field_state::{field_rows, BodyState, FieldRows, PairState};
use super::obstacles::{shape_from_spec, Obstacle};
use super::shape::ConvexShape;
use super::spec::{CollisionOptions, ObstacleSpec, ShapeSpec};
use super::travel::{BetweenScratch, TravelBounds};
use super::warm::{PairWarmStarts, WarmStart};
use crate::math::{Mat3, Real, Vec3};
use crate::model::{Data, GeometryModel, Model};
use crate::spatial::Se3;

/// The immutable collision world: robot bodies (those an active joint moves, then those
/// fixed to the base), obstacles, and the pair filters.
#[derive(Clone, Debug)]
pub struct CollisionWorld {
    /// Moving bodies first (`0..num_moving`), then the base-fixed ones.
    pub(super) bodies: Vec<Body>,
    pub(super) num_moving: usize,
    /// Model bodies (`data.omi.len()`).
    pub(super) num_model_bodies: usize,
    pub(super) obstacles: Vec<Obstacle>,
    /// `num_moving × num_obstacles`, true where `allowed_contacts` removes the pair.
    pub(super) skip: Vec<bool>,
    /// Per moving body: exempt from the object check (the hand and below).
    pub(super) hand: Vec<bool>,
    /// World placements of the base-fixed bodies.
    pub(super) fixed_poses: Vec<Se3>,
    /// Self-collision candidate pairs `(a, b)`, `a < b`: bodies of model bodies that are
    /// not the same nor parent and child, minus `allowed_self_contacts`; ordered by
    /// their pair of rigid groups.
    pub(super) self_pairs: Vec<(usize, usize)>,
    /// Rigid groups (the bodies of one model body, or of the base) in bounding spheres,
    /// and each body's group.
    pub(super) groups: Vec<Group>,
    pub(super) group_of: Vec<usize>,
    /// Per pair of groups with candidate pairs: the groups and the range of `self_runs`
    /// between them.
    pub(super) group_pairs: Vec<(usize, usize, std::ops::Range<usize>)>,
    /// Runs of `self_pairs` with the same first body: that body, the other group, the
    /// range.
    pub(super) self_runs: Vec<(usize, usize, std::ops::Range<usize>)>,
    /// The field's passes over the moving bodies (see `field::sample`).
    pub(super) field_rows: FieldRows,
    /// Per candidate pair (as `self_pairs`): what its test in the run loop reads.
    pub(super) self_rows: Vec<SelfPairRow>,
    /// The moving bodies' travel bounds between samples (`between.rs`), and the rigid
    /// groups'.
    pub(super) travel: TravelBounds,
    pub(super) group_travel: TravelBounds,
    /// The mesh files the bodies were built from, in element order.
    meshes: std::sync::Arc<[MeshFile]>,
}

/// The bodies of one model body (`None`: the base) inside a sphere of that frame.
#[derive(Debug, Clone)]
pub(super) struct Group {
    pub(super) body: Option<usize>,
    pub(super) center: Vec3,
    pub(super) radius: Real,
}

/// A candidate self-collision pair as the run loop reads it: its bodies, their lever
/// arms, whether `x` is in the pair's first group.
#[derive(Debug, Clone)]
pub(crate) struct SelfPairRow {
    pub x: usize,
    pub y: usize,
    pub lever_x: Real,
    pub lever_y: Real,
    pub x_in_first: bool,
}

/// Per-thread scratch: GJK warm starts per (body, obstacle) pair and pose buffers. Make
/// one per thread with [`CollisionWorld::scratch`]; the queries allocate nothing.
#[derive(Debug, Clone)]
pub struct CollisionScratch {
    /// Per (moving body, obstacle): the field's carried bound and warm start.
    pub(super) pairs: Vec<PairState>,
    /// Whether `states` and `prev_rot` hold the last query's placements.
    pub(super) placed: bool,
    /// Per moving body: the field's carried state.
    pub(super) states: Vec<BodyState>,
    /// Per moving body: its distance to its nearest obstacle at this query, and which.
    pub(super) best: Vec<(Real, usize)>,
    /// Per model body: its last rotation, and its turn since (see `warm::turn`).
    pub(super) prev_rot: Vec<Mat3>,
    pub(super) turns: Vec<Real>,
    pub(super) poses: Vec<Se3>,
    /// Per body: whether `poses` holds its placement for the current query.
    pub(super) posed: Vec<bool>,
    /// Per body: its bounding-sphere centre, valid where `centered`.
    pub(super) centers: Vec<Vec3>,
    pub(super) centered: Vec<bool>,
    pub(super) self_state: SelfState,
    /// The between-samples certifier's buffers and recorded rows.
    pub(super) between: BetweenScratch,
}

/// The self-collision check's state carried between queries (see `self_collision::self_collision`).
#[derive(Debug, Clone)]
pub(super) struct SelfState {
    /// Whether the rest holds a previous query.
    pub(super) placed: bool,
    /// Per rigid group: its last world centre and rotation; its cumulative centre travel
    /// and turn (rad).
    pub(super) centers: Vec<Vec3>,
    pub(super) rots: Vec<Mat3>,
    pub(super) moved: Vec<[Real; 2]>,
    /// Per group pair and per candidate body pair: a lower bound on the distance plus
    /// the two groups' travel when it was computed.
    pub(super) group_bound: Vec<Real>,
    pub(super) pair_bound: Vec<Real>,
    /// Per candidate body pair: its warm start.
    pub(super) warm: PairWarmStarts,
}

impl CollisionScratch {
    /// Forget the warm starts and the carried bounds of the field and of the
    /// self-collision check (the next query is a cold one; results do not change beyond
    /// [`GJK_TOLERANCE`](super::GJK_TOLERANCE)).
    pub fn reset(&mut self) {
        self.pairs
            .iter_mut()
            .for_each(|p| p.warm = WarmStart::cold());
        self.placed = false;
        self.self_state.placed = false;
        self.between.forget();
    }
}

/// The field at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleField {
    /// `Σ_j 1 / (min_h d(body_j, obstacle_h) + δ)` for this sample.
    pub cost: Real,
    /// Smallest distance over all pairs (`inf` without obstacles).
    pub min_clearance: Real,
    /// The pair at `min_clearance`: (body index, obstacle index).
    pub closest: Option<(usize, usize)>,
    /// A pair at distance 0 (touching or overlapping), if any: the first body, with its
    /// lowest-index obstacle at distance 0.
    pub contact: Option<(usize, usize)>,
}

impl SampleField {
    /// The field of non-finite poses: NaN cost and clearance, no pair.
    pub(crate) fn non_finite() -> Self {
        Self {
            cost: Real::NAN,
            min_clearance: Real::NAN,
            closest: None,
            contact: None,
        }
    }
}

/// The rigid groups of `bodies` (in order of first appearance) and each body's group.
fn rigid_groups(bodies: &[Body]) -> (Vec<Group>, Vec<usize>) {
    let mut groups: Vec<Group> = Vec::new();
    let mut group_of = Vec::with_capacity(bodies.len());
    let mut members: Vec<Vec<usize>> = Vec::new();
    for (j, b) in bodies.iter().enumerate() {
        let g = match groups.iter().position(|g| g.body == b.body) {
            Some(g) => g,
            None => {
                groups.push(Group {
                    body: b.body,
                    center: Vec3::zeros(),
                    radius: 0.0,
                });
                members.push(Vec::new());
                groups.len() - 1
            }
        };
        members[g].push(j);
        group_of.push(g);
    }
    for (g, m) in groups.iter_mut().zip(&members) {
        let n = m.len() as Real;
        g.center = m.iter().fold(Vec3::zeros(), |a, &j| a + bodies[j].center) / n;
        g.radius = m
            .iter()
            .map(|&j| (bodies[j].center - g.center).norm() + bodies[j].shape.bound_radius)
            .fold(0.0, Real::max);
    }
    (groups, group_of)
}

/// The rigid groups' travel bounds: those of their bounding spheres' centres. The
/// certifier tests groups only by the distance between their spheres (or a sphere and a
/// body's), and a sphere's distance to anything changes no faster than its centre moves.
fn group_travel(model: &Model, groups: &[Group]) -> TravelBounds {
    TravelBounds::of_spheres(model, groups.iter().map(|g| (g.body, g.center, 0.0)))
}

fn unknown(what: String, message: String) -> crate::Error {
    crate::Error::InvalidArgument { what, message }
}

impl CollisionWorld {
    /// Build from the model's collision elements in `geometry` (mesh URIs resolved and
    /// meshes loaded now) and obstacles.
    ///
    /// # Errors
    /// A mesh that does not resolve or load, or is degenerate (naming the link, and the
    /// URI or the file); a `geometry` of another model; a
    /// bad obstacle shape (naming `obstacles[i]`), a duplicate obstacle id; an unknown
    /// link or obstacle id in the options (naming it).
    pub fn new(
        model: &Model,
        geometry: &GeometryModel,
        obstacles: &[ObstacleSpec],
        options: &CollisionOptions,
    ) -> crate::Result<Self> {
        let (all, meshes) = build_bodies(model, geometry, &options.body_points)?;
        let (moving, fixed): (Vec<_>, Vec<_>) = all.into_iter().partition(|b| b.body.is_some());
        let num_moving = moving.len();
        let mut bodies = moving;
        bodies.extend(fixed);
        let fixed_poses = bodies[num_moving..]
            .iter()
            .map(|b| model.base.mul(&b.offset))
            .collect();

        let mut obs = Vec::with_capacity(obstacles.len());
        for (i, o) in obstacles.iter().enumerate() {
            let what = format!("obstacles[{i}] ({})", o.id);
            if !o.pose.is_finite() {
                return Err(crate::Error::NonFinite {
                    what: format!("{what}.pose"),
                });
            }
            if obstacles[..i].iter().any(|p| p.id == o.id) {
                return Err(unknown(
                    format!("{what}.id"),
                    format!("duplicate obstacle id '{}'", o.id),
                ));
            }
            obs.push(Obstacle::new(
                &o.id,
                shape_from_spec(&o.shape, &what)?,
                o.pose,
            ));
        }

        let link_of = |name: &str, what: String| -> crate::Result<usize> {
            model
                .links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| unknown(what, format!("the robot has no link '{name}'")))
        };
        let nh = obs.len();
        let mut skip = vec![false; num_moving * nh];
        for (i, (link, id)) in options.allowed_contacts.iter().enumerate() {
            let k = link_of(link, format!("allowed_contacts[{i}].link"))?;
            let h = obs.iter().position(|o| &o.id == id).ok_or_else(|| {
                unknown(
                    format!("allowed_contacts[{i}].obstacle"),
                    format!("no obstacle with id '{id}'"),
                )
            })?;
            for (j, b) in bodies[..num_moving].iter().enumerate() {
                if b.link_index == k {
                    skip[j * nh + h] = true;
                }
            }
        }
        let mut allowed_links = Vec::new();
        for (i, (a, b)) in options.allowed_self_contacts.iter().enumerate() {
            let ka = link_of(a, format!("allowed_self_contacts[{i}][0]"))?;
            let kb = link_of(b, format!("allowed_self_contacts[{i}][1]"))?;
            allowed_links.push((ka.min(kb), ka.max(kb)));
        }

        let group = |b: &Body| b.body.map_or(-1, |i| i as i64);
        let mut self_pairs = Vec::new();
        for a in 0..bodies.len() {
            for b in a + 1..bodies.len() {
                let (ba, bb) = (&bodies[a], &bodies[b]);
                if (group(ba) - group(bb)).abs() <= 1 {
                    continue;
                }
                let key = (
                    ba.link_index.min(bb.link_index),
                    ba.link_index.max(bb.link_index),
                );
                if allowed_links.contains(&key) {
                    continue;
                }
                self_pairs.push((a, b));
            }
        }
        let (groups, group_of) = rigid_groups(&bodies);
        let levers: Vec<Real> = bodies
            .iter()
            .zip(&group_of)
            .map(|(b, &g)| {
                (b.center - groups[g].center).norm() + b.shape.bound_radius - b.shape.radius
            })
            .collect();
        let key =
            |&(a, b): &(usize, usize)| (group_of[a].min(group_of[b]), group_of[a].max(group_of[b]));
        self_pairs.sort_by_key(|p| (key(p), *p));
        // Runs of pairs sharing their first body, within runs of pairs sharing groups.
        let mut self_runs: Vec<(usize, usize, std::ops::Range<usize>)> = Vec::new();
        let mut group_pairs: Vec<(usize, usize, std::ops::Range<usize>)> = Vec::new();
        for (i, p) in self_pairs.iter().enumerate() {
            let (ga, gb) = key(p);
            let other = if group_of[p.0] == ga { gb } else { ga };
            let new_group_pair =
                !matches!(group_pairs.last(), Some((a, b, _)) if (*a, *b) == (ga, gb));
            match self_runs.last_mut() {
                Some((a, _, r)) if !new_group_pair && *a == p.0 => r.end = i + 1,
                _ => self_runs.push((p.0, other, i..i + 1)),
            }
            let run = self_runs.len() - 1;
            match group_pairs.last_mut() {
                Some((_, _, r)) if !new_group_pair => r.end = run + 1,
                _ => group_pairs.push((ga, gb, run..run + 1)),
            }
        }

        let self_rows = self_pairs
            .iter()
            .map(|p| SelfPairRow {
                x: p.0,
                y: p.1,
                lever_x: levers[p.0],
                lever_y: levers[p.1],
                x_in_first: group_of[p.0] == key(p).0,
            })
            .collect();

        let tcp_body = model.frames[model.tcp_frame].body;
        let tcp_link = model.links.iter().position(|l| l.frame == model.tcp_frame);
        let below_tcp = |mut k: usize| -> bool {
            loop {
                if Some(k) == tcp_link {
                    return true;
                }
                match model.links[k].parent {
                    Some(p) => k = p,
                    None => return false,
                }
            }
        };
        let field_rows = field_rows(&bodies[..num_moving], &obs, &skip);
        let hand = bodies[..num_moving]
            .iter()
            .map(|b| (tcp_body.is_some() && b.body == tcp_body) || below_tcp(b.link_index))
            .collect();

        let travel = TravelBounds::new(model, &bodies[..num_moving]);
        let group_travel = group_travel(model, &groups);
        Ok(Self {
            bodies,
            num_moving,
            num_model_bodies: model.nq(),
            obstacles: obs,
            skip,
            hand,
            fixed_poses,
            self_pairs,
            groups,
            group_of,
            group_pairs,
            self_runs,
            field_rows,
            self_rows,
            travel,
            group_travel,
            meshes: meshes.into(),
        })
    }

    /// The file a collision mesh URI of the robot was read from when this world was
    /// built, and the SHA-256 of the bytes read (`None`: no body was built from it, e.g.
    /// its link has body points).
    pub(crate) fn mesh_file(&self, uri: &str) -> Option<(&std::path::Path, &str)> {
        self.meshes
            .iter()
            .find(|m| m.uri == uri)
            .map(|m| (m.path.as_path(), m.sha256.as_str()))
    }

    /// This world with the collision bodies re-placed for `moved`, a copy of `model` (the
    /// model this world was built from) whose link frames differ, such as
    /// [`Model::with_locked_values`] makes when a gripper's fingers open: each body of a
    /// moved link is carried by its link's motion `P_after · P_before⁻¹`, and everything
    /// derived from the bodies' placements (rigid groups, self-collision levers, the
    /// field's rows) is derived again. Shapes, meshes and obstacles are shared as built, so
    /// this is much cheaper than [`CollisionWorld::new`] and gives the same world up to
    /// rounding.
    pub fn with_moved_frames(&self, model: &Model, moved: &Model) -> CollisionWorld {
        let mut w = self.clone();
        let mut any = false;
        for b in &mut w.bodies {
            let (Some(lb), Some(la)) =
                (model.links.get(b.link_index), moved.links.get(b.link_index))
            else {
                continue;
            };
            let before = model.frames[lb.frame].placement;
            let after = moved.frames[la.frame].placement;
            if before == after {
                continue;
            }
            any = true;
            let k = after.mul(&before.inverse());
            b.offset = k.mul(&b.offset);
            b.center = k.act_point(&b.center);
            b.axis = k.rot * b.axis;
        }
        if !any {
            return w;
        }
        w.fixed_poses = w.bodies[w.num_moving..]
            .iter()
            .map(|b| moved.base.mul(&b.offset))
            .collect();
        let (groups, group_of) = rigid_groups(&w.bodies);
        for row in &mut w.self_rows {
            let lever = |j: usize| {
                let b = &w.bodies[j];
                (b.center - groups[group_of[j]].center).norm() + b.shape.bound_radius
                    - b.shape.radius
            };
            row.lever_x = lever(row.x);
            row.lever_y = lever(row.y);
        }
        w.groups = groups;
        w.group_of = group_of;
        w.field_rows = field_rows(&w.bodies[..w.num_moving], &w.obstacles, &w.skip);
        w.travel = TravelBounds::new(moved, &w.bodies[..w.num_moving]);
        w.group_travel = group_travel(moved, &w.groups);
        w
    }

    /// Per-thread scratch for this world.
    pub fn scratch(&self) -> CollisionScratch {
        CollisionScratch {
            pairs: vec![PairState::default(); self.num_moving * self.obstacles.len()],
            placed: false,
            states: vec![BodyState::default(); self.num_moving],
            best: vec![(Real::INFINITY, usize::MAX); self.num_moving],
            prev_rot: vec![Mat3::zeros(); self.num_model_bodies],
            turns: vec![0.0; self.num_model_bodies],
            poses: vec![Se3::identity(); self.bodies.len()],
            posed: vec![false; self.bodies.len()],
            centers: vec![Vec3::zeros(); self.bodies.len()],
            centered: vec![false; self.bodies.len()],
            self_state: SelfState {
                placed: false,
                centers: vec![Vec3::zeros(); self.groups.len()],
                rots: vec![Mat3::zeros(); self.groups.len()],
                moved: vec![[0.0; 2]; self.groups.len()],
                group_bound: vec![Real::NEG_INFINITY; self.group_pairs.len()],
                pair_bound: vec![Real::NEG_INFINITY; self.self_pairs.len()],
                warm: PairWarmStarts::default(),
            },
            between: BetweenScratch::new(
                (self.num_moving, self.bodies.len(), self.groups.len()),
                self.self_pairs.len(),
                self.num_model_bodies,
            ),
        }
    }

    /// Number of moving bodies (the field's bodies, `0..num_bodies()`).
    pub fn num_bodies(&self) -> usize {
        self.num_moving
    }

    /// Number of bodies fixed to the base (indices `num_bodies()..`, self-collision only).
    pub fn num_fixed_bodies(&self) -> usize {
        self.bodies.len() - self.num_moving
    }

    /// Number of obstacles.
    pub fn num_obstacles(&self) -> usize {
        self.obstacles.len()
    }

    /// The link name of body `b` (moving or fixed).
    ///
    /// # Panics
    /// When `b >= num_bodies() + num_fixed_bodies()`.
    pub fn body_link(&self, b: usize) -> &str {
        &self.bodies[b].link
    }

    /// The shape of body `b`, in its own frame.
    pub fn body_shape(&self, b: usize) -> &ConvexShape {
        &self.bodies[b].shape
    }

    /// True when body `b` (moving) is part of the hand, exempt from the object check.
    pub fn is_hand_body(&self, b: usize) -> bool {
        self.hand[b]
    }

    /// The obstacle id of obstacle `h`.
    pub fn obstacle_id(&self, h: usize) -> &str {
        &self.obstacles[h].id
    }

    /// The shape of obstacle `h`, in its own frame.
    pub fn obstacle_shape(&self, h: usize) -> &ConvexShape {
        &self.obstacles[h].shape
    }

    /// The world placement of obstacle `h`.
    pub fn obstacle_pose(&self, h: usize) -> &Se3 {
        &self.obstacles[h].pose
    }

    /// True when `allowed_contacts` removes the pair (moving body `b`, obstacle `h`).
    pub fn is_allowed_contact(&self, b: usize, h: usize) -> bool {
        self.skip[b * self.obstacles.len() + h]
    }

    /// World placement of body `b` (moving or fixed) at the configuration whose forward
    /// kinematics is in `data.omi`.
    pub fn body_pose(&self, model: &Model, data: &Data, b: usize) -> Se3 {
        if b < self.num_moving {
            self.bodies[b].pose(model, &data.omi)
        } else {
            self.fixed_poses[b - self.num_moving]
        }
    }

    /// The plain (cold, unpruned) distance of moving body `b` to obstacle `h`.
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] when the pose is not finite.
    pub fn pair_distance(
        &self,
        model: &Model,
        data: &Data,
        b: usize,
        h: usize,
    ) -> crate::Result<PairDistance> {
        let o = &self.obstacles[h];
        distance(
            &self.bodies[b].shape,
            &self.body_pose(model, data, b),
            &o.shape,
            &o.pose,
        )
    }
}

/// A held object's shape, prepared once per scene.
#[derive(Debug, Clone)]
pub struct ObjectShape {
    pub(super) shape: ConvexShape,
}

impl ObjectShape {
    /// Prepare the object's shape.
    ///
    /// # Errors
    /// As [`shape_from_spec`], naming `object.shape`.
    pub fn new(spec: &ShapeSpec) -> crate::Result<Self> {
        Ok(Self {
            shape: shape_from_spec(spec, "object.shape")?,
        })
    }

    /// The convex shape.
    pub fn shape(&self) -> &ConvexShape {
        &self.shape
    }
}

/// Self-contact pairs allowed because they touch at the seed configuration. The default
/// allows none (only `allowed_self_contacts` then).
#[derive(Debug, Clone, Default)]
pub struct SelfCollisionFilter {
    /// Per candidate pair of the world, true when allowed; empty = none allowed.
    pub(super) allowed: Vec<bool>,
}

impl SelfCollisionFilter {
    /// Number of pairs allowed because they touch at the seed.
    pub fn num_allowed(&self) -> usize {
        self.allowed.iter().filter(|a| **a).count()
    }
}
