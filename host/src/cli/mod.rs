//! Shared pieces of the subcommands: context, logging, the intake flags, output,
//! progress and exit codes.

pub mod exit;
pub mod export;
pub mod inspect;
pub mod intake_args;
pub mod orient;
pub mod output;
pub mod panels;
pub mod plan;
pub mod progress;
pub mod rig;
pub mod simulate;
pub mod statics;
pub mod support_args;

/// What every subcommand gets besides its own arguments.
#[derive(Clone, Copy, Debug)]
pub struct Ctx {
    /// `--json`: one JSON object on stdout, nothing else there.
    pub json: bool,
}

/// The log filter without `RUST_LOG`: warnings, but only errors from tokio-modbus,
/// whose warnings about each corrupt or lost frame the rig client already retries and
/// reports itself.
pub const DEFAULT_LOG_FILTER: &str = "warn,tokio_modbus=error";

/// Logs to stderr through `tracing`, filtered by `RUST_LOG` (default:
/// [`DEFAULT_LOG_FILTER`]).
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(DEFAULT_LOG_FILTER));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_target(false)
        .init();
}
