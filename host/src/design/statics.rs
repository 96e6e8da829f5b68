//! The statics of a target hung for the cast ([`crate::physics::statics`]): held
//! and filled the way the forward model of a design holds and fills it, at a
//! given orientation or at the one the orientation sampling would start from.

use nalgebra::{Unit, Vector3};

use crate::design::sampling::{sample_orientations, MapBasin, SamplingParams};
use crate::design::stability::{suspension_set, StabilityError};
use crate::design::stability_map::{MapParams, StabilityMap};
use crate::mesh::TriMesh;
use crate::physics::statics::{hanging_load, solve_statics, Statics, StaticsError, StaticsParams};
use crate::physics::STANDARD_GRAVITY;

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
    let candidates = sample_orientations(&map, &MapBasin::new(&map), &SamplingParams::default());
    let direction = candidates
        .first()
        .map(|c| map.samples()[c.start_index].direction)
        .unwrap_or_else(Vector3::z);
    Ok(Unit::new_normalize(direction))
}
