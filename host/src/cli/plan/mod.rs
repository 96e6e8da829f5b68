//! `formwork plan`: the whole inverse design of one model — intake → working mesh →
//! panels → orientation search (stability map and sampling loop) → optimization →
//! supports (planes, strings, cables, each followed by re-optimization; skipped
//! with `--no-supports`) → seam equalization and one forward solve of the
//! equalized design (warm started from the last equilibrium; the predicted shape,
//! the deviation, the wrinkle figure, the tensions and the report all come from
//! it) — then writing design.json (with the supports), the predicted shape, the
//! patterns, plan.json and the report, all rendered in memory before the first
//! file is written.

mod args;
mod checks;
mod outputs;
mod report;
mod stages;
mod study;
mod written;

pub use args::Args;

use super::exit::{Exit, Failure};
use super::output::emit;
use super::Ctx;
use formwork::design::optimize::figures::Deviation;
use outputs::{render_outputs, write_outputs};
use report::{warnings, write_human, Report, Seconds};
use stages::{
    fill_head as choose_head, panels, search_orientation, stability_map, supports, Designed,
};
use std::time::Instant;
use written::{check_written, equalize_and_settle};

/// Run `plan`: every stage and every output in memory first, then all files
/// written together (checked first, each atomically), so a failure of any stage
/// leaves no new file behind.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let t_all = Instant::now();
    let (loaded, load_s) = timed(|| args.intake.load())?;
    let file = &loaded.file;
    // The working mesh: the intake mesh remeshed to --resolution/--edge (about 3000
    // vertices by default), so coarse CAD exports get usable triangles.
    let (working, working_s) = timed(|| Ok(args.intake.working(&loaded)?.mesh))?;
    let ((panelled, panel_report), panels_s) = timed(|| panels(args, &working, file))?;
    let mut options = args.optimize_options(working.diag());
    let (study, study_s) = timed(|| study::panel_study(args, &working, &options, file))?;
    let ((sewn, map), orientation_s) = timed(|| stability_map(&panelled, &options, file))?;
    let (fill_head, head_s) = timed(|| choose_head(args, &sewn, &map, &mut options, file))?;
    let (found, optimization_s) =
        timed(|| search_orientation(args, &panelled, &map, &options, file))?;
    let (supported, supports_s) = timed(|| supports(args, &found.best, &options, file))?;
    let designed = Designed {
        sewn,
        map,
        found,
        supported,
        panel_report,
        fill_head,
    };
    let (written, equalization_s) = timed(|| equalize_and_settle(&designed, &options))?;
    let checks = check_written(args, &working, &designed, &written, &options)?;

    let seconds = Seconds {
        panel_study: 0.0,
        load: load_s,
        working_mesh: working_s,
        panels: panels_s,
        orientation: orientation_s,
        optimization: optimization_s,
        supports: supports_s,
        equalization: equalization_s,
        robustness: checks.robustness_s,
        pour: checks.pour_s,
        statics: head_s + checks.statics_s,
        outputs: 0.0,
        write: 0.0,
        total: 0.0,
    };
    let mut report = Report::new(
        file, &working, &options, &designed, &written, checks, seconds,
    );
    report.seconds.panel_study = study_s;
    report.panel_study = (!args.panel_study.is_empty()).then_some(study);
    report.warnings = warnings(
        &report,
        &designed.sewn,
        &written.settled.equilibrium.positions,
    );
    for w in &report.warnings {
        tracing::warn!("{w}");
    }

    let (rendered, outputs_s) =
        timed(|| render_outputs(args, &report, &designed, &written, &options))?;
    report.seconds.outputs = outputs_s;
    let (summary, write_s) = timed(|| write_outputs(&args.out_dir(), rendered))?;
    report.seconds.write = write_s;
    report.seconds.total = t_all.elapsed().as_secs_f64();
    report.files = summary
        .files
        .iter()
        .map(|p| p.display().to_string())
        .collect();

    emit(ctx, &report, |w| write_human(w, &report))?;
    deviation_bound(args, &report.deviation.final_)
}

/// One stage run and timed: its result and its wall time, s (the report's
/// `seconds`).
fn timed<T>(stage: impl FnOnce() -> Result<T, Failure>) -> Result<(T, f64), Failure> {
    let t = Instant::now();
    let out = stage()?;
    Ok((out, t.elapsed().as_secs_f64()))
}

/// The exit due to `--max-deviation`: a bound error (exit code 5) when the
/// written design's largest deviation `last` exceeds it, once every file is
/// written and the report emitted.
fn deviation_bound(args: &Args, last: &Deviation) -> Result<(), Failure> {
    match args.max_deviation {
        Some(m) if last.max_m > m => Err(Failure::new(
            Exit::BoundNotMet,
            "deviation",
            format!(
                "the best design deviates up to {:.2} mm, more than --max-deviation {:.2} mm (design written to {})",
                last.max_m * 1e3,
                m * 1e3,
                args.out_dir().display()
            ),
        )),
        _ => Ok(()),
    }
}
