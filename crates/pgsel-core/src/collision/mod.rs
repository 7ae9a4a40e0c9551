//! Collision field (issue 4): robot bodies and obstacles as convex shapes, exact
//! distances, the cost `J_C` (`docs/method.md#collision`, paper eq. 2) and the
//! overlap checks of `docs/method.md#feasibility`.
//!
//! - `bodies.rs`: one body per URDF collision element of every link an active joint
//!   moves (meshes as convex hulls, loaded in [`CollisionWorld::new`] only), or one sphere
//!   per body point where [`CollisionOptions::body_points`] names the link.
//! - `obstacles.rs`: scene shapes ([`ShapeSpec`]); halfspace polytopes become vertices.
//! - `mesh.rs`: STL/OBJ/DAE files through `mesh-loader`, hulled by parry (`hull.rs`);
//!   `hull_support.rs`: a hull's vertex adjacency and its hill-climbing support.
//! - `shape.rs`, `warm.rs`, `closest.rs`, `gjk.rs`: what the distance routes share (the
//!   shape cores, [`ConvexShape`], the tolerances; the warm starts and route hints; the
//!   closest-point helpers; GJK).
//! - `distance.rs`: the pair query, dispatching to one `distance_<a>_<b>.rs` per pair
//!   of cores: closed forms (sphere–sphere, sphere–capsule, capsule–capsule, sphere–box,
//!   sphere–cylinder, capsule–box), the certified box–box, cylinder–box and hull–box
//!   routes (a face of the box against the hull's support point), and
//!   warm-started GJK for the rest. Each depends on the shared modules only. Distances
//!   are 0 on contact or overlap, with a penetration flag.
//! - `field.rs`: [`CollisionWorld::sample`], per body the nearest obstacle, with
//!   bounding-volume pruning (exact: a pair is skipped only when a lower bound on its
//!   distance exceeds the body's best distance so far), lower bounds carried between
//!   samples and warm starts per pair.
//! - `self_collision.rs`: the self-collision check with rigid-group spheres and carried
//!   bounds; `object_check.rs`: the object check; `overlap.rs`: their pair test.
//! - `spec.rs`: what a scene gives ([`ShapeSpec`], [`ObstacleSpec`], [`CollisionOptions`]);
//!   `world.rs`: [`CollisionWorld`], its [`CollisionScratch`], [`SampleField`] and the
//!   filters; `field_state.rs`: the field's passes and the state it carries.
//! - `between.rs`: the certification of the motion between samples
//!   ([`CollisionWorld::certify_path`]): travel bounds per body and joint, conservative
//!   advancement per interval; `travel.rs`: its travel bounds and buffers.
//! - `reference.rs`: the plain every-pair field and self-collision check the tests
//!   compare against (hidden from the docs).
//!
//! Indices: bodies `0..num_bodies()` are the moving bodies (the field's); the bodies of
//! links fixed to the base follow, `num_bodies()..num_bodies() + num_fixed_bodies()`, and
//! only take part in self-collision.

mod between;
mod between_bounds;
#[cfg(test)]
mod between_tests;
mod bodies;
mod closest;
mod describe;
mod distance;
mod distance_ball_ball;
mod distance_ball_capsule;
mod distance_ball_cuboid;
mod distance_ball_cylinder;
mod distance_capsule_capsule;
mod distance_cuboid_cuboid;
mod distance_cylinder_cuboid;
mod distance_hull_cuboid;
mod distance_segment_cuboid;
mod distance_support_map_support_map;
mod field;
mod field_state;
mod gjk;
mod hull;
#[cfg(test)]
mod hull_route_tests;
mod hull_support;
mod mesh;
mod object_check;
mod obstacles;
mod overlap;
mod reference;
mod self_collision;
mod shape;
mod spec;
mod travel;
mod warm;
mod world;

pub use between::{PathChecks, PathHit, PathOther, PathStats, BETWEEN_EPSILON};
pub use describe::{hull_triangles, ShapeDescription};
pub use distance::{distance, distance_warm, PairDistance};
pub use mesh::{load_mesh_hull, load_mesh_vertices};
pub use obstacles::shape_from_spec;
pub use shape::{ConvexShape, CONTACT_TOLERANCE, GJK_TOLERANCE, SMOOTH_GJK_PRECISION};
pub use spec::{CollisionOptions, ObstacleSpec, ShapeSpec};
pub use warm::WarmStart;
pub use world::{CollisionScratch, CollisionWorld, ObjectShape, SampleField, SelfCollisionFilter};
