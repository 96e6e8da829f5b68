//! The check of a walk-back candidate as `formwork plan` writes it: seams
//! equalized and the design solved again from the candidate's equilibrium
//! ([`super`] module doc).

use super::staged::staged_check;
use crate::model::Design;
use crate::optimize::evaluate::{EvalError, Point};
use crate::optimize::options::OptimizeOptions;
use crate::optimize::problem::Problem;
use crate::optimize::settle::SettleError;
use crate::optimize::written::{equalize_and_settle, WrittenError, WrittenSeams};
use crate::panels::equalize::EqualizeParams;
use crate::robustness::{Case, Robustness, RobustnessOptions};
use formwork_physics::solve::Solver;
use formwork_physics::{Hydrostatic, Load};

/// The verdict on an equalized candidate that does not settle within `cap`
/// Newton iterations of its equilibrium as optimized (residual `residual` left;
/// `fill` its nominal load): flagged like a perturbed solve that does not
/// settle — equalizing its seams sends the fabric to another branch.
fn unsettled(cap: usize, residual: f64, fill: &Hydrostatic) -> Robustness {
    Robustness {
        cases: vec![Case {
            load: "equalized".into(),
            description: "equalizing the seams".into(),
            density_kg_m3: fill.density,
            fill_level_m: fill.fill_level,
            converged: false,
            residual_rel: residual,
            newton_iterations: cap,
            linear_move_m: None,
            response: None,
            near_fold: true,
            iteration_cap: Some(cap),
            unsettled: true,
            error: None,
        }],
        near_fold: true,
    }
}

/// The check of `p` as `formwork plan` writes it: `design` with `p`'s
/// variables, its seams equalized, solved again from `p`'s equilibrium
/// ([`equalize_and_settle`], the plan's own step), and checked on a fresh
/// solver, as the written design's own check is. With the screening cap of
/// `robust` the solve of the equalized design gets the cap too: one that needs more counts as
/// flagged ([`unsettled`]), and one that settles within it is exactly plan's.
pub(super) fn written_check(
    design: &Design,
    problem: &Problem,
    p: &Point,
    equalize: &EqualizeParams,
    robust: &RobustnessOptions,
    options: &OptimizeOptions,
) -> Result<Robustness, String> {
    let t = std::time::Instant::now();
    let mut d = design.clone();
    problem.store(&p.params, &mut d, None);
    let written = equalize_and_settle(
        d,
        WrittenSeams::Equalized(equalize),
        p.params.up,
        &p.equilibrium.positions,
        options,
        robust.iteration_cap,
    );
    let s = match written {
        Ok(w) => w.settled,
        Err(e @ WrittenError::Equalize(_)) => return Err(e.to_string()),
        Err(WrittenError::Settle(SettleError::Solve(EvalError::NotConverged {
            residual, ..
        }))) => {
            if let (Some(n), Load::Hydrostatic(fill)) = (robust.iteration_cap, &p.model.load) {
                return Ok(unsettled(n, residual, fill));
            }
            return Err(format!(
                "the equalized design did not converge (relative residual {residual:e})"
            ));
        }
        Err(WrittenError::Settle(e)) => return Err(format!("the equalized design: {e}")),
    };
    tracing::debug!(
        newton_iterations = s.equilibrium.stats.iterations,
        moved_m = s.moved_m,
        seconds = t.elapsed().as_secs_f64(),
        "candidate equalized and settled"
    );
    let mut solver = Solver::new(&s.model).map_err(|e| e.to_string())?;
    staged_check(
        &s.model,
        &s.equilibrium,
        &mut solver,
        &options.newton,
        robust,
    )
    .map_err(|e| e.to_string())
}
