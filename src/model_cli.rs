//! `spinejump model ...`: list, show and evaluate the generated models.
//! (Interface placeholder; the implementation lands with the model pipeline.)

/// Subcommands of `spinejump model`.
#[derive(Debug, clap::Subcommand)]
pub enum ModelCommand {
    /// List the generated models with their coordinates, inputs and parameters.
    List,
}

/// Run a `spinejump model` subcommand.
pub fn run(cmd: ModelCommand) -> Result<(), Box<dyn std::error::Error>> {
    match cmd {
        ModelCommand::List => Err("model list: the model pipeline has not landed yet".into()),
    }
}
