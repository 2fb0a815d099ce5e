//! `siloflow`: silo discharge predictions from TOML scenes (SI units throughout).

mod accuracy;
mod args;
mod commands;
mod failure;
mod figures;
mod files;
mod fit;
mod input;
mod output;
mod plot;
mod sweep;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("siloflow: {failure}");
            ExitCode::from(failure.exit_code())
        }
    }
}
