//! `siloflow serve`: the JSON API of `run`, `discharge` and `curve` over HTTP (axum on tokio),
//! bound to this machine by default. Every request is bounded: its body (a scene file's limit),
//! the rows it asks for, the solves running at once and the time a reply may take; no request
//! reaches the file system.

mod api;
mod figure;
mod form;
mod reply;
mod results;
mod validation;

use std::io::Write as _;

use crate::args::ServeArgs;
use crate::failure::Failure;

/// The solves that run at once; further requests wait for one to finish.
pub const SOLVERS: usize = 4;

/// Start the server on `args.bind`:`args.port`, print its address on standard output and serve
/// until interrupted (Ctrl-C ends the process, exit 130).
pub fn run(args: &ServeArgs) -> Result<(), Failure> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .max_blocking_threads(SOLVERS)
        .enable_all()
        .build()
        .map_err(|e| Failure::Internal(format!("cannot start the server: {e}")))?;
    runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind((args.bind, args.port))
            .await
            .map_err(|e| {
                Failure::BadInput(format!(
                    "--bind {} --port {}: cannot listen there: {e}",
                    args.bind, args.port
                ))
            })?;
        let address = listener
            .local_addr()
            .map_err(|e| Failure::Internal(format!("cannot read the server's address: {e}")))?;
        let mut out = std::io::stdout().lock();
        // The address, so that a caller that asked for port 0 learns the port.
        writeln!(out, "siloflow: serving http://{address}/ (Ctrl-C stops)")
            .and_then(|()| out.flush())
            .map_err(crate::output::stream_failure)?;
        drop(out);
        axum::serve(listener, api::router())
            .await
            .map_err(|e| Failure::Internal(format!("the server stopped: {e}")))
    })
}
