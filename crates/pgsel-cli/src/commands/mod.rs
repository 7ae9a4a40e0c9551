//! One module per subcommand.
mod inspect;
mod rank;
mod rank_many;
mod refine;
mod sample;
mod schema;
mod validate;

use crate::args::{Cli, Command};
use crate::diagnostics::Failure;

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Rank(a) => rank::run(&a),
        Command::RankMany(a) => rank_many::run(&a),
        Command::Validate { scene } => validate::run(&scene),
        Command::Schema { output, refine } => schema::run(output, refine),
        Command::Refine(a) => refine::run(&a),
        Command::Sample(a) => sample::run(&a),
        Command::Inspect { urdf, tcp } => inspect::run(&urdf, tcp.as_deref()),
    }
}
