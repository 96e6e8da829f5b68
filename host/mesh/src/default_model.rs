//! The built-in model used when no file is given: a bean-shaped vase about 0.4 m
//! long, generated here (not read from anywhere).

use super::primitives::icosphere;
use super::TriMesh;
use nalgebra::Point3;

/// Length of the bean along its bent axis, m.
pub const BEAN_LENGTH: f64 = 0.4;

/// A smooth closed bean: an ellipsoid (semi-axes 0.2 × 0.11 × 0.1 m) pinched at its
/// waist and bent about the vertical axis, as one would cast from a single pour.
///
/// The map from the unit icosphere (subdivided 4 times, 2562 vertices) is smooth and
/// orientation-preserving, so the result is closed, genus 0 and outward. Its flat-ish
/// underside sits at z ≈ −0.1 m, centred near the origin.
pub fn bean() -> TriMesh {
    let mut m = icosphere(1.0, 4);
    let half = BEAN_LENGTH / 2.0;
    let bend = 0.45;
    for p in &mut m.positions {
        let (u, v, w) = (p.x, p.y, p.z);
        // Waist: the cross-section narrows by up to 18 % at the middle.
        let waist = 1.0 - 0.18 * (-(u * u) / 0.12).exp();
        let (y, z) = (0.11 * v * waist, 0.1 * w * waist);
        // Bend the long axis on a circle of radius half/bend about the vertical axis.
        let r = half / bend;
        let a = bend * u;
        let (ra, s) = (r - y, a.sin());
        *p = Point3::new(ra * s, r - ra * a.cos() - 0.25 * r * bend * bend, z);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Topology;

    #[test]
    fn bean_is_a_closed_outward_cast_sized_solid() {
        let m = bean();
        let t = Topology::new(&m).unwrap();
        assert!(t.is_closed());
        assert_eq!((t.components(), t.genus()), (1, 0));
        let (lo, hi) = m.bbox();
        let size = hi - lo;
        assert!((0.3..0.5).contains(&size.max()), "{size}");
        assert!(m.volume() > 0.0);
        assert!(m.min_angle().to_degrees() > 15.0);
    }
}
