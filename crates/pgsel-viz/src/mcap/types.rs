//! The recording's options, what it returns and its errors.
use std::str::FromStr;

use pgsel_core::math::Real;

/// Time between two grasps' windows (s): nothing moves in it.
pub const GAP: Real = 0.5;

/// The fixed frame every transform hangs from.
pub const WORLD_FRAME: &str = "world";

/// Which grasps to replay.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GraspChoice {
    /// The first `n` of the ranking's order (feasible best first, then infeasible).
    Best(usize),
    /// Every grasp, in the ranking's order.
    All,
    /// These grasp ids, in this order.
    Ids(Vec<String>),
}

impl Default for GraspChoice {
    fn default() -> Self {
        GraspChoice::Best(5)
    }
}

impl FromStr for GraspChoice {
    type Err = McapError;

    /// `all`, `best:N`, or a comma-separated list of grasp ids.
    fn from_str(s: &str) -> Result<Self, McapError> {
        let s = s.trim();
        if s == "all" {
            return Ok(GraspChoice::All);
        }
        if let Some(n) = s.strip_prefix("best:") {
            return match n.trim().parse::<usize>() {
                Ok(n) if n > 0 => Ok(GraspChoice::Best(n)),
                _ => Err(McapError::Choice(format!(
                    "'{s}': best:N needs a whole number N >= 1"
                ))),
            };
        }
        let ids: Vec<String> = s.split(',').map(|x| x.trim().to_string()).collect();
        if ids.iter().any(String::is_empty) {
            return Err(McapError::Choice(format!(
                "'{s}': expected all, best:N or comma-separated grasp ids (an id is empty)"
            )));
        }
        Ok(GraspChoice::Ids(ids))
    }
}

/// A file to attach to the recording.
#[derive(Clone, Debug)]
pub struct Attachment {
    /// Its name.
    pub name: String,
    /// Its media type.
    pub media_type: String,
    /// Its bytes.
    pub data: Vec<u8>,
}

/// Options of a recording.
#[derive(Clone, Debug, Default)]
pub struct McapOptions {
    /// Which grasps.
    pub grasps: GraspChoice,
    /// Files to attach (the CLI attaches the scene file and the ranking JSON).
    pub attachments: Vec<Attachment>,
}

/// One grasp's time window in the recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    /// The grasp's index in the report.
    pub grasp: usize,
    /// Its id.
    pub id: String,
    /// First log time (ns).
    pub start_ns: u64,
    /// Last log time (ns).
    pub end_ns: u64,
    /// Samples replayed.
    pub samples: usize,
}

/// What a recording holds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// The windows, in order.
    pub windows: Vec<Window>,
    /// Things drawn differently than asked (a visual mesh that did not load, drawn as the
    /// link's collision shapes), one sentence each.
    pub warnings: Vec<String>,
}

/// Why a recording could not be made.
#[derive(Debug, thiserror::Error)]
pub enum McapError {
    /// `--mcap-grasps` does not parse.
    #[error("--mcap-grasps {0}")]
    Choice(String),
    /// A chosen grasp id is not in the scene.
    #[error("--mcap-grasps: no grasp '{id}' in the scene (its grasps: {known})")]
    UnknownGrasp {
        /// The id.
        id: String,
        /// Some of the scene's ids.
        known: String,
    },
    /// The report was ranked without trajectories.
    #[error("the ranking holds no joint trajectories: rank with trajectories to record it")]
    NoTrajectories,
    /// The scene's geometry cannot be built.
    #[error("{0}")]
    Scene(String),
    /// Writing failed.
    #[error("writing the recording: {0}")]
    Write(String),
}

pub(super) fn write_err(e: impl std::fmt::Display) -> McapError {
    McapError::Write(e.to_string())
}
