//! The statics of a target hung for the cast ([`formwork_physics::statics`]): held
//! and filled the way the forward model of a design holds and fills it, at a
//! given orientation or at the one the orientation sampling would start from.

use nalgebra::{Unit, Vector3};

use crate::sampling::{sample_orientations, MapBasin, SamplingParams};
use crate::stability::{suspension_set, StabilityError};
use crate::stability_map::{MapParams, StabilityMap};
use formwork_mesh::TriMesh;
use formwork_physics::statics::{
    hanging_load, solve_statics, Statics, StaticsError, StaticsFigures, StaticsParams,
};
use formwork_physics::STANDARD_GRAVITY;

/// The statics of `mesh` hung along `up` the way the forward model hangs it: the
/// frame holds the vertices within `epsilon_rel`·D of the top (D the bounding-box
/// diagonal), the fill level is the top of that band plus `fill_head_m` (m), and the
/// liquid has density `density` (kg/m³) under standard gravity.
pub fn hang_statics(
    mesh: &TriMesh,
    up: &Unit<Vector3<f64>>,
    epsilon_rel: f64,
    density: f64,
    fill_head_m: f64,
    params: &StaticsParams,
) -> Result<Statics, StaticsError> {
    if !(fill_head_m.is_finite() && fill_head_m >= 0.0) {
        return Err(StaticsError::Parameter {
            what: "fill head",
            value: fill_head_m,
            why: "must be finite and ≥ 0 (metres above the top of the held band)",
        });
    }
    if !(epsilon_rel.is_finite() && epsilon_rel > 0.0) {
        return Err(StaticsError::Parameter {
            what: "suspension band",
            value: epsilon_rel,
            why: "must be > 0 (a fraction of the diagonal)",
        });
    }
    let held = suspension_set(&mesh.positions, up, epsilon_rel * mesh.diag());
    let load = hanging_load(mesh, &held, up, density, STANDARD_GRAVITY, fill_head_m);
    solve_statics(mesh, &held, &load, fill_head_m, params)
}

/// The orientation `formwork orient` ranks first: the first start of the sampling
/// loop on the stability map of `mesh` (suspension band `epsilon_rel`·D).
pub fn first_start(mesh: &TriMesh, epsilon_rel: f64) -> Result<Unit<Vector3<f64>>, StabilityError> {
    let map = StabilityMap::compute(
        mesh,
        &MapParams {
            epsilon_rel,
            ..MapParams::default()
        },
    )?;
    Ok(first_start_on(&map))
}

/// The first start of the sampling loop on `map` (+z when the loop finds none).
pub fn first_start_on(map: &StabilityMap) -> Unit<Vector3<f64>> {
    let candidates = sample_orientations(map, &MapBasin::new(map), &SamplingParams::default());
    let direction = candidates
        .first()
        .map(|c| map.samples()[c.start_index].direction)
        .unwrap_or_else(Vector3::z);
    Unit::new_normalize(direction)
}

/// The fill head chosen from the statics: the heads tried, in order, and the one
/// taken.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HeadChoice {
    /// The head taken, m.
    pub fill_head_m: f64,
    /// The unbalanced area fraction the choice aims below.
    pub threshold: f64,
    /// Whether some head within the bound brought the fraction below it.
    pub reached: bool,
    /// The statics figures at every head tried, from no head up.
    pub tried: Vec<StaticsFigures>,
}

/// The smallest of the heads `max_head_m`·k/`steps` (k = 0…`steps`) whose statics
/// leaves less than `threshold` of the surface unbalanced; when none does, the
/// head with the least unbalanced area (the smaller on a tie). `mesh` hangs along
/// `up` with band `epsilon_rel`·D and liquid of `density` (kg/m³).
///
/// The heads are independent conic programs, each solved on one thread, so all
/// of them are solved at once on the rayon pool and the rule is applied to the
/// figures in order: the choice is the one a solve-and-stop loop from no head
/// up would make.
#[allow(clippy::too_many_arguments)]
pub fn choose_fill_head(
    mesh: &TriMesh,
    up: &Unit<Vector3<f64>>,
    epsilon_rel: f64,
    density: f64,
    max_head_m: f64,
    steps: usize,
    threshold: f64,
    params: &StaticsParams,
) -> Result<HeadChoice, StaticsError> {
    use rayon::prelude::*;
    let steps = steps.max(1);
    let tried = (0..=steps)
        .into_par_iter()
        .map(|k| {
            let head = max_head_m * k as f64 / steps as f64;
            let fig = hang_statics(mesh, up, epsilon_rel, density, head, params)?.figures(params);
            tracing::info!(head, area = fig.unbalanced_area_fraction, "fill head tried");
            Ok(fig)
        })
        .collect::<Result<Vec<StaticsFigures>, StaticsError>>()?;
    if let Some(f) = tried
        .iter()
        .find(|f| f.unbalanced_area_fraction < threshold)
    {
        return Ok(HeadChoice {
            fill_head_m: f.fill_head_m,
            threshold,
            reached: true,
            tried,
        });
    }
    let best = tried
        .iter()
        .min_by(|a, b| {
            (a.unbalanced_area_fraction
                .total_cmp(&b.unbalanced_area_fraction))
            .then(a.fill_head_m.total_cmp(&b.fill_head_m))
        })
        .map_or(0.0, |f| f.fill_head_m);
    Ok(HeadChoice {
        fill_head_m: best,
        threshold,
        reached: false,
        tried,
    })
}
