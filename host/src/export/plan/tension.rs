//! The strings' expected tensions through the pour ([`FILL_FRACTIONS`]).
//!
//! Partial fill (fraction f of the full plaster volume V): the level h_f where the
//! liquid below it holds f·V is first found on the full-fill shape
//! ([`crate::export::fill::level_for_volume`]); the forward solve at h_f (pressure only
//! below h_f) is warm-started from the previous level, going down from full;
//! its own wet volume is then measured and h_f corrected by the secant
//! Δh = (f·V − V(h_f))/A(h_f), A the wet cross-section dV/dh, until the volume is
//! within `volume_tolerance`·V (at most `max_level_corrections` times), each
//! solve held to [`PlanParams::level_tolerance`]. Where
//! Newton stalls (slack fabric above a low fill) the level is relaxed instead
//! ([`crate::solve::relax`]); a level neither converges at has no tensions
//! (`None`: "not computed") rather than failing the whole plan.

use super::{PlanBuildError, PlanParams};
use crate::export::fill::{level_for_volume, volume_below};
use crate::physics::{Hydrostatic, Load, Model};
use crate::rig::plan::FILL_FRACTIONS;
use crate::solve::{NewtonParams, RelaxParams, Solver};
use nalgebra::Point3;

/// Each string's tension at [`FILL_FRACTIONS`], N, by partial-fill forward solves;
/// `None` at a level whose solve did not converge (logged as a warning).
///
/// Each level is solved by Newton from the level above; where Newton stalls —
/// low fills leave most of the fabric slack above the liquid — by implicit
/// viscous relaxation ([`Solver::relax`]) from the same warm start, which
/// converges to the same kind of equilibrium (the same residual bound), and so
/// are all lower levels, which are slacker still. A level neither reaches is
/// left out rather than filled with an unconverged state's tensions, and the
/// next level down starts again from the last equilibrium.
pub fn tension_by_fill(
    model: &Model,
    full: &[Point3<f64>],
    solver: &mut Solver,
    newton: &NewtonParams,
    params: &PlanParams,
) -> Result<Vec<[Option<f64>; 10]>, PlanBuildError> {
    let Load::Hydrostatic(hy) = model.load else {
        return Err(PlanBuildError::NotHydrostatic);
    };
    // Without strings the table is empty: no partial-fill solve is needed.
    if model.strings.is_empty() {
        return Ok(Vec::new());
    }
    // One Newton stage and no load continuation: scaling the load of a warm
    // start taken from another fill level leads nowhere near an equilibrium.
    let newton = &NewtonParams {
        max_iterations: newton.stage_iterations.min(newton.max_iterations),
        tolerance: newton.tolerance.max(params.level_tolerance),
        ..newton.clone()
    };
    let relax = RelaxParams {
        tolerance: newton.tolerance,
        max_iterations: params.relax_iterations,
        ..RelaxParams::default()
    };
    let up = hy.up;
    let v_full = volume_below(full, &model.faces, &up, hy.fill_level);
    let mut table = vec![[None; 10]; model.strings.len()];
    for (s, row) in model.strings.iter().zip(table.iter_mut()) {
        row[9] = Some(s.tension(full));
    }
    let mut x = full.to_vec();
    let mut partial = model.clone();
    let mut slack = false;
    for k in (0..FILL_FRACTIONS.len() - 1).rev() {
        let f = FILL_FRACTIONS[k];
        let percent = 100.0 * f;
        let target = f * v_full;
        let mut level = level_for_volume(
            full,
            &model.faces,
            &up,
            target,
            hy.fill_level,
            1e-9 * v_full,
        );
        let mut solved = None;
        for attempt in 0..=params.max_level_corrections {
            partial.load = Load::Hydrostatic(Hydrostatic {
                fill_level: level,
                ..hy
            });
            let start: &[Point3<f64>] = solved.as_deref().unwrap_or(&x);
            let mut eq = None;
            if !slack {
                let e = solver
                    .solve(&partial, start, newton)
                    .map_err(|source| PlanBuildError::Solve { percent, source })?;
                if e.converged {
                    eq = Some(e);
                } else {
                    tracing::info!(
                        percent,
                        residual = e.residual_rel,
                        "partial-fill Newton stalled: relaxing this and the lower levels"
                    );
                    slack = true;
                }
            }
            let eq = match eq {
                Some(e) => e,
                None => solver
                    .relax(&partial, start, &relax)
                    .map_err(|source| PlanBuildError::Solve { percent, source })?,
            };
            if !eq.converged {
                tracing::warn!(
                    "expected tensions at {percent:.0} % fill not computed: the forward solve did not converge (relative residual {:.2e})",
                    eq.residual_rel
                );
                solved = None;
                break;
            }
            let v = volume_below(&eq.positions, &model.faces, &up, level);
            let y = solved.insert(eq.positions);
            if (v - target).abs() <= params.volume_tolerance * v_full
                || attempt == params.max_level_corrections
            {
                break;
            }
            let dh = 1e-4 * (hy.fill_level - level).abs().max(1e-3);
            let area = (volume_below(y, &model.faces, &up, level + dh)
                - volume_below(y, &model.faces, &up, level - dh))
                / (2.0 * dh);
            if area <= 0.0 {
                break;
            }
            level = (level + (target - v) / area).min(hy.fill_level);
        }
        if let Some(y) = solved {
            for (s, row) in model.strings.iter().zip(table.iter_mut()) {
                row[k] = Some(s.tension(&y));
            }
            x = y;
        }
    }
    Ok(table)
}
