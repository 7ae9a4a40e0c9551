//! Command-line arguments (clap).
use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// Rank candidate grasps by the motion they force on the arm after grasping.
#[derive(Debug, Parser)]
#[command(name = "pgsel", version, about)]
pub struct Cli {
    /// Raise (or lower) a limit of docs/limits.md, e.g. `--limit samples=5000000`;
    /// repeatable; overrides `PGSEL_LIMIT_<NAME>`.
    #[arg(long, global = true, value_name = "NAME=VALUE")]
    pub limit: Vec<String>,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Rank the grasps of a scene.
    Rank(RankArgs),
    /// Rank many scenes into one JSON-lines file, one line per scene (`docs/batch.md`).
    RankMany(RankManyArgs),
    /// Check a scene file and report every problem.
    Validate {
        /// Scene file (YAML or JSON).
        scene: PathBuf,
    },
    /// Print the JSON Schema of scene files (or, with --output, of the output document).
    Schema {
        /// The schema of `pgsel rank --format json`'s document instead.
        #[arg(long)]
        output: bool,
        /// The schema of `pgsel refine --format json`'s document instead.
        #[arg(long, conflicts_with = "output")]
        refine: bool,
    },
    /// Refine one grasp continuously on its grasp manifold (docs/refine.md).
    Refine(RefineArgs),
    /// Expand a grasp sampler spec (or a scene's grasps_sample) into grasps.
    Sample(SampleArgs),
    /// Show a robot model: chain, joints, limits, masses, TCP.
    Inspect {
        /// A URDF path or `builtin:panda`.
        urdf: String,
        /// The TCP link (the chain ends there).
        #[arg(long)]
        tcp: Option<String>,
    },
}

/// Output formats of `rank`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OutputFormat {
    /// A table for humans.
    Table,
    /// The JSON document of `docs/output.md`.
    Json,
    /// One CSV row per grasp.
    Csv,
}

/// `pgsel rank`.
#[derive(Debug, clap::Args)]
pub struct RankArgs {
    /// Scene file (YAML or JSON).
    pub scene: PathBuf,
    /// Weights `C,T,S,M` (collision, torque, safety, manipulability), overriding the
    /// scene's.
    #[arg(long, value_name = "C,T,S,M")]
    pub weights: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = OutputFormat::Table)]
    pub format: OutputFormat,
    /// Write the output to this file (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Include each grasp's joint trajectory and per-sample series (JSON only).
    #[arg(long)]
    pub trajectories: bool,
    /// Also re-evaluate the best grasps at perturbed poses (`params.pose_sensitivity`:
    /// by default the best 3, 32 copies each, within ±5 mm and ±5°;
    /// `docs/method.md#pose-sensitivity`).
    #[arg(long)]
    pub pose_sensitivity: bool,
    /// Write a Foxglove recording (MCAP) of the chosen grasps' motions
    /// (`docs/visualization.md`).
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Which grasps the recording replays: `all`, `best:N` or comma-separated ids.
    #[arg(long, value_name = "all|best:N|ID,...", default_value = "best:5")]
    pub mcap_grasps: String,
    /// Write the standard-score bar charts (the paper's figure) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Add a scatter of two raw objectives with the Pareto front to the --plot figure.
    #[arg(long, value_name = "O1,O2", requires = "plot")]
    pub plot_pareto: Option<String>,
    /// Write a self-contained HTML report (table, charts, reasons).
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Threads for the ranking (default: one per core); the result does not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
}

/// `pgsel rank-many` (`docs/batch.md`).
#[derive(Debug, clap::Args)]
pub struct RankManyArgs {
    /// Scenes: files, directories (every `.yaml`, `.yml` and `.json` under them, sorted),
    /// glob patterns (quoted, e.g. `'data/**/*.yaml'`) or `@LIST` (a file naming one
    /// scene a line).
    #[arg(required = true, value_name = "SCENES")]
    pub scenes: Vec<String>,
    /// The JSON-lines file: one line per scene, appended as each finishes.
    #[arg(long, value_name = "FILE.jsonl")]
    pub out: PathBuf,
    /// Continue an existing --out: keep the lines of scenes whose input files still have
    /// the hashes recorded there, rank the others.
    #[arg(long)]
    pub resume: bool,
    /// Threads for scenes and grasps together (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Weights `C,T,S,M` overriding every scene's.
    #[arg(long, value_name = "C,T,S,M")]
    pub weights: Option<String>,
    /// Include each grasp's joint trajectory and per-sample series in the lines.
    #[arg(long)]
    pub trajectories: bool,
    /// Also re-evaluate the best grasps at perturbed poses (`params.pose_sensitivity`:
    /// by default the best 3, 32 copies each, within ±5 mm and ±5°;
    /// `docs/method.md#pose-sensitivity`).
    #[arg(long)]
    pub pose_sensitivity: bool,
}

/// `pgsel sample` (`docs/sampler.md`).
#[derive(Debug, clap::Args)]
pub struct SampleArgs {
    /// Sampler spec file (YAML or JSON): one spec or a list, each with its `shape`.
    #[arg(required_unless_present = "scene", conflicts_with = "scene")]
    pub spec: Option<PathBuf>,
    /// Expand this scene's `grasps_sample` on its `object.shape` instead.
    #[arg(long, value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// Write to this file (atomically) instead of standard output; a grasps file is JSON
    /// when FILE ends in `.json`, YAML otherwise.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write the scene instead, with the sampled grasps inline under `grasps:` and
    /// `grasps_sample` removed (needs --scene).
    #[arg(long)]
    pub write_scene: bool,
}

/// Output formats of `refine`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RefineFormat {
    /// A table for humans.
    Table,
    /// The JSON document of `docs/refine.md#output`.
    Json,
}

/// `pgsel refine` (`docs/refine.md`).
#[derive(Debug, clap::Args)]
pub struct RefineArgs {
    /// Scene file (YAML or JSON).
    pub scene: PathBuf,
    /// The grasp to start from: an id, or `best` (the ranking's best).
    #[arg(long, value_name = "ID|best", default_value = "best")]
    pub grasp: String,
    /// Evaluations allowed, the start's included (1 to 100000).
    #[arg(long, value_name = "N", default_value_t = pgsel_core::grasp::refine::DEFAULT_BUDGET)]
    pub budget: usize,
    /// The 6-D neighbourhood's position radius (m), for objects without a cylinder, box
    /// or sphere shape.
    #[arg(long, value_name = "M", allow_negative_numbers = true, default_value_t = pgsel_core::grasp::refine::DEFAULT_POSITION_RADIUS)]
    pub position_radius: f64,
    /// The 6-D neighbourhood's angle radius (degrees).
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        default_value_t = 10.0
    )]
    pub angle_radius: f64,
    /// Output format (printed on standard output).
    #[arg(long, value_enum, default_value_t = RefineFormat::Table)]
    pub format: RefineFormat,
    /// Write the refined grasp to this pgsel grasp file (atomically; JSON when FILE ends
    /// in `.json`, YAML otherwise), to feed back into a scene's `grasps_file`.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}
