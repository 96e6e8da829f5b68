//! Support placement on procedural shapes (paper §7): a slab on legs gets a
//! plate under the slab, an overhanging arm strings on its top, an hourglass a
//! cable around its neck; each support lowers the deviation by a stated factor.
//! Supports sit at their target lengths and the panels are the target cut flat
//! (re-optimization is the forward solve), so the factors are what placement
//! alone achieves.

use crate::support::shapes::{hourglass, hung_cast, only, post_with_arm, slab_on_legs, PLASTER};
use formwork::mesh::Topology;
use formwork::physics::solve::Equilibrium;
use formwork::physics::Model;
use formwork::supports::{
    place_supports, Cast, EquilibriumOnly, Kind, Reoptimize, SupportError, SupportOptions,
};
use nalgebra::{Point3, Vector3};

#[test]
fn test_shapes_are_closed_genus_zero_manifolds() {
    for (name, m) in [
        ("slab", slab_on_legs()),
        ("arm", post_with_arm()),
        ("hourglass", hourglass(0.55)),
    ] {
        let t = Topology::new(&m).unwrap();
        assert!(t.is_closed(), "{name}");
        assert_eq!(t.genus(), 0, "{name}");
        assert!(
            (300..1500).contains(&m.positions.len()),
            "{name}: keep tests fast"
        );
    }
}

#[test]
fn slab_on_legs_gets_one_plane_under_the_slab_and_sags_6x_less() {
    let cast = hung_cast(slab_on_legs(), 1e-9, PLASTER);
    let p = place_supports(&cast, &only(Kind::Plane), &mut EquilibriumOnly::default()).unwrap();
    let f = p.figures(&cast);
    eprintln!(
        "slab on legs: RMS deviation {:.2} → {:.2} mm, max {:.2} → {:.2} mm, plate load {:.1} N",
        f.rms_unsupported_m * 1e3,
        f.rms_supported_m * 1e3,
        f.max_unsupported_m * 1e3,
        f.max_supported_m * 1e3,
        f.planes.first().map_or(0.0, |q| q.load_full_n)
    );
    assert!(p.supported.equilibrium.converged && p.unsupported.equilibrium.converged);
    assert_eq!(f.planes.len(), 1, "{:?}", p.attempts);
    let plane = &f.planes[0];
    assert!(
        (plane.normal[2] - 1.0).abs() < 1e-9,
        "holds the fabric from below"
    );
    let bottom = 3.0 * 0.5 / 6.0;
    assert!(
        (plane.origin_m[2] - bottom).abs() < 1e-9,
        "at the slab's underside"
    );
    assert!(plane
        .contact
        .iter()
        .all(|&v| (cast.target.positions[v].z - bottom).abs() < 1e-9));
    assert!(plane.load_full_n > 0.0);
    assert!(f.rms_supported_m < f.rms_unsupported_m / 6.0);
    assert!(f.max_supported_m < f.max_unsupported_m / 6.0);
}

#[test]
fn overhanging_arm_gets_taut_strings_on_its_top_and_sags_1_8x_less() {
    let cast = hung_cast(post_with_arm(), 1e-9, PLASTER);
    let p = place_supports(&cast, &only(Kind::String), &mut EquilibriumOnly::default()).unwrap();
    let f = p.figures(&cast);
    eprintln!(
        "post with arm: RMS deviation {:.2} → {:.2} mm, max {:.2} → {:.2} mm, strings (length m, tension N) {:?}",
        f.rms_unsupported_m * 1e3,
        f.rms_supported_m * 1e3,
        f.max_unsupported_m * 1e3,
        f.max_supported_m * 1e3,
        f.strings.iter().map(|s| (s.unloaded_length_m, s.tension_full_n)).collect::<Vec<_>>()
    );
    assert!(p.supported.equilibrium.converged);
    assert!(!f.strings.is_empty() && f.strings.len() <= 4);
    let cell = 0.5 / 6.0;
    let first = cast.target.positions[p.attempts[0].at_vertex];
    assert!(
        first.x > 3.0 * cell && (first.z - 4.0 * cell).abs() < 1e-9,
        "first string at the tip of the arm's top, got {first}"
    );
    for s in &f.strings {
        let a = cast.target.positions[s.vertex];
        assert!(
            a.x > cell && (a.z - 4.0 * cell).abs() < 1e-9,
            "on the arm's top: {a}"
        );
        assert!(s.tension_full_n > 0.0, "slack strings are dropped");
        assert!((s.anchor_m[2] - 0.5).abs() < 1e-9, "anchored on the frame");
    }
    assert!(f.rms_supported_m < f.rms_unsupported_m / 1.35);
    assert!(f.max_supported_m < f.max_unsupported_m / 1.8);
}

#[test]
fn hourglass_gets_a_cable_around_its_neck_and_deviates_1_015x_less() {
    let cast = hung_cast(hourglass(0.55), 1e-9, PLASTER);
    let p = place_supports(&cast, &only(Kind::Cable), &mut EquilibriumOnly::default()).unwrap();
    let f = p.figures(&cast);
    eprintln!(
        "hourglass: RMS deviation {:.3} → {:.3} mm, cables (rest m, loaded m, tension N) {:?}",
        f.rms_unsupported_m * 1e3,
        f.rms_supported_m * 1e3,
        f.cables
            .iter()
            .map(|c| (c.rest_length_m, c.loaded_length_m, c.tension_full_n))
            .collect::<Vec<_>>()
    );
    assert!(p.supported.equilibrium.converged);
    assert_eq!(f.cables.len(), 1, "{:?}", p.attempts);
    let c = &f.cables[0];
    for &v in &c.vertices {
        let q = cast.target.positions[v];
        assert!((q.z + 0.08).abs() < 0.02, "on the neck (z = -0.08 m): {q}");
    }
    assert!(c.vertices.len() >= 16, "a ring around the neck");
    assert!(c.tension_full_n > 0.0 && c.loaded_length_m > c.rest_length_m);
    assert!(f.rms_supported_m < f.rms_unsupported_m / 1.015);
}

/// Runs [`EquilibriumOnly`], then reports the target drawn in horizontally
/// by the fraction `shrink` towards its vertical axis as the equilibrium, so
/// that every loop around it is shorter than on the target; counts its runs.
struct DrawnIn {
    shrink: f64,
    runs: usize,
}

impl Reoptimize for DrawnIn {
    fn moves_design(&self) -> bool {
        false
    }

    fn reoptimize(
        &mut self,
        cast: &Cast,
        model: Model,
        previous: &[Point3<f64>],
    ) -> Result<(Model, Equilibrium), SupportError> {
        self.runs += 1;
        let (model, mut eq) = EquilibriumOnly::default().reoptimize(cast, model, previous)?;
        let t = &cast.target.positions;
        let c = t.iter().map(|p| p.coords).sum::<Vector3<f64>>() / t.len() as f64;
        eq.positions = t
            .iter()
            .map(|p| {
                let r = Vector3::new(p.x - c.x, p.y - c.y, 0.0);
                p - r * self.shrink
            })
            .collect();
        Ok((model, eq))
    }
}

/// Cables at their target lengths around a shape drawn in (every neck loop
/// shorter than on the target) are slack where their runs would start and
/// where the configuration without them ends: each is recorded as idle, not
/// kept, and not run.
#[test]
fn a_cable_slack_where_its_run_starts_and_ends_is_not_run() {
    let cast = hung_cast(hourglass(0.55), 1e-9, PLASTER);
    let mut reopt = DrawnIn {
        shrink: 0.01,
        runs: 0,
    };
    let opts = SupportOptions {
        cable_min_stretch: 0.0,
        ..only(Kind::Cable)
    };
    let p = place_supports(&cast, &opts, &mut reopt).unwrap();
    eprintln!("{:?}", p.attempts);
    assert!(!p.attempts.is_empty());
    assert!(p.attempts.iter().all(|a| a.idle && !a.kept));
    assert_eq!(reopt.runs, 1, "only the unsupported configuration ran");
    assert!(p.supported.model.cables.is_empty());
}
