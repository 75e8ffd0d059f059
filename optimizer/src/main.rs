//! `wheelrail`: the command-line front end.

/// Human-readable output: on stdout, or on stderr when stdout carries JSON (`--json -`); write
/// errors (a closed pipe) are ignored.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::output::say_fmt(format_args!($($arg)*))
    };
}

mod cli;

fn main() {
    std::process::exit(cli::run());
}
