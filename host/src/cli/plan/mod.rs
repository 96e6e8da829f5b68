//! `formwork plan`: the command line of [`formwork::plan`]. It loads the model,
//! maps the flags to [`formwork::plan::PlanOptions`], runs the plan with
//! spinners for its stages, writes the outputs into `--out`, and renders the
//! report (the human summary, or one JSON object with `--json`); the exit code
//! follows the outcome (docs/exit-codes.md).

mod args;
mod summary;

pub use args::Args;

use super::exit::{Exit, Failure};
use super::output::emit;
use super::progress::Spinners;
use super::Ctx;
use formwork::plan::{plan, ErrorKind, PlanError, Report, Shortfall};
use std::time::Instant;
use summary::write_report;

/// Run `plan`: every stage and every output in memory first, then all files
/// written together (checked first, each atomically), so a failure of any stage
/// leaves no new file behind.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let t_load = Instant::now();
    let loaded = args.intake.load()?;
    let load_s = t_load.elapsed().as_secs_f64();
    let progress = Spinners::default();
    let outcome = plan(&loaded, &args.options(), &progress).map_err(failure)?;
    let shortfall = outcome.shortfall.clone();
    let mut report = outcome.write(&args.out_dir(), &progress).map_err(failure)?;
    let seconds = match &mut report {
        Report::Planned(r) => &mut r.seconds,
        Report::Fallback(r) => &mut r.seconds,
    };
    seconds.load = load_s;
    seconds.total += load_s;
    emit(ctx, &report, |w| write_report(w, &report))?;
    match shortfall {
        None => Ok(()),
        Some(Shortfall::Failed {
            kind,
            reason,
            written,
        }) => Err(Failure {
            exit: exit_of(kind),
            message: format!(
                "{reason} (the {} written to {})",
                written.describe(),
                args.out_dir().display()
            ),
        }),
        Some(Shortfall::DeviationBound { max_m, bound_m }) => Err(Failure::new(
            Exit::BoundNotMet,
            "deviation",
            format!(
                "the best design deviates up to {:.2} mm, more than --max-deviation {:.2} mm (design written to {})",
                max_m * 1e3,
                bound_m * 1e3,
                args.out_dir().display()
            ),
        )),
    }
}

/// The exit code of a failure of `kind`.
fn exit_of(kind: ErrorKind) -> Exit {
    match kind {
        ErrorKind::Io => Exit::Io,
        ErrorKind::Usage => Exit::Usage,
        ErrorKind::Invalid => Exit::Invalid,
        ErrorKind::NotConverged => Exit::NotConverged,
    }
}

/// The exit code of a plan error and its message.
fn failure(e: PlanError) -> Failure {
    Failure {
        exit: exit_of(e.kind()),
        message: e.to_string(),
    }
}
