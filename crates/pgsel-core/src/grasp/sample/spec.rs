//! The spec types of the grasp sampler (`docs/sampler.md`): what a scene's
//! `grasps_sample` holds, a sampled grasp and the error of an impossible spec.
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::spatial::Se3;

/// The shape grasps are sampled on, in the object frame `C` (centred at its origin).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SampleShape {
    /// A cylinder along `C`'s z axis, centred: side grasps approach its axis.
    Cylinder {
        /// Radius (m), > 0.
        radius: Real,
        /// Full height along z (m), > 0; the side spans `[−height/2, height/2]`.
        height: Real,
    },
    /// A box with its edges along `C`'s axes, centred: side grasps approach the centre
    /// line of one of its four vertical faces.
    Box {
        /// Full edge lengths along x, y, z (m), each > 0.
        size: [Real; 3],
    },
    /// A sphere centred at `C`'s origin: every grasp approaches its centre.
    Sphere {
        /// Radius (m), > 0.
        radius: Real,
    },
}

/// One grasp sampler spec: the scene field `grasps_sample` (or one element of a list
/// of them). At least one of `side`, `top` and `bottom` must be given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SampleSpec {
    /// The shape to sample on, in `C`: `{cylinder: {radius, height}}`, `{box: {size}}`
    /// or `{sphere: {radius}}`. Default: the scene's `object.shape` (which must then be
    /// one of these three).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<SampleShape>,
    /// Prepended to every id this spec makes (default empty); keeps the ids of a list of
    /// specs apart.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub id_prefix: String,
    /// Grasps on the side, approaching the axis (cylinder), the centre line of a vertical
    /// face (box) or the centre (sphere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<SideSpec>,
    /// Grasps from +z, approach −z, on the top face (cylinder, box) or the pole (sphere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top: Option<CapSpec>,
    /// Grasps from −z, approach +z, on the bottom face (cylinder, box) or the pole
    /// (sphere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bottom: Option<CapSpec>,
}

/// Side grasps: one per height (or elevation) × angle (× box offset) × roll.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SideSpec {
    /// Cylinder and box: TCP heights along `C`'s z (m), each within
    /// `[−height/2, height/2]` (box: `[−size[2]/2, size[2]/2]`). Default `[0]`. Not for
    /// a sphere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heights: Option<Vec<Real>>,
    /// Sphere only: elevations of the approach direction above the xy plane (deg), each
    /// within `[−90, 90]`. Default `[0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevations: Option<Vec<Real>>,
    /// Azimuths about `C`'s z (deg) of the point the hand comes from, measured from +x
    /// toward +y; required, non-empty. Box: multiples of 90, each picking a face by its
    /// outward normal (0 → +x face, 90 → +y, 180 → −x, 270 → −y).
    pub angles: Vec<Real>,
    /// Box only: lateral offsets of the TCP along the face (m), measured from the face's
    /// centre line along `[−sin φ, cos φ, 0]` (counter-clockwise seen from +z), each
    /// within the face's half width. Default `[0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<Real>>,
    /// Wrist rolls about the approach axis (deg): `R = R₀ · Rz(roll)`. Default `[0]`
    /// (fingers closing horizontally, hand x axis down); 180 turns the hand over.
    #[serde(default = "zero_list")]
    pub rolls: Vec<Real>,
    /// The TCP this far outside the surface, along −approach (m), >= 0. Default 0.
    #[serde(default)]
    pub standoff: Real,
}

/// Top or bottom grasps: one per offset × yaw, approaching straight down (top) or up
/// (bottom).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CapSpec {
    /// Angles about z (deg) of the fingers' closing direction, measured from +y toward
    /// −x: the closing direction is `[−sin yaw, cos yaw, 0]`. Default `[0]`.
    #[serde(default = "zero_list")]
    pub yaws: Vec<Real>,
    /// Cylinder and box: TCP positions `[x, y]` on the face (m), inside it (cylinder:
    /// `√(x² + y²) <= radius`, box: `|x| <= size[0]/2`, `|y| <= size[1]/2`). Default
    /// `[[0, 0]]`. Not for a sphere (its grasps are at the pole).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<[Real; 2]>>,
    /// The TCP this far outside the surface, along −approach (m), >= 0. Default 0.
    #[serde(default)]
    pub standoff: Real,
}

fn zero_list() -> Vec<Real> {
    vec![0.0]
}

/// The scene field `grasps_sample`: one [`SampleSpec`] or a non-empty list of them
/// (their grasps are concatenated in list order).
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum SampleSpecs {
    /// A single spec (boxed: a spec is large beside a list).
    One(Box<SampleSpec>),
    /// A list of specs.
    Many(Vec<SampleSpec>),
}

impl<'de> Deserialize<'de> for SampleSpecs {
    /// A map is one spec, a sequence a list (dispatched on the node, so that a wrong
    /// field gets the spec's own error rather than "no variant matched").
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = SampleSpecs;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a grasp sampler spec (a map) or a list of them")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<SampleSpecs, A::Error> {
                SampleSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|s| SampleSpecs::One(Box::new(s)))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<SampleSpecs, A::Error> {
                Vec::<SampleSpec>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(SampleSpecs::Many)
            }
        }
        d.deserialize_any(V)
    }
}

impl SampleSpecs {
    /// The specs, in order.
    pub fn specs(&self) -> &[SampleSpec] {
        match self {
            SampleSpecs::One(s) => std::slice::from_ref(&**s),
            SampleSpecs::Many(v) => v,
        }
    }
}
/// One sampled grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampledGrasp {
    /// Its id (`docs/sampler.md#ids`).
    pub id: String,
    /// TCP position in `C` (m).
    pub position: [Real; 3],
    /// TCP orientation in `C`, `[x, y, z, w]`, as computed (unit to rounding).
    pub quaternion: [Real; 4],
    /// `T_CG`, built from `position` and `quaternion` exactly as a scene builds a grasp
    /// (the quaternion normalised), so that sampled and written-out grasps rank alike.
    #[serde(skip)]
    pub t_cg: Se3,
}

/// An impossible spec: the field path (`grasps_sample.side.heights[2]`) and what is
/// wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SampleError {
    /// Field path from the spec's root (`grasps_sample` for [`super::sample`]), or
    /// `object.shape` when the scene's object shape is at fault.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl SampleError {
    pub(super) fn new(field: &str, message: impl Into<String>) -> Self {
        Self {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

impl fmt::Display for SampleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for SampleError {}

/// `root.field`, or `field` when the root is empty.
pub(super) fn join(root: &str, field: &str) -> String {
    if root.is_empty() {
        field.to_string()
    } else {
        format!("{root}.{field}")
    }
}
