//! Progress display on stderr, drawn only when stderr is a terminal (indicatif hides
//! itself otherwise, so CI logs and pipes stay clean).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::Duration;

/// A spinner labelled `msg` for work without a known length; ticks by itself.
/// The stage is also logged at info level, so a log (`RUST_LOG=formwork=info`)
/// without a terminal still shows which stage a long run is in.
pub fn spinner(msg: &'static str) -> ProgressBar {
    tracing::info!(stage = msg, "stage");
    let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} {elapsed}") {
        pb.set_style(style);
    }
    pb.set_message(msg);
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}
