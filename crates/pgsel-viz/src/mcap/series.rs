//! `pgsel.Sample`: one JSON message per sample of a replayed grasp, for Foxglove's Plot
//! panel (`/pgsel/series`), with its JSON Schema.
use pgsel_core::grasp::{GraspReport, SampleSeries};
use serde_json::{json, Value};

/// The schema's name.
pub const SAMPLE_SCHEMA_NAME: &str = "pgsel.Sample";

/// The JSON Schema of a `pgsel.Sample` message.
pub fn sample_schema() -> Value {
    let num = |d: &str| json!({"type": ["number", "null"], "description": d});
    let text = |d: &str| json!({"type": ["string", "null"], "description": d});
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": SAMPLE_SCHEMA_NAME,
        "description": "One sample of a grasp's motion as pgsel ranked it (docs/visualization.md)",
        "type": "object",
        "required": ["timestamp", "grasp", "rank", "sample", "t"],
        "additionalProperties": false,
        "properties": {
            "timestamp": {
                "type": "object",
                "description": "Recording time",
                "required": ["sec", "nsec"],
                "additionalProperties": false,
                "properties": {
                    "sec": {"type": "integer", "minimum": 0},
                    "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
                }
            },
            "grasp": {"type": "string", "description": "Grasp id"},
            "rank": {"type": ["integer", "null"], "description": "Rank, 1 = best; null when infeasible"},
            "sample": {"type": "integer", "minimum": 0, "description": "Sample index k"},
            "t": {"type": "number", "description": "Trajectory time t_k (s)"},
            "clearance": num("Distance of the nearest arm link to the nearest obstacle (m)"),
            "clearance_link": text("That link"),
            "clearance_obstacle": text("That obstacle"),
            "torque_norm": num("‖τ_k‖ with the payload"),
            "effort_ratio": num("max_j |τ_kj| / effort limit_j"),
            "effective_mass": num("Effective mass along the object's velocity (kg)"),
            "manipulability": num("Manipulability index a_k")
        }
    })
}

/// The message of sample `k` of grasp `g`.
pub fn sample_message(g: &GraspReport, k: usize, t: f64, log_ns: u64) -> Value {
    let empty = SampleSeries::default();
    let s = g.series.as_ref().unwrap_or(&empty);
    let at = |v: &Vec<Option<f64>>| v.get(k).copied().flatten();
    let c = s.clearance.get(k).and_then(Option::as_ref);
    json!({
        "timestamp": {"sec": log_ns / 1_000_000_000, "nsec": log_ns % 1_000_000_000},
        "grasp": g.id,
        "rank": g.rank,
        "sample": k,
        "t": t,
        "clearance": c.map(|c| c.distance),
        "clearance_link": c.map(|c| c.link.clone()),
        "clearance_obstacle": c.map(|c| c.obstacle.clone()),
        "torque_norm": at(&s.torque_norm),
        "effort_ratio": at(&s.effort_ratio),
        "effective_mass": at(&s.effective_mass),
        "manipulability": at(&s.manipulability),
    })
}
