//! Command-line parsing and dispatch. Exit status: 0 success, 1 failure of a computation,
//! 2 invalid input (refused before any work).

mod analyze_cmd;
mod analyze_reduced;
mod args;
mod export_cmd;
mod fmu_cmd;
mod model_cmd;
mod modes_cmd;
mod optimize_cmd;
pub(crate) mod output;
mod plot_locus;
mod plots;
mod reduced_source;
mod study_cmd;
mod study_cmds;

use clap::Parser;

/// A command's failure: invalid input (exit status 2) or a failed computation (exit status 1).
#[derive(Debug)]
pub enum CliError {
    Input(String),
    Failure(String),
}

impl CliError {
    pub fn input(e: impl std::fmt::Display) -> Self {
        CliError::Input(e.to_string())
    }
    pub fn failure(e: impl std::fmt::Display) -> Self {
        CliError::Failure(e.to_string())
    }
}

pub type CliResult = Result<(), CliError>;

/// Parses the command line, runs the command and returns the process exit status.
pub fn run() -> i32 {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let outcome = std::panic::catch_unwind(|| dispatch(cli));
    match outcome {
        Ok(Ok(())) => 0,
        Ok(Err(CliError::Input(msg))) => {
            eprintln!("error: {msg}");
            2
        }
        Ok(Err(CliError::Failure(msg))) => {
            eprintln!("error: {msg}");
            1
        }
        Err(_) => {
            eprintln!(
                "error: internal error (a bug in wheelrail); please report it with the command line used"
            );
            1
        }
    }
}

fn dispatch(cli: args::Cli) -> CliResult {
    match cli.command {
        args::Command::Model(a) => model_cmd::run(a),
        args::Command::Analyze(a) => analyze_cmd::run(a),
        args::Command::Modes(a) => modes_cmd::run(a),
        args::Command::Export(a) => export_cmd::run(a),
        args::Command::Reduce(a) => study_cmds::reduce(a),
        args::Command::Threshold(a) => study_cmds::threshold(a),
        args::Command::Sweep(a) => study_cmds::sweep_cmd(a),
        args::Command::Optimize(a) => optimize_cmd::run(a),
        args::Command::Fmu(a) => fmu_cmd::run(a),
        args::Command::Study(a) => study_cmd::run(a),
    }
}
