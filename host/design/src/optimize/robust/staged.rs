//! The robustness check of one candidate in stages ([`super`] module doc:
//! cost): a flagged candidate is rejected whatever the fill-level case says,
//! so that case runs only when neither density case is flagged.

use crate::robustness::{self, Robustness, RobustnessError, RobustnessOptions};
use formwork_physics::solve::{Equilibrium, NewtonParams, Solver};
use formwork_physics::Model;

/// [`robustness::check`] with the density cases first and the fill-level case
/// only when neither of them is flagged (module doc).
pub fn staged_check(
    model: &Model,
    eq: &Equilibrium,
    solver: &mut Solver,
    newton: &NewtonParams,
    options: &RobustnessOptions,
) -> Result<Robustness, RobustnessError> {
    if options.density_rel == 0.0 || options.level_rel == 0.0 {
        return robustness::check(model, eq, solver, newton, options);
    }
    let density = RobustnessOptions {
        level_rel: 0.0,
        ..*options
    };
    let mut r = robustness::check(model, eq, solver, newton, &density)?;
    if r.near_fold {
        return Ok(r);
    }
    let level = RobustnessOptions {
        density_rel: 0.0,
        ..*options
    };
    let l = robustness::check(model, eq, solver, newton, &level)?;
    r.near_fold = l.near_fold;
    r.cases.extend(l.cases);
    Ok(r)
}
