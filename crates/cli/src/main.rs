//! `siloflow`: silo discharge predictions from TOML scenes (SI units throughout).

// The argument structs' doc comments are the `--help` texts: `[kg]` is a unit, not a link, and
// `Do<N>mm` a file name, not a tag.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod accuracy;
mod args;
mod commands;
mod dem_deck;
mod design;
mod failure;
mod figures;
mod files;
mod fit;
mod fit_report;
mod friction_table;
mod input;
mod output;
mod page;
mod plot;
mod reports;
mod rich_text;
mod sampling;
mod serve;
mod sweep;
mod validate;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    files::remove_partial_outputs_on_interrupt();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            if !matches!(failure, failure::Failure::ClosedPipe) {
                // A failing standard error (`2> /dev/full`) leaves only the exit code.
                let _ = writeln!(std::io::stderr(), "siloflow: {failure}");
            }
            ExitCode::from(failure.exit_code())
        }
    }
}
