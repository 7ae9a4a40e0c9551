//! Scenes (`docs/scene-format.md`): the file types ([`mod@file`]), parsing JSON or YAML 1.2
//! with a span index ([`parse`]), the errors ([`error`]), validation into a
//! ready-to-rank [`Scene`] (`validate.rs`, one function per section) and loading
//! (`load.rs`).
//!
//! Every problem is a [`SceneIssue`] that names the field path (`grasps[3].quaternion`),
//! and, where the text allows it, the line, column and byte span of the offending text.
//! Validation collects every semantic issue it finds before giving up.
mod collect;
pub mod error;
pub mod file;
mod grasps;
mod load;
pub mod parse;
mod ready;
mod valid;
mod validate;

pub use error::{SceneError, SceneIssue};
pub use file::*;
pub use load::{load_scene, scene_from_spec, scene_from_text};
pub use parse::{parse_scene_text, Format};
pub use valid::{Grasp, Gripper, InputFile, Object, Scene, SceneSource};
