//! Open-top vessels: the outer skin of a pot, vase or tray, open at its rim.
//!
//! A profile (ρ(s), z(s)), s ∈ [0, 1], runs from the centre of the base (ρ = 0) out
//! along the base and up the wall to the rim; the surface is
//! x(s, θ) = ρ(s)·w(θ)·(cos θ, sin θ) + z(s)·e_z, where the section w(θ) shapes the
//! plan view (w ≡ 1 round, lobed 1 + a·cos kθ, or the superellipse
//! (|cos θ|ⁿ + |sin θ|ⁿ)^(−1/n) for a rounded square). Rings of constant s are joined
//! by quads (s_j, θ_i), (s_j, θ_{i+1}), (s_{j+1}, θ_{i+1}), (s_{j+1}, θ_i), whose
//! normal ∂x/∂θ × ∂x/∂s points outward where the profile rises or runs outward, and
//! the base centre by a fan facing −z. The rim (last ring) is the one boundary loop:
//! the pour opening intake's `--open-top` takes.

use formwork::mesh::TriMesh;
use nalgebra::Point3;

/// The plan-view shape of a vessel's section.
#[derive(Clone, Copy, Debug)]
pub enum Section {
    /// Circular.
    Round,
    /// w = 1 + a·cos(kθ): k lobes of relative depth a.
    Lobed { k: usize, a: f64 },
    /// Superellipse of exponent n (large n: a rounded square).
    Square { n: f64 },
}

impl Section {
    fn scale(self, theta: f64) -> f64 {
        match self {
            Self::Round => 1.0,
            Self::Lobed { k, a } => 1.0 + a * (k as f64 * theta).cos(),
            Self::Square { n } => {
                (theta.cos().abs().powf(n) + theta.sin().abs().powf(n)).powf(-1.0 / n)
            }
        }
    }
}

/// The vessel of profile points `profile` ((ρ, z) in m, the first at ρ = 0 on the
/// base's centre, the last the rim) and section, with `segments` around.
pub fn vessel(profile: &[(f64, f64)], section: Section, segments: usize) -> TriMesh {
    let mut positions = vec![Point3::new(0.0, 0.0, profile[0].1)];
    for &(rho, z) in &profile[1..] {
        for i in 0..segments {
            let theta = std::f64::consts::TAU * i as f64 / segments as f64;
            let r = rho * section.scale(theta);
            positions.push(Point3::new(r * theta.cos(), r * theta.sin(), z));
        }
    }
    let ring = |j: usize, i: usize| 1 + (j - 1) * segments + i % segments;
    let mut faces = Vec::new();
    for i in 0..segments {
        faces.push([0, ring(1, i + 1), ring(1, i)]);
    }
    for j in 1..profile.len() - 1 {
        for i in 0..segments {
            let (a, b, c, d) = (
                ring(j, i),
                ring(j, i + 1),
                ring(j + 1, i + 1),
                ring(j + 1, i),
            );
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    TriMesh::new(positions, faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formwork::mesh::Topology;

    #[test]
    fn a_cup_is_a_disk_open_at_its_rim() {
        let mut profile = vec![(0.0, 0.0), (0.1, 0.0), (0.2, 0.0)];
        profile.extend((1..=10).map(|j| (0.2, 0.03 * j as f64)));
        let m = vessel(&profile, Section::Lobed { k: 5, a: 0.1 }, 48);
        let topo = Topology::new(&m).unwrap();
        assert_eq!(topo.boundary_loops().len(), 1);
        assert_eq!(topo.boundary_loops()[0].len(), 48);
        assert_eq!(topo.euler_characteristic(), 1);
        // Outward: the base faces down, the wall away from the axis.
        assert!(m.face_normal(0).z < -0.99);
        let f = m.faces.len() - 1;
        let c = m.corners(f);
        let mid = (c[0].coords + c[1].coords + c[2].coords) / 3.0;
        assert!(m.face_normal(f).dot(&mid.xy().push(0.0).normalize()) > 0.9);
    }
}
