//! Collision field (issue 4): robot bodies and obstacles as convex shapes, exact
//! distances, the cost `J_C` (SPEC.md section 4.1, paper eq. 2) and the overlap checks of
//! SPEC.md section 5.
//!
//! - `bodies.rs`: one body per URDF collision element of every link an active joint
//!   moves (meshes as convex hulls, loaded in [`CollisionWorld::new`] only), or one sphere
//!   per body point where [`CollisionOptions::body_points`] names the link.
//! - `obstacles.rs`: scene shapes ([`ShapeSpec`]); halfspace polytopes become vertices.
//! - `mesh.rs`: STL/OBJ/DAE files through `mesh-loader`, hulled by parry (`hull.rs`).
//! - `shape.rs`, `warm.rs`, `closest.rs`, `gjk.rs`: what the distance routes share (the
//!   shape cores, [`ConvexShape`], the tolerances; the warm starts and route hints; the
//!   closest-point helpers; GJK).
//! - `distance.rs`: the pair query, dispatching to one `distance_<a>_<b>.rs` per pair
//!   of cores: closed forms (sphere–sphere, sphere–capsule, capsule–capsule, sphere–box,
//!   sphere–cylinder, capsule–box), the certified box–box and cylinder–box routes, and
//!   warm-started GJK for the rest. Each depends on the shared modules only. Distances
//!   are 0 on contact or overlap, with a penetration flag.
//! - `field.rs`: [`CollisionWorld::sample`], per body the nearest obstacle, with
//!   bounding-volume pruning (exact: a pair is skipped only when a lower bound on its
//!   distance exceeds the body's best distance so far), lower bounds carried between
//!   samples and warm starts per pair.
//! - `self_collision.rs`: the self-collision check with rigid-group spheres and carried
//!   bounds; `object_check.rs`: the object check; `overlap.rs`: their pair test.
//! - `reference.rs`: the plain every-pair field and self-collision check the tests
//!   compare against (hidden from the docs).
//!
//! Indices: bodies `0..num_bodies()` are the moving bodies (the field's); the bodies of
//! links fixed to the base follow, `num_bodies()..num_bodies() + num_fixed_bodies()`, and
//! only take part in self-collision.

mod bodies;
mod closest;
mod distance;
mod distance_ball_ball;
mod distance_ball_capsule;
mod distance_ball_cuboid;
mod distance_ball_cylinder;
mod distance_capsule_capsule;
mod distance_cuboid_cuboid;
mod distance_cylinder_cuboid;
mod distance_segment_cuboid;
mod distance_support_map_support_map;
mod field;
mod gjk;
mod hull;
mod mesh;
mod object_check;
mod obstacles;
mod overlap;
mod reference;
mod self_collision;
mod shape;
mod warm;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use distance::{distance, distance_warm, PairDistance};
pub use hull::MAX_MESH_VERTICES;
pub use mesh::{load_mesh_hull, load_mesh_vertices};
pub use obstacles::shape_from_spec;
pub use shape::{ConvexShape, CONTACT_TOLERANCE, GJK_TOLERANCE, SMOOTH_GJK_PRECISION};
pub use warm::WarmStart;

use crate::math::{Mat3, Real, Vec3};
use crate::model::{Data, GeometryModel, Model};
use crate::spatial::Se3;

/// An obstacle or object shape as a scene writes it (SPEC.md section 7): `{box: {size}}`
/// (full edge lengths), `{sphere: {radius}}`, `{cylinder: {radius, height}}`,
/// `{capsule: {radius, length}}` (both along local z; `length` the straight part),
/// `{convex: {points}}` (their convex hull), `{halfspaces: {A, b}}` (`{x : A x <= b}`,
/// bounded and non-empty).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A box with full edge lengths `size`.
    Box {
        /// Edge lengths (m).
        size: [Real; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: Real,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius (m).
        radius: Real,
        /// Full length (m).
        height: Real,
    },
    /// A capsule along local z.
    Capsule {
        /// Radius (m).
        radius: Real,
        /// Length of the straight part (m).
        length: Real,
    },
    /// The convex hull of points (at least 4, not coplanar).
    Convex {
        /// The points, in the shape frame.
        points: Vec<[Real; 3]>,
    },
    /// The polytope `{x : A x <= b}` (the paper's linear constraints).
    Halfspaces {
        /// Rows of `A`.
        #[serde(rename = "A")]
        a: Vec<[Real; 3]>,
        /// Right-hand side.
        b: Vec<Real>,
    },
}

/// An obstacle: id, shape, pose in the world.
#[derive(Clone, Debug)]
pub struct ObstacleSpec {
    /// The scene's id (named in reports and `allowed_contacts`).
    pub id: String,
    /// The shape.
    pub shape: ShapeSpec,
    /// Placement in the world.
    pub pose: Se3,
}

/// Options for building the world.
#[derive(Clone, Debug, Default)]
pub struct CollisionOptions {
    /// The paper's body points: `link -> [[x, y, z, r], ...]` spheres in the link frame.
    /// Body points given for a link replace that link's URDF collision elements (SPEC.md
    /// section 4.1: a body is a collision element, or a body point where the scene gives
    /// them).
    pub body_points: BTreeMap<String, Vec<[Real; 4]>>,
    /// `(link, obstacle id)` pairs left out.
    pub allowed_contacts: Vec<(String, String)>,
    /// `(link, link)` pairs allowed to touch.
    pub allowed_self_contacts: Vec<(String, String)>,
}

/// The immutable collision world: robot bodies (those an active joint moves, then those
/// fixed to the base), obstacles, and the pair filters.
#[derive(Debug)]
pub struct CollisionWorld {
    /// Moving bodies first (`0..num_moving`), then the base-fixed ones.
    bodies: Vec<bodies::Body>,
    num_moving: usize,
    /// Model bodies (`data.omi.len()`).
    num_model_bodies: usize,
    obstacles: Vec<obstacles::Obstacle>,
    /// `num_moving × num_obstacles`, true where `allowed_contacts` removes the pair.
    skip: Vec<bool>,
    /// Per moving body: exempt from the object check (the hand and below).
    hand: Vec<bool>,
    /// World placements of the base-fixed bodies.
    fixed_poses: Vec<Se3>,
    /// Self-collision candidate pairs `(a, b)`, `a < b`: bodies of model bodies that are
    /// not the same nor parent and child, minus `allowed_self_contacts`; ordered by
    /// their pair of rigid groups.
    self_pairs: Vec<(usize, usize)>,
    /// Rigid groups (the bodies of one model body, or of the base) in bounding spheres,
    /// and each body's group.
    groups: Vec<Group>,
    group_of: Vec<usize>,
    /// Per pair of groups with candidate pairs: the groups and the range of `self_runs`
    /// between them.
    group_pairs: Vec<(usize, usize, std::ops::Range<usize>)>,
    /// Runs of `self_pairs` with the same first body: that body, the other group, the
    /// range.
    self_runs: Vec<(usize, usize, std::ops::Range<usize>)>,
    /// The field's passes over the moving bodies (see `field::sample`).
    field_rows: field::FieldRows,
    /// Per candidate pair (as `self_pairs`): what its test in the run loop reads.
    self_rows: Vec<self_collision::SelfPairRow>,
}

/// The bodies of one model body (`None`: the base) inside a sphere of that frame.
#[derive(Debug, Clone)]
struct Group {
    body: Option<usize>,
    center: Vec3,
    radius: Real,
}

/// Per-thread scratch: GJK warm starts per (body, obstacle) pair and pose buffers. Make
/// one per thread with [`CollisionWorld::scratch`]; the queries allocate nothing.
#[derive(Debug, Clone)]
pub struct CollisionScratch {
    /// Per (moving body, obstacle): the field's carried bound and warm start.
    pairs: Vec<field::PairState>,
    /// Whether `states` and `prev_rot` hold the last query's placements.
    placed: bool,
    /// Per moving body: the field's carried state.
    states: Vec<field::BodyState>,
    /// Per moving body: its distance to its nearest obstacle at this query, and which.
    best: Vec<(Real, usize)>,
    /// Per model body: its last rotation, and its turn since (see `warm::turn`).
    prev_rot: Vec<Mat3>,
    turns: Vec<Real>,
    poses: Vec<Se3>,
    /// Per body: whether `poses` holds its placement for the current query.
    posed: Vec<bool>,
    /// Per body: its bounding-sphere centre, valid where `centered`.
    centers: Vec<Vec3>,
    centered: Vec<bool>,
    self_state: SelfState,
}

/// The self-collision check's state carried between queries (see `self_collision::self_collision`).
#[derive(Debug, Clone)]
struct SelfState {
    /// Whether the rest holds a previous query.
    placed: bool,
    /// Per rigid group: its last world centre and rotation; its cumulative centre travel
    /// and turn (rad).
    centers: Vec<Vec3>,
    rots: Vec<Mat3>,
    moved: Vec<[Real; 2]>,
    /// Per group pair and per candidate body pair: a lower bound on the distance plus
    /// the two groups' travel when it was computed.
    group_bound: Vec<Real>,
    pair_bound: Vec<Real>,
    /// Per candidate body pair: its warm start.
    warm: Vec<WarmStart>,
}

impl CollisionScratch {
    /// Forget the warm starts and the carried bounds of the field and of the
    /// self-collision check (the next query is a cold one; results do not change beyond
    /// [`GJK_TOLERANCE`]).
    pub fn reset(&mut self) {
        self.pairs
            .iter_mut()
            .for_each(|p| p.warm = WarmStart::cold());
        self.placed = false;
        self.self_state.placed = false;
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
fn rigid_groups(bodies: &[bodies::Body]) -> (Vec<Group>, Vec<usize>) {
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
        let all = bodies::build_bodies(model, geometry, &options.body_points)?;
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
            obs.push(obstacles::Obstacle::new(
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

        let group = |b: &bodies::Body| b.body.map_or(-1, |i| i as i64);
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
            .map(|p| self_collision::SelfPairRow {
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
        let field_rows = field::field_rows(&bodies[..num_moving], &obs, &skip);
        let hand = bodies[..num_moving]
            .iter()
            .map(|b| (tcp_body.is_some() && b.body == tcp_body) || below_tcp(b.link_index))
            .collect();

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
        })
    }

    /// Per-thread scratch for this world.
    pub fn scratch(&self) -> CollisionScratch {
        CollisionScratch {
            pairs: vec![field::PairState::default(); self.num_moving * self.obstacles.len()],
            placed: false,
            states: vec![field::BodyState::default(); self.num_moving],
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
                warm: vec![WarmStart::cold(); self.self_pairs.len()],
            },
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
        field::sample(self, model, data, scratch, delta)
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

    /// The field computed the plain way, as a reference: every pair, cold GJK, no
    /// pruning. Equal to [`CollisionWorld::sample`] up to [`GJK_TOLERANCE`] per pair
    /// ([`SMOOTH_GJK_PRECISION`] for pairs with a cylinder). A test oracle, hidden from
    /// the docs.
    #[doc(hidden)]
    pub fn sample_reference(&self, model: &Model, data: &Data, delta: Real) -> SampleField {
        reference::sample_reference(self, model, data, delta)
    }

    /// Set up the self-collision filter: pairs touching at `seed` are allowed.
    pub fn self_collision_filter(&self, model: &Model, data_at_seed: &Data) -> SelfCollisionFilter {
        self_collision::self_collision_filter(self, model, data_at_seed)
    }

    /// The first (lexicographically smallest) overlapping pair `(a, b)`, `a < b`, of
    /// bodies (moving or fixed) of model bodies that are not the same nor parent and
    /// child, not allowed by `filter` nor by `allowed_self_contacts`. Non-finite
    /// placements give `None`.
    pub fn self_collision(
        &self,
        model: &Model,
        data: &Data,
        scratch: &mut CollisionScratch,
        filter: &SelfCollisionFilter,
    ) -> Option<(usize, usize)> {
        self_collision::self_collision(self, model, data, scratch, filter)
    }

    /// [`CollisionWorld::self_collision`] computed the plain way, as a reference: every
    /// candidate pair, cold GJK, no bounding volumes nor closed forms. A test oracle,
    /// hidden from the docs.
    #[doc(hidden)]
    pub fn self_collision_reference(
        &self,
        model: &Model,
        data: &Data,
        filter: &SelfCollisionFilter,
    ) -> Option<(usize, usize)> {
        reference::self_collision_reference(self, model, data, filter)
    }

    /// First arm body (hand exempt) overlapping the held object `shape` at world pose
    /// `pose`. Non-finite placements give `None`.
    pub fn object_overlap(
        &self,
        model: &Model,
        data: &Data,
        scratch: &mut CollisionScratch,
        shape: &ObjectShape,
        pose: &Se3,
    ) -> Option<usize> {
        object_check::object_overlap(self, model, data, scratch, shape, pose)
    }
}

/// A held object's shape, prepared once per scene.
#[derive(Debug, Clone)]
pub struct ObjectShape {
    shape: ConvexShape,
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
    allowed: Vec<bool>,
}

impl SelfCollisionFilter {
    /// Number of pairs allowed because they touch at the seed.
    pub fn num_allowed(&self) -> usize {
        self.allowed.iter().filter(|a| **a).count()
    }
}
