//! The stability map Φ(d) on the Fibonacci sphere, normalized to Φ̂ ∈ [0, 1], with
//! the compactness filter and its peaks (paper §6.2).
//!
//! Normalization: Φ̂ = max(Φ, 0) / Φ_max, Φ_max the largest Φ among the orientations
//! that pass the compactness filter, so unstable orientations (Φ < 0: the centre of
//! mass hangs outside the suspension polygon) are 0 and can never start a search.
//! When no orientation is stable (Φ_max ≤ 0) the map is min–max normalized instead,
//! so the least unstable orientations still rank first, and [`StabilityMap::stable`]
//! says so. Filtered orientations (compactness above the limit: a suspension region
//! that is long, thin or branched needs a complicated frame) get Φ̂ = 0; the filter
//! acts before normalization so the peak of a rejected region does not flatten the
//! rest of the map.
//!
//! **Open-top targets** ([`crate::opening`]) are cast through their opening, so
//! only orientations that hold the whole opening in the suspension band are
//! kept: every other one is *off top* and gets Φ̂ = 0 (and normalization runs over
//! the kept ones). The admissible orientations form a cap around the opening's
//! axis that can be narrower than the lattice spacing (a rim of radius R tilted
//! by θ drops 2R sin θ), so the lattice is snapped to sample the axis exactly.
//! The compactness filter does not apply to them: their frame is the opening's
//! ring whatever the band's shape. No kept orientation is an error
//! ([`StabilityError::OpeningOffTop`]).

use super::opening::Opening;
use super::sphere::FibonacciSphere;
use super::stability::{Stability, StabilityError, StabilityModel};
use formwork_mesh::TriMesh;
use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

/// Parameters of the stability map (all dimensionless or radians).
#[derive(Clone, Debug, PartialEq)]
pub struct MapParams {
    /// Number of Fibonacci-sphere samples. Default 10 000 (the paper's), ≈ 2° apart.
    pub samples: usize,
    /// Suspension band ε as a fraction of the bounding-box diagonal. Default 0.02.
    pub epsilon_rel: f64,
    /// Largest accepted compactness L²/(4πA) of the suspended region (a disk is 1, a
    /// 2:1 rectangle 1.43, a 7:1 strip 2.9). Default 3.
    pub max_compactness: f64,
    /// Angular radius within which a peak must be the largest value, rad. Default 10°.
    pub peak_radius: f64,
}

impl Default for MapParams {
    fn default() -> Self {
        Self {
            samples: 10_000,
            epsilon_rel: 0.02,
            max_compactness: 3.0,
            peak_radius: 10f64.to_radians(),
        }
    }
}

/// One sampled orientation of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapSample {
    /// The orientation d (unit vector, model frame).
    pub direction: Vector3<f64>,
    /// Φ(d) and what it was computed from.
    pub stability: Stability,
    /// Whether the compactness filter rejected this orientation.
    pub filtered: bool,
    /// Whether the orientation leaves part of an open-top target's opening below
    /// the suspension band (always false on a closed target).
    pub off_top: bool,
    /// Normalized stability Φ̂ ∈ [0, 1].
    pub phi_hat: f64,
}

/// Φ and Φ̂ over the Fibonacci sphere.
#[derive(Clone, Debug)]
pub struct StabilityMap {
    sphere: FibonacciSphere,
    samples: Vec<MapSample>,
    neighbours: Vec<Vec<usize>>,
    params: MapParams,
    stable: bool,
    epsilon: f64,
    opening: Option<Opening>,
}

impl StabilityMap {
    /// Evaluates Φ on `params.samples` orientations in parallel (rayon) and normalizes.
    pub fn compute(mesh: &TriMesh, params: &MapParams) -> Result<Self, StabilityError> {
        if params.samples < 12 {
            return Err(StabilityError::Parameter {
                name: "samples",
                value: params.samples as f64,
                range: "≥ 12",
            });
        }
        if params.max_compactness.is_nan() || params.max_compactness < 1.0 {
            return Err(StabilityError::Parameter {
                name: "max_compactness",
                value: params.max_compactness,
                range: "≥ 1 (a disk)",
            });
        }
        let model = StabilityModel::new(mesh, params.epsilon_rel)?;
        let sphere = match model.opening() {
            Some(o) => FibonacciSphere::snapped(params.samples, &o.axis).0,
            None => FibonacciSphere::new(params.samples),
        };
        let stabilities: Vec<Stability> = sphere
            .directions()
            .par_iter()
            .map(|d| model.evaluate(&Unit::new_unchecked(*d)))
            .collect();
        // The ring of immediate neighbours (≈ 6–10 samples) for peak and basin searches.
        let ring = 1.8 * sphere.spacing();
        let neighbours: Vec<Vec<usize>> = (0..sphere.len())
            .into_par_iter()
            .map(|i| {
                let d = sphere.directions()[i];
                sphere
                    .near(&d, ring)
                    .into_iter()
                    .filter(|&j| j != i)
                    .collect()
            })
            .collect();
        let epsilon = model.epsilon();
        let off_top: Vec<bool> = stabilities
            .iter()
            .map(|s| s.opening_drop.is_some_and(|drop| drop > epsilon))
            .collect();
        let filtered: Vec<bool> = stabilities
            .iter()
            .map(|s| s.opening_drop.is_none() && s.compactness > params.max_compactness)
            .collect();
        if let Some(o) = model.opening() {
            if off_top.iter().all(|&off| off) {
                let axis = model.evaluate(&o.axis);
                return Err(StabilityError::OpeningOffTop {
                    axis: o.axis.into_inner().into(),
                    drop_m: axis.opening_drop.unwrap_or(f64::INFINITY),
                    epsilon_m: epsilon,
                });
            }
        }
        let kept = || {
            stabilities
                .iter()
                .zip(filtered.iter().zip(&off_top))
                .filter(|(_, (f, o))| !**f && !**o)
                .map(|(s, _)| s.phi)
        };
        let max = kept().fold(f64::NEG_INFINITY, f64::max);
        let min = kept().fold(f64::INFINITY, f64::min);
        let stable = max > 0.0;
        let normalize = |phi: f64| {
            if stable {
                phi.max(0.0) / max
            } else if max > min {
                (phi - min) / (max - min)
            } else {
                1.0
            }
        };
        let samples = sphere
            .directions()
            .iter()
            .zip(stabilities)
            .zip(filtered.into_iter().zip(off_top))
            .map(|((d, stability), (filtered, off_top))| MapSample {
                direction: *d,
                phi_hat: if filtered || off_top {
                    0.0
                } else {
                    normalize(stability.phi)
                },
                stability,
                filtered,
                off_top,
            })
            .collect();
        Ok(Self {
            sphere,
            samples,
            neighbours,
            params: params.clone(),
            stable,
            epsilon,
            opening: model.opening().cloned(),
        })
    }

    /// The sample lattice.
    pub fn sphere(&self) -> &FibonacciSphere {
        &self.sphere
    }

    /// The samples, in lattice order.
    pub fn samples(&self) -> &[MapSample] {
        &self.samples
    }

    /// The sample nearest the orientation `d` (unit vector, model frame): Φ, Φ̂ and
    /// the compactness filter's decision there. A filtered sample has Φ̂ = 0 whatever
    /// its Φ, so a report of Φ̂ alone cannot tell a rejected suspension region from
    /// an unstable one; `filtered` and `stability.compactness` can.
    pub fn at(&self, d: &Vector3<f64>) -> &MapSample {
        &self.samples[self.sphere.nearest(d)]
    }

    /// Indices of the immediate neighbours of sample `i` (within 1.8 lattice spacings).
    pub fn neighbours(&self, i: usize) -> &[usize] {
        &self.neighbours[i]
    }

    /// The parameters the map was computed with.
    pub fn params(&self) -> &MapParams {
        &self.params
    }

    /// Whether some unfiltered orientation is stable (Φ > 0).
    pub fn stable(&self) -> bool {
        self.stable
    }

    /// The absolute suspension band ε used, m.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The target's pour opening when it is open-top (module doc).
    pub fn opening(&self) -> Option<&Opening> {
        self.opening.as_ref()
    }

    /// Φ̂ of every sample, in lattice order.
    pub fn phi_hat(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.phi_hat).collect()
    }

    /// Indices of the peaks of `values` (one value per sample), best first: samples
    /// with a positive value that no other sample within `peak_radius` exceeds (ties go
    /// to the lower index, so a plateau yields one peak).
    pub fn peaks_of(&self, values: &[f64]) -> Vec<usize> {
        let beats = |i: usize, j: usize| values[i] > values[j] || (values[i] == values[j] && i < j);
        let mut peaks: Vec<usize> = (0..values.len())
            .into_par_iter()
            .filter(|&i| {
                values[i] > 0.0
                    && self.neighbours[i].iter().all(|&j| beats(i, j))
                    && self
                        .sphere
                        .near(&self.sphere.directions()[i], self.params.peak_radius)
                        .into_iter()
                        .all(|j| j == i || beats(i, j))
            })
            .collect();
        peaks.sort_by(|&a, &b| values[b].total_cmp(&values[a]).then(a.cmp(&b)));
        peaks
    }

    /// The peaks of Φ̂, best first.
    pub fn peaks(&self) -> Vec<usize> {
        self.peaks_of(&self.phi_hat())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork_mesh::primitives;
    use std::f64::consts::PI;

    #[test]
    fn a_box_is_most_stable_hung_from_a_face() {
        // 10 000 samples are 2° apart: within the ≈ 2.8° tilt that keeps a whole face
        // within ε of the top, so every face normal is found.
        let mesh = primitives::cuboid(Vector3::new(0.5, 0.4, 0.3));
        let map = StabilityMap::compute(&mesh, &MapParams::default()).unwrap();
        assert!(map.stable());
        // The six face directions are the six best peaks, each with Φ ≈ 1.
        let peaks = map.peaks();
        assert!(peaks.len() >= 6);
        for &i in &peaks[..6] {
            let d = map.samples()[i].direction;
            assert!(d.abs().max() > 0.99, "peak {d} is not a face normal");
            assert!(map.samples()[i].stability.phi > 0.9);
        }
    }

    #[test]
    fn no_stable_orientation_is_reported_and_still_ranked() {
        // Only point or edge contacts pass a compactness limit of 1 on a box (every face
        // region is a rectangle, L²/4πA > 1), and those hang the box off-centre.
        let mesh = primitives::cuboid(Vector3::new(0.5, 0.4, 0.3));
        let params = MapParams {
            samples: 2000,
            max_compactness: 1.0,
            ..MapParams::default()
        };
        let map = StabilityMap::compute(&mesh, &params).unwrap();
        assert!(!map.stable());
        let hat = map.phi_hat();
        assert_eq!(hat.iter().copied().fold(0.0, f64::max), 1.0);
        let best = &map.samples()[map.peaks()[0]];
        assert!(!best.filtered && best.stability.suspended <= 2);
        // The least unstable contacts hold an edge or corner right above the centre of
        // mass (Φ = 0), the others hang it off-centre (Φ < 0).
        assert!(
            best.stability.phi <= 0.0 && best.stability.phi > -0.1,
            "Φ = {}",
            best.stability.phi
        );
        let worst = map
            .samples()
            .iter()
            .map(|s| s.stability.phi)
            .fold(0.0, f64::min);
        assert!(worst < -0.5);
    }

    #[test]
    fn a_filtered_orientation_keeps_its_phi_and_says_it_was_filtered() {
        // Hung from its top face the box is stable (Φ ≈ 1), but that face's region is
        // a 0.5 × 0.4 rectangle (compactness 1.8²/(4π·0.2) ≈ 1.29), so a limit of 1
        // removes it; a limit of 3 keeps it. 10 000 samples put one within the tilt
        // that keeps the whole face suspended (a_box_is_most_stable_hung_from_a_face).
        let mesh = primitives::cuboid(Vector3::new(0.5, 0.4, 0.3));
        let up = Vector3::z();
        let strict = StabilityMap::compute(
            &mesh,
            &MapParams {
                max_compactness: 1.0,
                ..MapParams::default()
            },
        )
        .unwrap();
        let s = strict.at(&up);
        assert!(s.direction.dot(&up) > 0.99);
        assert!(s.filtered, "compactness {}", s.stability.compactness);
        assert!((s.stability.compactness - 1.8f64.powi(2) / (4.0 * PI * 0.2)).abs() < 1e-9);
        assert_eq!(s.phi_hat, 0.0);
        assert!(s.stability.phi > 0.9, "Φ = {}", s.stability.phi);
        let loose = StabilityMap::compute(&mesh, &MapParams::default()).unwrap();
        let s = loose.at(&up);
        assert!(!s.filtered);
        assert!(s.phi_hat > 0.9, "Φ̂ = {}", s.phi_hat);
    }

    #[test]
    fn an_open_bowl_is_only_started_upright() {
        let bowl = crate::opening::bowl();
        let map = StabilityMap::compute(&bowl, &MapParams::default()).unwrap();
        let axis = map.opening().expect("the bowl is open").axis;
        let eps = map.epsilon();
        // The axis is sampled exactly and is the peak.
        let at = map.at(&axis);
        assert_eq!(at.direction, axis.into_inner());
        assert!(!at.off_top && at.phi_hat > 0.9, "{at:?}");
        assert_eq!(map.samples()[map.peaks()[0]].direction, axis.into_inner());
        let o = map.opening().unwrap();
        for s in map.samples() {
            let admits = o.admits(&bowl.positions, &s.direction, eps);
            assert_eq!(s.off_top, !admits, "{:?}", s.direction);
            if s.off_top {
                assert_eq!(s.phi_hat, 0.0);
            }
            assert!(!s.filtered);
        }
        // The bowl's rim (radius 1) tilted by θ drops sin θ: only a cap of about
        // ε = 2 % of the diagonal stays.
        let kept = map.samples().iter().filter(|s| !s.off_top).count();
        assert!((1..=10).contains(&kept), "{kept}");
    }

    #[test]
    fn an_open_tube_has_no_orientation_to_pour_from() {
        let tube = primitives::cylinder(0.5, 2.0, 16, 4, false);
        let e = StabilityMap::compute(&tube, &MapParams::default()).unwrap_err();
        assert!(
            matches!(e, StabilityError::OpeningOffTop { drop_m, epsilon_m, .. } if drop_m > 1.0 && epsilon_m < 0.1),
            "{e}"
        );
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let mesh = primitives::cuboid(Vector3::new(0.5, 0.4, 0.3));
        for params in [
            MapParams {
                samples: 5,
                ..MapParams::default()
            },
            MapParams {
                max_compactness: 0.5,
                ..MapParams::default()
            },
            MapParams {
                epsilon_rel: 1.5,
                ..MapParams::default()
            },
        ] {
            assert!(matches!(
                StabilityMap::compute(&mesh, &params),
                Err(StabilityError::Parameter { .. })
            ));
        }
    }
}
