//! Command-line arguments (clap).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "wheelrail",
    version,
    about = "Rail corrugation from friction-induced self-excited vibration of the wheel–rail system"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Show or check model files.
    Model(ModelArgs),
}

/// Where the model comes from: a model file with overrides.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelSource {
    /// Model file (TOML); the built-in default model when omitted.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Override one parameter, e.g. `--set mu=0.3` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

#[derive(Args, Debug)]
pub struct ModelArgs {
    /// Print the default model file, with every key commented.
    #[arg(long)]
    pub print_default: bool,
    /// Check a model file (with --set overrides) and print the resolved parameters.
    #[command(flatten)]
    pub source: ModelSource,
}
