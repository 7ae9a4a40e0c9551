//! What a scene gives the collision world: obstacle and object shapes, obstacles, and
//! the pair filters.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::spatial::Se3;

/// An obstacle or object shape as a scene writes it (`docs/scene-format.md`): `{box: {size}}`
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
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleSpec {
    /// The scene's id (named in reports and `allowed_contacts`).
    pub id: String,
    /// The shape.
    pub shape: ShapeSpec,
    /// Placement in the world.
    pub pose: Se3,
}

/// Options for building the world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CollisionOptions {
    /// The paper's body points: `link -> [[x, y, z, r], ...]` spheres in the link frame.
    /// Body points given for a link replace that link's URDF collision elements
    /// (`docs/method.md#collision`: a body is a collision element, or a body point where the scene gives
    /// them).
    pub body_points: BTreeMap<String, Vec<[Real; 4]>>,
    /// `(link, obstacle id)` pairs left out.
    pub allowed_contacts: Vec<(String, String)>,
    /// `(link, link)` pairs allowed to touch.
    pub allowed_self_contacts: Vec<(String, String)>,
}
