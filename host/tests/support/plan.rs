//! The one `plan` helper of the integration tests: a model file planned
//! through the library ([`formwork::plan::plan`]) exactly as `formwork plan
//! MODEL --out OUT --json` plans it, its outputs written, and the report as the
//! JSON object that command prints.

use formwork::mesh::intake::{self, LoadOptions, Units};
use formwork::mesh::RemeshOptions;
use formwork::plan::{PlanOptions, Quiet, Shortfall, WrittenDesign};
use std::path::Path;

/// What a plan made, as the tests read it.
pub struct Planned {
    /// The report, as `formwork plan --json` prints it.
    pub json: serde_json::Value,
    /// Why the plan falls short, if it does (a non-zero exit of the command).
    pub shortfall: Option<Shortfall>,
    /// The written design as the panel study's split step continues from it.
    pub written: Option<WrittenDesign>,
}

/// The small budget of most plan tests: 4 panels, 3 iterations, about 300
/// working vertices, no supports.
pub fn small() -> PlanOptions {
    PlanOptions {
        panels: 4,
        iterations: 3,
        working: RemeshOptions {
            target_vertices: Some(300),
            ..RemeshOptions::default()
        },
        supports: None,
        ..PlanOptions::default()
    }
}

/// [`PlanOptions`] at about `vertices` working vertices.
pub fn at_resolution(vertices: usize, options: PlanOptions) -> PlanOptions {
    PlanOptions {
        working: RemeshOptions {
            target_vertices: Some(vertices),
            ..options.working
        },
        ..options
    }
}

/// Plans the model file `model` (in metres; `open_top` accepts an open
/// surface, as `--open-top` does) with `options`, writes every output into
/// `out`, and returns the report; Err is the message `formwork plan` would
/// print for the failure.
pub fn plan(
    model: &Path,
    open_top: bool,
    options: &PlanOptions,
    out: &Path,
) -> Result<Planned, String> {
    let loaded = intake::load(
        model,
        &LoadOptions {
            units: Units::M,
            size: None,
            open_top,
        },
    )
    .map_err(|e| e.to_string())?;
    let outcome = formwork::plan::plan(&loaded, options, &Quiet).map_err(|e| e.to_string())?;
    let shortfall = outcome.shortfall.clone();
    let written = outcome.written.clone();
    let report = outcome.write(out, &Quiet).map_err(|e| e.to_string())?;
    Ok(Planned {
        json: serde_json::to_value(&report).map_err(|e| e.to_string())?,
        shortfall,
        written,
    })
}

/// [`plan`] that must succeed with nothing short: its report.
pub fn planned(model: &Path, options: &PlanOptions, out: &Path) -> serde_json::Value {
    let p = plan(model, false, options, out).unwrap_or_else(|e| panic!("plan: {e}"));
    assert!(p.shortfall.is_none(), "plan falls short: {:?}", p.shortfall);
    p.json
}
