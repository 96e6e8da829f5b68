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

/// The stages of a [`formwork::plan`] as spinners: one for each stage while it
/// runs.
#[derive(Default)]
pub struct Spinners(std::sync::Mutex<Vec<ProgressBar>>);

impl formwork::plan::Progress for Spinners {
    fn begin(&self, stage: formwork::plan::Stage) {
        let pb = spinner(stage.label());
        self.0.lock().unwrap_or_else(|e| e.into_inner()).push(pb);
    }

    fn end(&self, _: formwork::plan::Stage) {
        let pb = self.0.lock().unwrap_or_else(|e| e.into_inner()).pop();
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
    }
}
