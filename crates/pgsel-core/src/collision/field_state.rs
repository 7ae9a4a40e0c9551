//! What the field keeps beside the world and the scratch: its passes over the moving
//! bodies, fixed when the world is built, and the state it carries between samples.

use super::bodies::Body;
use super::obstacles::Obstacle;
use super::shape::Core;
use super::warm::WarmStart;
use crate::math::{Mat3, Real, Vec3};

/// A sphere body of the field's two-at-a-time pass: its index, model body, centre in
/// that body's frame and radius.
#[derive(Debug, Clone)]
pub(crate) struct SphereRow {
    pub(super) j: usize,
    pub(super) body: usize,
    pub(super) center: Vec3,
    pub(super) radius: Real,
}

/// A box obstacle, as the sphere pass reads it: its placement, half sizes and radius.
#[derive(Debug, Clone)]
pub(crate) struct BoxRow {
    pub(super) rot: Mat3,
    pub(super) trans: Vec3,
    pub(super) half: Vec3,
    pub(super) radius: Real,
}

/// A cylinder body of the field's cylinder pass: its index, model body, centre and
/// axis in that body's frame, radius and half length.
#[derive(Debug, Clone)]
pub(crate) struct CylinderRow {
    pub(super) j: usize,
    pub(super) body: usize,
    pub(super) center: Vec3,
    pub(super) axis: Vec3,
    pub(super) radius: Real,
    pub(super) half: Real,
}

/// The field's passes over the moving bodies: when every obstacle is a box, the spheres
/// two at a time (those with no allowed contact) and the cylinders; the rest one by one.
#[derive(Debug, Clone, Default)]
pub(crate) struct FieldRows {
    pub(super) spheres: Vec<SphereRow>,
    pub(super) cylinders: Vec<CylinderRow>,
    pub(super) general: Vec<usize>,
    /// The obstacles, when they are all boxes (else empty).
    pub(super) boxes: Vec<BoxRow>,
    /// The sphere pass runs its AVX build (the CPU has AVX).
    pub(super) avx: bool,
}

pub(crate) fn field_rows(moving: &[Body], obstacles: &[Obstacle], skip: &[bool]) -> FieldRows {
    let nh = obstacles.len();
    let boxes: Vec<BoxRow> = obstacles
        .iter()
        .filter_map(|o| match &o.shape.core {
            Core::Cuboid { half } => Some(BoxRow {
                rot: o.pose.rot,
                trans: o.pose.trans,
                half: *half,
                radius: o.shape.radius,
            }),
            _ => None,
        })
        .collect();
    let all_boxes = nh > 0 && boxes.len() == nh;
    let mut rows = FieldRows::default();
    for (j, b) in moving.iter().enumerate() {
        let free = skip
            .get(j * nh..(j + 1) * nh)
            .is_some_and(|s| !s.contains(&true));
        match (b.body, &b.shape.core) {
            (Some(body), Core::Point) if all_boxes && free => rows.spheres.push(SphereRow {
                j,
                body,
                center: b.center,
                radius: b.shape.radius,
            }),
            (Some(body), &Core::Cylinder { radius, half })
                if all_boxes && b.shape.radius == 0.0 =>
            {
                rows.cylinders.push(CylinderRow {
                    j,
                    body,
                    center: b.center,
                    axis: b.axis,
                    radius,
                    half,
                });
            }
            _ => rows.general.push(j),
        }
    }
    if all_boxes {
        rows.boxes = boxes;
    }
    #[cfg(target_arch = "x86_64")]
    {
        rows.avx = std::arch::is_x86_feature_detected!("avx");
    }
    rows
}

/// A moving body's state carried between field queries: its last bounding centre, its
/// cumulative travel (the sum of its largest point displacements between queries) and
/// its nearest obstacle last time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyState {
    pub(super) prev_center: Vec3,
    pub(super) travel: Real,
    pub(super) nearest: usize,
}

impl BodyState {
    /// Stores the body's new bounding centre, coordinate by coordinate: the callers'
    /// `c` is spilled in 8-byte pieces for their query closure's capture, and a
    /// whole-vector copy of that spill stalls on store forwarding.
    #[inline(always)]
    pub(super) fn set_center(&mut self, c: &Vec3) {
        (self.prev_center.x, self.prev_center.y, self.prev_center.z) = (c.x, c.y, c.z);
    }
}

impl Default for BodyState {
    fn default() -> Self {
        Self {
            prev_center: Vec3::zeros(),
            travel: 0.0,
            nearest: 0,
        }
    }
}

/// A (moving body, obstacle) pair's state: a lower bound on its distance when it was
/// last computed (its exact distance where it was) plus the body's travel then, and its
/// warm start.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairState {
    pub(super) carried: Real,
    pub(super) warm: WarmStart,
}

impl Default for PairState {
    fn default() -> Self {
        Self {
            carried: Real::NEG_INFINITY,
            warm: WarmStart::cold(),
        }
    }
}
