//! The robot's collision bodies: one per URDF collision element (meshes as convex hulls),
//! or one per body point (a sphere) for the links that have them.

use super::mesh::load_mesh_hull;
use super::shape::ConvexShape;
use crate::math::{Real, Vec3};
use crate::model::{GeometryModel, Model, Shape};
use crate::spatial::Se3;

/// A collision body: a convex shape rigidly fixed to one of the model's bodies.
#[derive(Clone, Debug)]
pub(crate) struct Body {
    /// The URDF link it belongs to.
    pub link: String,
    /// That link's index in `model.links`.
    pub link_index: usize,
    /// The model body it moves with (`None`: fixed to the base).
    pub body: Option<usize>,
    /// Placement of the shape in the model body's frame (the root frame `B` when fixed).
    pub offset: Se3,
    /// The shape, in its own frame.
    pub shape: ConvexShape,
    /// The shape's bounding-sphere centre in the model body's frame.
    pub center: Vec3,
    /// The shape's local z (a cylinder's or capsule's axis) in the model body's frame.
    pub axis: Vec3,
}

impl Body {
    fn new(model: &Model, link_index: usize, local: Se3, shape: ConvexShape) -> Self {
        let link = &model.links[link_index];
        let frame = &model.frames[link.frame];
        let offset = frame.placement.mul(&local);
        let center = offset.act_point(&shape.bound_center);
        Self {
            link: link.name.clone(),
            link_index,
            body: frame.body,
            offset,
            shape,
            center,
            axis: offset.rot.column(2).into_owned(),
        }
    }

    /// World placement of the shape, with `data.omi` filled by forward kinematics.
    #[inline]
    pub(crate) fn pose(&self, model: &Model, omi: &[Se3]) -> Se3 {
        match self.body {
            Some(b) => omi[b].mul(&self.offset),
            None => model.base.mul(&self.offset),
        }
    }
}

/// Every collision body of the model, in link order then element order (the elements of
/// `geometry`, whose mesh URIs are resolved and loaded here). Body points replace the
/// URDF elements of the links they name.
///
/// # Errors
/// A geometry model of another model (not one entry per link); a body point on an
/// unknown link or with a bad radius; a mesh that does not resolve or load (the error
/// names the link and the file).
pub(crate) fn build_bodies(
    model: &Model,
    geometry: &GeometryModel,
    body_points: &std::collections::BTreeMap<String, Vec<[Real; 4]>>,
) -> crate::Result<Vec<Body>> {
    if geometry.collisions.len() != model.links.len() {
        return Err(crate::Error::InvalidArgument {
            what: "geometry".into(),
            message: format!(
                "{} links' collision elements for a model of {} links",
                geometry.collisions.len(),
                model.links.len()
            ),
        });
    }
    for name in body_points.keys() {
        if !model.links.iter().any(|l| &l.name == name) {
            return Err(crate::Error::InvalidArgument {
                what: format!("body_points.{name}"),
                message: format!("the robot has no link '{name}'"),
            });
        }
    }
    let mut bodies = Vec::new();
    for (k, link) in model.links.iter().enumerate() {
        if let Some(points) = body_points.get(&link.name) {
            for (i, p) in points.iter().enumerate() {
                let what = format!("body_points.{}[{i}]", link.name);
                if !p.iter().all(|x| x.is_finite()) {
                    return Err(crate::Error::NonFinite { what });
                }
                let shape =
                    ConvexShape::sphere(p[3]).map_err(|e| crate::Error::InvalidArgument {
                        what,
                        message: e.to_string(),
                    })?;
                bodies.push(Body::new(
                    model,
                    k,
                    Se3::from_translation(Vec3::new(p[0], p[1], p[2])),
                    shape,
                ));
            }
            continue;
        }
        for (i, g) in geometry.link_collisions(k).iter().enumerate() {
            let element = || match &g.name {
                Some(n) => format!("link '{}' <collision name='{n}'>", link.name),
                None => format!("link '{}' <collision> {i}", link.name),
            };
            let urdf_err = |e: crate::Error| crate::Error::InvalidArgument {
                what: element(),
                message: e.to_string(),
            };
            let shape = match &g.shape {
                Shape::Box { size } => {
                    ConvexShape::cuboid([size.x, size.y, size.z]).map_err(urdf_err)?
                }
                Shape::Cylinder { radius, length } => {
                    ConvexShape::cylinder(*radius, *length).map_err(urdf_err)?
                }
                Shape::Capsule { radius, length } => {
                    ConvexShape::capsule(*radius, *length).map_err(urdf_err)?
                }
                Shape::Sphere { radius } => ConvexShape::sphere(*radius).map_err(urdf_err)?,
                Shape::Mesh { filename, scale } => {
                    let path = geometry.resolve_uri(filename).map_err(urdf_err)?;
                    load_mesh_hull(&path, scale).map_err(urdf_err)?
                }
            };
            bodies.push(Body::new(model, k, g.origin, shape));
        }
    }
    Ok(bodies)
}
