//! Writing results to stdout: one JSON object with `--json`, else a human summary.
//! A closed pipe (`formwork inspect | head`) is not an error.

use super::exit::{Exit, Failure};
use super::Ctx;
use serde::Serialize;
use std::io::{self, Write};

/// Print `value` as one JSON object (with `--json`) or through `human`.
pub fn emit<T: Serialize>(
    ctx: &Ctx,
    value: &T,
    human: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), Failure> {
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let written = if ctx.json {
        serde_json::to_writer(&mut out, value)
            .map_err(io::Error::other)
            .and_then(|()| writeln!(out))
    } else {
        human(&mut out)
    };
    match written.and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            Err(Failure::new(Exit::Io, "writing to stdout", e))
        }
        _ => Ok(()),
    }
}
