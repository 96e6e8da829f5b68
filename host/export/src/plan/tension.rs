//! The strings' expected tensions through the pour ([`FILL_FRACTIONS`]).
//!
//! Partial fill (fraction f of the full plaster volume V): the level h_f at which the
//! container, in its own equilibrium at h_f (pressure only below h_f), holds f·V.
//! That volume W(h) = V(x̄(h), h) depends on the level twice: through the plane that
//! bounds the liquid and through the shape, which bulges more as the head grows, so
//! dW/dh exceeds the wet cross-section of any fixed shape and a correction by that
//! cross-section overshoots. The levels are found instead by the secant method on W
//! itself, from the points (h, W(h)) the solves have measured:
//!
//! - first guess: the level at which the shape of the level above holds f·V − b
//!   ([`crate::fill::level_for_volume`]), b the bulge of the level above: how
//!   much more its first solve held than the shape it was guessed on (0 for the first
//!   level). From one level to the next the shape changes alike, so b carries over
//!   and the guess lands near f·V;
//! - each correction: h ← h + (f·V − W(h))·(h − h′)/(W(h) − W(h′)), h′ the previous
//!   attempt at this level, else the level above (the full fill (h₀, V) for the
//!   first);
//!
//! until W is within `volume_tolerance`·V (at most `max_level_corrections`
//! corrections). Each solve is warm-started from the last equilibrium, going down from
//! full, and held to [`PlanParams::level_tolerance`]. Where Newton stalls (slack
//! fabric above a low fill) the level is relaxed instead ([`formwork_physics::solve::relax`]); a
//! level neither converges at has no tensions (`None`: "not computed") rather than
//! failing the whole plan.

use super::{PlanBuildError, PlanParams};
use crate::fill::{level_for_volume, volume_below};
use formwork_physics::solve::{NewtonParams, RelaxParams, Solver};
use formwork_physics::{Hydrostatic, Load, Model};
use formwork_rig::plan::FILL_FRACTIONS;
use nalgebra::Point3;

/// Each string's tension at [`FILL_FRACTIONS`], N, by partial-fill forward solves
/// ([`fill_levels`]); `None` at a level whose solve did not converge (logged as a
/// warning). Without strings the table is empty and nothing is solved.
pub fn tension_by_fill(
    model: &Model,
    full: &[Point3<f64>],
    solver: &mut Solver,
    newton: &NewtonParams,
    params: &PlanParams,
) -> Result<Vec<[Option<f64>; 10]>, PlanBuildError> {
    if !matches!(model.load, Load::Hydrostatic(_)) {
        return Err(PlanBuildError::NotHydrostatic);
    }
    if model.strings.is_empty() {
        return Ok(Vec::new());
    }
    let levels = fill_levels(model, full, solver, newton, params)?;
    let mut table = vec![[None; 10]; model.strings.len()];
    for (s, row) in model.strings.iter().zip(table.iter_mut()) {
        row[9] = Some(s.tension(full));
        for (cell, level) in row.iter_mut().zip(&levels) {
            *cell = level.as_ref().map(|l| s.tension(&l.positions));
        }
    }
    Ok(table)
}

/// One partial fill level of the table: its equilibrium and what it holds.
#[derive(Clone, Debug)]
pub struct FillLevel {
    /// The fill fraction f of the full volume it stands for.
    pub fraction: f64,
    /// The fill level h_f, m along the up direction.
    pub level_m: f64,
    /// The volume the equilibrium holds below h_f, m³.
    pub volume_m3: f64,
    /// The equilibrium positions at h_f, m.
    pub positions: Vec<Point3<f64>>,
    /// Its relative force residual (at most the level tolerance).
    pub residual_rel: f64,
}

/// The equilibria at the partial [`FILL_FRACTIONS`] (all but the full one, in
/// the same order), each found by the secant search of the module doc; `None`
/// at a level whose solve did not converge (logged as a warning).
///
/// Each level is solved by Newton from the level above; where Newton stalls —
/// low fills leave most of the fabric slack above the liquid — by implicit
/// viscous relaxation ([`Solver::relax`]) from the same warm start, which
/// converges to the same kind of equilibrium (the same residual bound), and so
/// are all lower levels, which are slacker still. A level neither reaches is
/// left out rather than filled with an unconverged state's tensions, and the
/// next level down starts again from the last equilibrium.
pub fn fill_levels(
    model: &Model,
    full: &[Point3<f64>],
    solver: &mut Solver,
    newton: &NewtonParams,
    params: &PlanParams,
) -> Result<Vec<Option<FillLevel>>, PlanBuildError> {
    let Load::Hydrostatic(hy) = model.load else {
        return Err(PlanBuildError::NotHydrostatic);
    };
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
    let mut levels = vec![None; FILL_FRACTIONS.len() - 1];
    let mut x = full.to_vec();
    let mut partial = model.clone();
    let mut slack = false;
    // The last level solved and its volume, and its bulge b, m³.
    let mut above = (hy.fill_level, v_full);
    let mut bulge = 0.0;
    for k in (0..FILL_FRACTIONS.len() - 1).rev() {
        let f = FILL_FRACTIONS[k];
        let percent = 100.0 * f;
        let target = f * v_full;
        let guessed_on = target - bulge;
        let mut level = level_for_volume(
            &x,
            &model.faces,
            &up,
            guessed_on,
            hy.fill_level,
            1e-9 * v_full,
        );
        let mut previous = above;
        let mut solved: Option<(Vec<Point3<f64>>, LevelVolume, f64)> = None;
        for attempt in 0..=params.max_level_corrections {
            partial.load = Load::Hydrostatic(Hydrostatic {
                fill_level: level,
                ..hy
            });
            let start: &[Point3<f64>] = match &solved {
                Some((y, _, _)) => y,
                None => &x,
            };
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
            let w = volume_below(&eq.positions, &model.faces, &up, level);
            if attempt == 0 {
                bulge = w - guessed_on;
            }
            solved = Some((eq.positions, (level, w), eq.residual_rel));
            if (w - target).abs() <= params.volume_tolerance * v_full
                || attempt == params.max_level_corrections
            {
                break;
            }
            let next = secant(previous, (level, w), target);
            if !next.is_finite() {
                break;
            }
            previous = (level, w);
            level = next.min(hy.fill_level);
        }
        if let Some((y, point, residual_rel)) = solved {
            levels[k] = Some(FillLevel {
                fraction: f,
                level_m: point.0,
                volume_m3: point.1,
                positions: y.clone(),
                residual_rel,
            });
            x = y;
            above = point;
        }
    }
    Ok(levels)
}

/// A partial fill level (m along up) and the volume its equilibrium holds below
/// it (m³).
type LevelVolume = (f64, f64);

/// The level at which the line through the (level, volume) points `a` and `b`
/// reaches `target` (m³): the secant step; not finite when the two volumes agree.
fn secant(a: LevelVolume, b: LevelVolume, target: f64) -> f64 {
    b.0 + (target - b.1) * (b.0 - a.0) / (b.1 - a.1)
}
