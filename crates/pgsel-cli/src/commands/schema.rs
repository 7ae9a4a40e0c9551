//! `pgsel schema [--output | --refine]`: the JSON Schema of scene files, or of the output
//! document of `rank` or `refine`.
use crate::diagnostics::{emit, Failure};

/// Print the schema.
pub fn run(output: bool, refine: bool) -> Result<(), Failure> {
    let schema = if refine {
        pgsel_core::grasp::refine::refine_schema()
    } else if output {
        pgsel_core::grasp::output_schema()
    } else {
        pgsel_core::grasp::scene_schema()
    };
    let s = serde_json::to_string_pretty(&schema).map_err(|e| Failure::Internal(e.to_string()))?;
    emit(&(s + "\n"))
}
