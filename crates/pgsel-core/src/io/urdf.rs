//! URDF → [`Model`] and its [`GeometryModel`], and nothing else.
//!
//! The text is scanned first (`urdf/scan.rs`: nesting depth, link and joint counts,
//! entity declarations, numeric attributes), then `urdf/xml.rs` reads the XML with
//! roxmltree into urdf-rs's data model; what a URDF parser accepts (NaN numbers, missing
//! limits, cycles, duplicate names, non-physical inertias) is checked here, with an error that
//! names the element (`urdf/elements.rs`), and the checked tree assembled into the
//! model (`urdf/assemble.rs`). Mesh URIs are kept as written: they are resolved when the
//! collision geometry is built, so a model whose meshes are missing still loads.

mod assemble;
mod elements;
mod options;
mod scan;
mod xml;

use std::path::Path;

pub use options::{ModelOptions, DEFAULT_GRAVITY};

use super::file::{read_text, FileKind, ReadTextError};
use crate::error::{Error, Result};
pub use crate::model::PackageResolver;
use crate::model::{GeometryModel, Model, PANDA_TCP, PANDA_URDF};

/// Load the kinematic model of a URDF file (its geometry checked, no mesh touched).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::UrdfParse`] when it is not a
/// URDF, [`Error::Urdf`] naming the element when it is invalid.
pub fn from_file(path: &Path, options: &ModelOptions) -> Result<Model> {
    from_file_with_geometry(path, options).map(|(model, _)| model)
}

/// Load a URDF file: the kinematic model and its geometry (mesh URIs resolved relative
/// to the file's directory and through the options' package map, when the collision
/// geometry is built).
///
/// # Errors
/// As [`from_file`].
pub fn from_file_with_geometry(
    path: &Path,
    options: &ModelOptions,
) -> Result<(Model, GeometryModel)> {
    let file = read_text(path, FileKind::Urdf).map_err(|e| match e {
        ReadTextError::Io(e) => e,
        ReadTextError::NotUtf8 => Error::UrdfParse {
            origin: path.display().to_string(),
            message: "the file is not UTF-8 text".into(),
        },
    })?;
    assemble::build(
        &file.text,
        &path.display().to_string(),
        Some(file.dir),
        options,
    )
}

/// Load the kinematic model of a URDF given as a string; `origin` names it in errors.
///
/// # Errors
/// As [`from_file`].
pub fn from_str(text: &str, origin: &str, options: &ModelOptions) -> Result<Model> {
    from_str_with_geometry(text, origin, None, options).map(|(model, _)| model)
}

/// Load a URDF given as a string: the kinematic model and its geometry. Relative mesh
/// paths resolve against `dir` (the URDF's directory, if it has one; without it only
/// `package://` ones resolve).
///
/// # Errors
/// As [`from_file`].
pub fn from_str_with_geometry(
    text: &str,
    origin: &str,
    dir: Option<&Path>,
    options: &ModelOptions,
) -> Result<(Model, GeometryModel)> {
    assemble::build(text, origin, dir.map(Path::to_path_buf), options)
}

/// The bundled Franka Emika Panda with options and its geometry: TCP `panda_hand_tcp`
/// unless the options name one, fingers locked at 0 unless they say otherwise.
///
/// # Errors
/// When an option does not fit the Panda (unknown TCP, a locked value outside its
/// limits).
pub fn panda_with_geometry(options: &ModelOptions) -> Result<(Model, GeometryModel)> {
    let mut o = options.clone();
    if o.tcp.is_none() {
        o.tcp = Some(PANDA_TCP.to_string());
    }
    from_str_with_geometry(PANDA_URDF, "builtin:panda", None, &o)
}

impl Model {
    /// The bundled Franka Emika Panda (`assets/robots/panda`), TCP `panda_hand_tcp`,
    /// fingers locked at 0.
    pub fn panda() -> Model {
        Self::panda_with(&ModelOptions::default())
            .unwrap_or_else(|e| unreachable!("the bundled Panda URDF is valid: {e}"))
    }

    /// The bundled Panda with options (TCP, locked finger values, base, gravity).
    ///
    /// # Errors
    /// When an option does not fit the Panda (unknown TCP, a locked value outside its
    /// limits).
    pub fn panda_with(options: &ModelOptions) -> Result<Model> {
        panda_with_geometry(options).map(|(model, _)| model)
    }
}
