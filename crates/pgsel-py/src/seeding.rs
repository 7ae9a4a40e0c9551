//! `Robot.suggested_seed`: the core's seed suggestion for the robot alone
//! (`pgsel_core::seeding::suggest_seed_for_robot`).
use pgsel_core::ik::Tcp;
use pgsel_core::math::Real;
use pgsel_core::model::GeometryModel;
use pgsel_core::seeding::suggest_seed_for_robot;
use pgsel_core::Model;

use crate::errors::{guard_core, Failure};

/// The suggested seed of `model` with its collision `geometry` and `tcp`, `None` when
/// there is none; mesh errors and panics as [`Failure`].
pub(crate) fn suggested_seed(
    model: &Model,
    geometry: &GeometryModel,
    tcp: &Tcp,
) -> Result<Option<Vec<Real>>, Failure> {
    guard_core("suggested_seed", || {
        Ok(suggest_seed_for_robot(model, geometry, tcp)?.map(|s| s.q))
    })
}
