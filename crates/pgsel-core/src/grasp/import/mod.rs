//! Grasps from files (`docs/grasp-sources.md`): the detectors' formats (GPD,
//! GraspNet-1Billion, Contact-GraspNet) and pgsel's own, each read into poses of the
//! format's **hand frame** `H` in the file's frame, with the score and width it gives.
//! [`default_hand_to_tcp`] maps each hand frame onto the bundled Panda's TCP; the scene
//! loader composes `T_WG = T_WH · T_HG` and moves the grasp into the object frame.
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::math::{Mat3, Real, Vec3};
use crate::spatial::Se3;

mod contact_graspnet;
mod gpd;
mod graspnet;
mod pgsel;
mod types;

pub use types::{
    checked_rotation, rotation_from_columns, HandGrasp, ImportError, ROTATION_TOLERANCE,
};

/// The formats `grasps_file` reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GraspFormat {
    /// GPD: the text file of `Hand::writeHandsToFile` (13 numbers a line; 16 for GPD
    /// 1.x), or a `gpd_ros/GraspConfigList` message as JSON or YAML.
    Gpd,
    /// GraspNet-1Billion: a `GraspGroup` array (`.npy`, N×17).
    Graspnet,
    /// Contact-GraspNet: its `.npz` (`pred_grasps_cam`, `scores`, `contact_pts`, ...).
    ContactGraspnet,
    /// pgsel: a JSON/YAML list of 4×4 matrices or `{position, quaternion}` poses.
    Pgsel,
}

impl GraspFormat {
    /// The name as written in scenes.
    pub fn as_str(&self) -> &'static str {
        match self {
            GraspFormat::Gpd => "gpd",
            GraspFormat::Graspnet => "graspnet",
            GraspFormat::ContactGraspnet => "contact_graspnet",
            GraspFormat::Pgsel => "pgsel",
        }
    }

    /// Parse a name as written in scenes.
    pub fn from_name(name: &str) -> Option<GraspFormat> {
        match name {
            "gpd" => Some(GraspFormat::Gpd),
            "graspnet" => Some(GraspFormat::Graspnet),
            "contact_graspnet" => Some(GraspFormat::ContactGraspnet),
            "pgsel" => Some(GraspFormat::Pgsel),
            _ => None,
        }
    }

    /// Whether the format is a detector's (its files carry no object frame: the scene
    /// must say which frame they are in).
    pub fn is_detector(&self) -> bool {
        !matches!(self, GraspFormat::Pgsel)
    }
}

/// GPD's default finger length (`hand_depth` in its shipped configuration files), m.
pub const GPD_HAND_DEPTH: Real = 0.06;
/// Contact-GraspNet's `gripper_depth` in `build_6d_grasp`: its gripper frame's origin
/// lies this far behind the fingers' contact line, m.
pub const CONTACT_GRASPNET_DEPTH: Real = 0.1034;
/// `T_HG` for the bundled Panda (TCP `panda_hand_tcp`: the fingertip midpoint, z the
/// approach, y the fingers' closing line), per format:
/// - `gpd`: `H` = GPD's hand frame (columns approach, binormal, axis; origin at the
///   hand's base centre), so `T_HG` turns 90° about y and moves
///   [`GPD_HAND_DEPTH`] along the approach;
/// - `graspnet`: `H` = graspnetAPI's frame (x approach, y closing) moved by the row's
///   `depth` along x (the fingertips), so `T_HG` is the same turn, no translation;
/// - `contact_graspnet`: `H` = its gripper frame (z approach, x closing), so `T_HG` turns
///   90° about z and moves [`CONTACT_GRASPNET_DEPTH`] along z;
/// - `pgsel`: the identity (the file holds TCP poses).
pub fn default_hand_to_tcp(format: GraspFormat) -> Se3 {
    // R_HG's columns are the TCP's axes in H.
    let ry90 = Mat3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0);
    let rz90 = Mat3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    match format {
        GraspFormat::Gpd => Se3::new(ry90, Vec3::new(GPD_HAND_DEPTH, 0.0, 0.0)),
        GraspFormat::Graspnet => Se3::new(ry90, Vec3::zeros()),
        GraspFormat::ContactGraspnet => Se3::new(rz90, Vec3::new(0.0, 0.0, CONTACT_GRASPNET_DEPTH)),
        GraspFormat::Pgsel => Se3::identity(),
    }
}

/// Where an imported grasp came from, as every output reports it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GraspSource {
    /// The file, as the scene names it.
    pub file: String,
    /// Its format.
    pub format: GraspFormat,
    /// 0-based row (grasp index) in the file.
    pub row: usize,
    /// The detector's score, where the format has one.
    pub score: Option<Real>,
    /// The opening width (m), where the format has one.
    pub width: Option<Real>,
}

/// Which rows of a file to keep (`grasps_file[i].select`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    /// GraspNet: keep the rows of this object id.
    pub object_id: Option<i64>,
    /// Contact-GraspNet: the segment to read (`-1`, the whole cloud, by default).
    pub segment: Option<i64>,
    /// Keep rows scoring at least this.
    pub min_score: Option<Real>,
    /// Then keep the best `top` rows by score (ties by row), in file order.
    pub top: Option<usize>,
}

/// The bytes of a grasp file, bounded by the `grasp_file_bytes` limit
/// ([`crate::io::read_bounded`]).
///
/// # Errors
/// [`crate::Error::Io`] naming the file when it cannot be read or is a directory,
/// [`crate::Error::Limit`] when it holds more than the limit.
pub fn read_bytes(path: &Path) -> crate::Result<Vec<u8>> {
    crate::io::read_bounded(path, crate::io::FileKind::GraspFile)
}

/// Read a grasp file: [`read_bytes`] then [`read_grasps`].
///
/// # Errors
/// [`crate::Error::Io`] when it cannot be read, [`crate::Error::GraspFile`] (naming the
/// file and row) when it does not hold what `format` says.
pub fn read_file(
    path: &Path,
    format: GraspFormat,
    select: &Selection,
) -> crate::Result<Vec<HandGrasp>> {
    let bytes = read_bytes(path)?;
    read_grasps(format, &bytes, select).map_err(|error| crate::Error::GraspFile {
        path: path.to_path_buf(),
        error,
    })
}

/// Read the grasps of a file's bytes in `format`, keeping the rows `select` keeps.
///
/// # Errors
/// An [`ImportError`] naming the row: a truncated file, a wrong shape, a non-finite
/// number, a rotation that is not orthonormal within [`ROTATION_TOLERANCE`] or is
/// left-handed, a selection the format does not have.
pub fn read_grasps(
    format: GraspFormat,
    bytes: &[u8],
    select: &Selection,
) -> Result<Vec<HandGrasp>, ImportError> {
    if select.object_id.is_some() && format != GraspFormat::Graspnet {
        return Err(ImportError::file(format!(
            "select.object_id applies to graspnet files only, not {}",
            format.as_str()
        )));
    }
    if select.segment.is_some() && format != GraspFormat::ContactGraspnet {
        return Err(ImportError::file(format!(
            "select.segment applies to contact_graspnet files only, not {}",
            format.as_str()
        )));
    }
    let grasps = match format {
        GraspFormat::Gpd => gpd::read(bytes)?,
        GraspFormat::Graspnet => graspnet::read(bytes, select.object_id)?,
        GraspFormat::ContactGraspnet => {
            contact_graspnet::read(bytes, select.segment.unwrap_or(-1))?
        }
        GraspFormat::Pgsel => pgsel::read(bytes)?,
    };
    apply_score_selection(grasps, select)
}

fn apply_score_selection(
    mut grasps: Vec<HandGrasp>,
    select: &Selection,
) -> Result<Vec<HandGrasp>, ImportError> {
    if select.min_score.is_some() || select.top.is_some() {
        if let Some(g) = grasps.iter().find(|g| g.score.is_none()) {
            return Err(ImportError::row(
                g.row,
                g.line,
                "select.min_score and select.top need a score, and this grasp has none",
            ));
        }
    }
    let score = |g: &HandGrasp| g.score.unwrap_or(Real::NEG_INFINITY);
    if let Some(min) = select.min_score {
        grasps.retain(|g| score(g) >= min);
    }
    if let Some(top) = select.top {
        if grasps.len() > top {
            let mut order: Vec<usize> = (0..grasps.len()).collect();
            order.sort_by(|&a, &b| {
                score(&grasps[b])
                    .total_cmp(&score(&grasps[a]))
                    .then(a.cmp(&b))
            });
            let mut keep = vec![false; grasps.len()];
            for &i in &order[..top] {
                keep[i] = true;
            }
            let mut i = 0;
            grasps.retain(|_| {
                i += 1;
                keep[i - 1]
            });
        }
    }
    Ok(grasps)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn default_hand_to_tcp_axes() {
        // GPD and GraspNet: the TCP's z (approach) is the hand's x, its y (closing) the
        // hand's y. Contact-GraspNet: the TCP's z is the hand's z, its y the hand's x up
        // to sign (the closing line).
        for f in [GraspFormat::Gpd, GraspFormat::Graspnet] {
            let t = default_hand_to_tcp(f);
            assert_eq!(t.rot.column(2).into_owned(), Vec3::x());
            assert_eq!(t.rot.column(1).into_owned(), Vec3::y());
            assert!((t.rot.determinant() - 1.0).abs() < 1e-15);
        }
        let t = default_hand_to_tcp(GraspFormat::ContactGraspnet);
        assert_eq!(t.rot.column(2).into_owned(), Vec3::z());
        assert_eq!(t.rot.column(1).into_owned().abs(), Vec3::x());
        assert!((t.rot.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rotations_are_checked() {
        let x = Vec3::x();
        let y = Vec3::y();
        let z = Vec3::z();
        assert!(rotation_from_columns(x, y, z).is_ok());
        let e = rotation_from_columns(x, z, y).unwrap_err();
        assert!(e.contains("left-handed"), "{e}");
        let e = rotation_from_columns(x, y * 1.01, z).unwrap_err();
        assert!(e.contains("not orthonormal"), "{e}");
        let e = rotation_from_columns(x, y, Vec3::new(0.0, 0.0, Real::NAN)).unwrap_err();
        assert!(e.contains("non-finite"), "{e}");
        // Six decimals pass and come back orthonormal.
        let c = (0.3f64).cos();
        let s = (0.3f64).sin();
        let r6 = |v: Real| (v * 1e6).round() / 1e6;
        let m = rotation_from_columns(
            Vec3::new(r6(c), r6(s), 0.0),
            Vec3::new(r6(-s), r6(c), 0.0),
            z,
        )
        .unwrap();
        assert!((m.transpose() * m - Mat3::identity()).amax() < 1e-14);
    }

    #[test]
    fn score_selection() {
        let g = |row: usize, score: Real| HandGrasp {
            row,
            line: None,
            id: None,
            pose: Se3::identity(),
            score: Some(score),
            width: None,
        };
        let all = vec![g(0, 0.5), g(1, 0.9), g(2, 0.1), g(3, 0.9)];
        let sel = Selection {
            top: Some(2),
            ..Selection::default()
        };
        let kept = apply_score_selection(all.clone(), &sel).unwrap();
        assert_eq!(kept.iter().map(|g| g.row).collect::<Vec<_>>(), vec![1, 3]);
        let sel = Selection {
            min_score: Some(0.5),
            ..Selection::default()
        };
        let kept = apply_score_selection(all, &sel).unwrap();
        assert_eq!(
            kept.iter().map(|g| g.row).collect::<Vec<_>>(),
            vec![0, 1, 3]
        );
    }
}
