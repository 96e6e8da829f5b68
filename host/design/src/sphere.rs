//! Directions on the unit sphere: the Fibonacci sampling of the orientation space,
//! spherical angles, tangent frames, the logarithmic map, and the normal
//! distribution fitted through it to a set of orientations ([`SphericalNormal`]).
//!
//! Orientations are unit vectors `d` in the model frame (`d` = up during the cast).
//! Angles are radians: the polar angle θ ∈ [0, π] is measured from +z, the azimuth
//! φ ∈ (−π, π] from +x towards +y, so d = (sin θ cos φ, sin θ sin φ, cos θ).

use nalgebra::{Matrix2, Unit, Vector2, Vector3};
use std::f64::consts::PI;

/// `n` nearly uniform directions on the unit sphere (the spherical Fibonacci lattice).
///
/// Sample i has z_i = 1 − (2i + 1)/n and azimuth i·π(3 − √5) (the golden angle), so the
/// samples are sorted by decreasing z and each covers the same area 4π/n sr. The sorting
/// is what [`FibonacciSphere::near`] exploits.
///
/// [`FibonacciSphere::snapped`] moves the sample nearest to a given direction onto
/// it, so that direction is sampled exactly; the lattice keeps its index order and
/// records the largest angle a sample moved, which [`FibonacciSphere::near`] adds to
/// its index window.
#[derive(Clone, Debug)]
pub struct FibonacciSphere {
    directions: Vec<Vector3<f64>>,
    /// Largest angle a sample was moved from its lattice place, rad.
    slack: f64,
}

impl FibonacciSphere {
    /// The lattice with `n` samples (`n` ≥ 1).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let golden = PI * (3.0 - 5f64.sqrt());
        let directions = (0..n)
            .map(|i| {
                let z = 1.0 - (2 * i + 1) as f64 / n as f64;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = golden * i as f64;
                Vector3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect();
        Self {
            directions,
            slack: 0.0,
        }
    }

    /// The lattice with `n` samples whose sample nearest to the unit vector `d` is
    /// moved onto `d` (by at most about half the spacing); with the index of that
    /// sample.
    pub fn snapped(n: usize, d: &Unit<Vector3<f64>>) -> (Self, usize) {
        let mut sphere = Self::new(n);
        let i = sphere.nearest(d);
        sphere.slack = sphere.directions[i].dot(d).clamp(-1.0, 1.0).acos();
        sphere.directions[i] = d.into_inner();
        (sphere, i)
    }

    /// The sample directions (unit vectors), in lattice order (decreasing lattice z).
    pub fn directions(&self) -> &[Vector3<f64>] {
        &self.directions
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// Whether the lattice is empty (never, by construction).
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// Mean angular spacing between neighbouring samples, rad: √(4π/n).
    pub fn spacing(&self) -> f64 {
        (4.0 * PI / self.len() as f64).sqrt()
    }

    /// Indices of the samples within angle `radius` (rad) of the unit vector `d`,
    /// in increasing order.
    ///
    /// An angle ≤ r implies |z_j − d_z| ≤ 2 sin(r/2) ≤ r, so only the index window
    /// whose lattice z lies in [d_z − r − σ, d_z + r + σ] is scanned, σ the largest
    /// angle a sample was moved from its lattice place (0 unless snapped).
    pub fn near(&self, d: &Vector3<f64>, radius: f64) -> Vec<usize> {
        let n = self.len() as f64;
        let cos_r = radius.cos();
        let window = radius + self.slack;
        let index_of_z = |z: f64| ((1.0 - z) * n - 1.0) / 2.0;
        let lo = index_of_z((d.z + window).min(1.0)).floor().max(0.0) as usize;
        let hi =
            (index_of_z((d.z - window).max(-1.0)).ceil().max(0.0) as usize).min(self.len() - 1);
        (lo..=hi)
            .filter(|&j| self.directions[j].dot(d) >= cos_r)
            .collect()
    }

    /// Index of the sample closest to the unit vector `d`.
    pub fn nearest(&self, d: &Vector3<f64>) -> usize {
        let mut radius = 2.0 * self.spacing();
        loop {
            let best = self.near(d, radius).into_iter().max_by(|&a, &b| {
                self.directions[a]
                    .dot(d)
                    .total_cmp(&self.directions[b].dot(d))
                    .then(b.cmp(&a))
            });
            if let Some(i) = best {
                return i;
            }
            radius *= 2.0;
        }
    }
}

/// Spherical angles (θ polar from +z, φ azimuth from +x), rad, of a unit vector.
pub fn to_angles(d: &Vector3<f64>) -> (f64, f64) {
    (d.z.clamp(-1.0, 1.0).acos(), d.y.atan2(d.x))
}

/// The unit vector with polar angle θ and azimuth φ (rad).
pub fn from_angles(theta: f64, phi: f64) -> Vector3<f64> {
    Vector3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// A right-handed orthonormal basis (e₁, e₂) of the plane ⟂ `d`, with e₁ × e₂ = d.
///
/// e₁ is the projection of the world axis least aligned with d, so the frame is a
/// smooth function of d away from the switching cones (it only has to be
/// deterministic, not continuous).
pub fn tangent_frame(d: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let a = d.into_inner();
    let axis = if a.x.abs() <= a.y.abs() && a.x.abs() <= a.z.abs() {
        Vector3::x()
    } else if a.y.abs() <= a.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let e1 = (axis - a * a.dot(&axis)).normalize();
    let e2 = a.cross(&e1);
    (e1, e2)
}

/// The logarithmic map of the sphere at `m`: the tangent vector (in the frame
/// [`tangent_frame`]`(m)`) whose length is the angle from m to `d` and whose direction
/// points along the great circle towards d. Undefined (returns zero) at the antipode.
pub fn log_map(
    m: &Unit<Vector3<f64>>,
    frame: &(Vector3<f64>, Vector3<f64>),
    d: &Vector3<f64>,
) -> Vector2<f64> {
    let c = m.dot(d).clamp(-1.0, 1.0);
    let t = Vector2::new(frame.0.dot(d), frame.1.dot(d));
    let s = t.norm();
    if s <= f64::EPSILON {
        return Vector2::zeros();
    }
    t * (s.atan2(c) / s)
}

/// A normal distribution on the sphere, in the tangent plane at its mean direction.
#[derive(Clone, Debug, PartialEq)]
pub struct SphericalNormal {
    mean: Unit<Vector3<f64>>,
    frame: (Vector3<f64>, Vector3<f64>),
    precision: Matrix2<f64>,
}

impl SphericalNormal {
    /// Fits `points` (unit vectors, at least one, not summing to zero) with the
    /// covariance floor σ_min (rad); `None` when the points have no mean direction.
    pub fn fit(points: &[Vector3<f64>], sigma_min: f64) -> Option<Self> {
        let mean = Unit::try_new(points.iter().sum::<Vector3<f64>>(), 1e-12)?;
        let frame = tangent_frame(&mean);
        let logs: Vec<_> = points.iter().map(|p| log_map(&mean, &frame, p)).collect();
        let centre = logs.iter().sum::<nalgebra::Vector2<f64>>() / logs.len() as f64;
        let mut cov = Matrix2::identity() * sigma_min * sigma_min;
        for v in &logs {
            let r = v - centre;
            cov += r * r.transpose() / logs.len() as f64;
        }
        Some(Self {
            mean,
            frame,
            precision: cov.try_inverse()?,
        })
    }

    /// An isotropic normal of standard deviation σ (rad) about `mean`.
    pub fn isotropic(mean: &Vector3<f64>, sigma: f64) -> Self {
        let mean = Unit::new_normalize(*mean);
        Self {
            frame: tangent_frame(&mean),
            mean,
            precision: Matrix2::identity() / (sigma * sigma),
        }
    }

    /// exp(−½ vᵀ Σ⁻¹ v) at the unit vector `d`, in [0, 1] (1 at the mean).
    pub fn weight(&self, d: &Vector3<f64>) -> f64 {
        let v = log_map(&self.mean, &self.frame, d);
        (-0.5 * (v.transpose() * self.precision * v)[(0, 0)]).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fibonacci_samples_are_unit_and_balanced() {
        let s = FibonacciSphere::new(1000);
        let mean: Vector3<f64> = s.directions().iter().sum::<Vector3<f64>>() / 1000.0;
        assert!(mean.norm() < 1e-3, "lattice is not balanced: mean {mean}");
        for d in s.directions() {
            assert!((d.norm() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn near_agrees_with_brute_force() {
        let axis = Unit::new_normalize(Vector3::new(0.31, -0.2, 0.93));
        let (snapped, i) = FibonacciSphere::snapped(2000, &axis);
        assert_eq!(snapped.directions()[i], axis.into_inner());
        assert!(snapped.slack > 0.0 && snapped.slack < snapped.spacing());
        for (s, probe, r) in [
            (
                FibonacciSphere::new(2000),
                Vector3::new(0.3, -0.2, 0.93).normalize(),
                0.2,
            ),
            (FibonacciSphere::new(2000), Vector3::z(), 0.2),
            (FibonacciSphere::new(2000), -Vector3::z(), 0.2),
            (FibonacciSphere::new(2000), Vector3::x(), 0.2),
            (snapped.clone(), axis.into_inner(), 1e-9),
            (
                snapped.clone(),
                Vector3::new(0.33, -0.2, 0.93).normalize(),
                0.03,
            ),
            (snapped, Vector3::new(0.3, -0.2, 0.93).normalize(), 0.2),
        ] {
            let r: f64 = r;
            let brute: Vec<usize> = (0..s.len())
                .filter(|&j| s.directions()[j].dot(&probe) >= r.cos())
                .collect();
            assert_eq!(s.near(&probe, r), brute);
            let nearest = (0..s.len())
                .max_by(|&a, &b| {
                    s.directions()[a]
                        .dot(&probe)
                        .total_cmp(&s.directions()[b].dot(&probe))
                })
                .unwrap();
            assert_eq!(s.nearest(&probe), nearest);
        }
    }

    #[test]
    fn angles_round_trip() {
        for d in FibonacciSphere::new(50).directions() {
            let (t, p) = to_angles(d);
            assert!((from_angles(t, p) - d).norm() < 1e-12);
        }
    }

    #[test]
    fn log_map_length_is_the_angle() {
        let m = Unit::new_normalize(Vector3::new(0.1, 0.7, -0.2));
        let f = tangent_frame(&m);
        assert!((f.0.cross(&f.1) - m.into_inner()).norm() < 1e-12);
        let d = Vector3::new(-0.4, 0.2, 0.9).normalize();
        let v = log_map(&m, &f, &d);
        assert!((v.norm() - m.dot(&d).acos()).abs() < 1e-12);
        assert!(log_map(&m, &f, &m).norm() < 1e-15);
    }
}
