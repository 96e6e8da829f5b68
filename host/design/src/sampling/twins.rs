//! Twins of the sampling loop (module doc of [`super`]): which start an
//! earlier one maps onto, and whether a distinct start nearly as stable is
//! left to take its place.

use nalgebra::Matrix3;

use super::{argmax, damp, LocalSearch, SamplingParams};
use crate::sphere::SphericalNormal;
use crate::stability_map::StabilityMap;

/// A start the loop did not run because the search called it a twin.
#[derive(Clone, Debug, PartialEq)]
pub struct Twin {
    /// Lattice index of the start.
    pub start_index: usize,
    /// [`super::Candidate::order`] of the run it is the image of.
    pub of: usize,
    /// Lattice index of that run's start.
    pub of_start_index: usize,
    /// The map of directions (orthogonal, dimensionless) from that run's
    /// start to this one.
    pub map: Matrix3<f64>,
}

/// The twin record of sample `i` if the search maps one of `origins` (order,
/// lattice index) onto it, the earliest first.
pub(super) fn twin_of<L: LocalSearch>(
    local: &L,
    map: &StabilityMap,
    origins: &[(usize, usize)],
    i: usize,
) -> Option<Twin> {
    let d = map.samples()[i].direction;
    origins.iter().find_map(|&(order, s)| {
        local.twin(&map.samples()[s].direction, &d).map(|map| Twin {
            start_index: i,
            of: order,
            of_start_index: s,
            map,
        })
    })
}

/// Twins set aside at most while looking for a distinct start: a surface of
/// revolution has a twin in every direction around its axis (36 peak radii of
/// 10°), and each costs a symmetry test against every origin.
const LOOKAHEAD: usize = 16;

/// Whether, with twin `i` set aside, the provisional prior still holds a start
/// that is not a twin and stands at least [`SamplingParams::twin_ratio`] times
/// as high as `i` (and at τ, and above zero): the twins met on the way are
/// set aside and damped around like chosen starts, [`LOOKAHEAD`] of them at
/// most.
pub(super) fn distinct_alternative<L: LocalSearch>(
    local: &L,
    map: &StabilityMap,
    origins: &[(usize, usize)],
    provisional: &[f64],
    i: usize,
    params: &SamplingParams,
) -> bool {
    let floor = params.tau.max(params.twin_ratio * provisional[i]);
    let mut rest = provisional.to_vec();
    let mut set_aside = i;
    for _ in 0..LOOKAHEAD {
        rest[set_aside] = 0.0;
        damp(
            &SphericalNormal::isotropic(
                &map.samples()[set_aside].direction,
                map.params().peak_radius,
            ),
            map,
            &mut rest,
        );
        let j = argmax(&rest);
        if rest[j] < floor || rest[j] <= 0.0 {
            return false;
        }
        if twin_of(local, map, origins, j).is_none() {
            return true;
        }
        set_aside = j;
    }
    false
}
