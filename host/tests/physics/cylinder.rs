//! The paper's calibration cylinder (§7): 8.4 cm diameter, 21 cm high, cotton,
//! hung from its rim and filled with plaster (1130 kg/m³) to the rim. Prints the
//! deformed height and width under both membrane laws (StVK and the tension
//! field) and checks their direction and magnitude order against membrane
//! estimates.

use crate::support::physics::cup;
use formwork::physics::rest::rest_from_surface_field;
use formwork::physics::{
    Hydrostatic, Load, Material, MembraneModel, Model, Regime, STANDARD_GRAVITY,
};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Point3, Vector3};

const R: f64 = 0.042;
const H: f64 = 0.21;
const RHO: f64 = 1130.0;
/// Segments around, wall rings, bottom-disk rings of the cup mesh.
const NA: usize = 48;
const NH: usize = 24;
const NR: usize = 8;

struct Shape {
    height: f64,
    wall_height: f64,
    width: f64,
    iterations: usize,
    /// Fraction of the rest area that is not taut at equilibrium.
    wrinkled: f64,
    /// Whether the wall above a fifth of its height is taut everywhere.
    upper_wall_taut: bool,
    /// Mean radius of the seam between wall and bottom, m.
    seam_radius: f64,
    /// Mean arc length of the wall's meridians, m.
    meridian: f64,
}

/// Solves the filled cylinder with the wall's warp along `wall_warp`
/// (circumferential when `hoop`, else axial); the bottom disk's warp is x.
fn filled_cylinder(hoop: bool, law: MembraneModel) -> Shape {
    let (x0, faces, rim) = cup(R, H, NA, NH, NR);
    let rest = rest_from_surface_field(&x0, &faces, |c| {
        let on_wall = c.z > 1e-9;
        if !on_wall {
            Vector3::x()
        } else if hoop {
            Vector3::new(-c.y, c.x, 0.0)
        } else {
            Vector3::z()
        }
    });
    let mut m = Model::new(&x0, faces, rest, &Material::cotton(), &rim).unwrap();
    m.set_membrane_model(law);
    let hy = Hydrostatic {
        density: RHO,
        gravity: STANDARD_GRAVITY,
        up: Vector3::z(),
        fill_level: H,
    };
    m.set_load(Load::Hydrostatic(hy)).unwrap();
    let eq = Solver::new(&m)
        .unwrap()
        .solve(&m, &x0, &NewtonParams::default())
        .unwrap();
    assert!(eq.converged, "residual {}", eq.residual_rel);
    assert!(eq.residual_rel <= 1e-8);
    let x: &[Point3<f64>] = &eq.positions;
    let lowest = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    // The seam ring (wall bottom) is the first ring at radius R in the rest mesh.
    let seam: Vec<usize> = (0..x0.len())
        .filter(|&v| x0[v].z == 0.0 && (x0[v].coords.xy().norm() - R).abs() < 1e-12)
        .collect();
    let seam_z = seam.iter().map(|&v| x[v].z).sum::<f64>() / seam.len() as f64;
    let seam_radius =
        seam.iter().map(|&v| x[v].coords.xy().norm()).sum::<f64>() / seam.len() as f64;
    // Wall meridians: vertex i of every wall ring, seam (ring NR − 1) to rim.
    let meridian: f64 = (0..NA)
        .map(|i| {
            (NR - 1..NR - 1 + NH)
                .map(|j| (x[(j + 1) * NA + i] - x[j * NA + i]).norm())
                .sum::<f64>()
        })
        .sum::<f64>()
        / NA as f64;
    let width = 2.0 * x.iter().map(|p| p.coords.xy().norm()).fold(0.0, f64::max);
    let area: Vec<f64> = m.membrane.iter().map(|e| e.volume).collect();
    let regimes = m.regimes(x);
    let loose: f64 = regimes
        .iter()
        .zip(&area)
        .filter(|(r, _)| **r != Regime::Taut)
        .map(|(_, a)| a)
        .sum();
    let upper_wall_taut = regimes
        .iter()
        .zip(&m.faces)
        .all(|(r, f)| *r == Regime::Taut || f.iter().any(|&v| x0[v].z <= 0.2 * H));
    Shape {
        wrinkled: loose / area.iter().sum::<f64>(),
        upper_wall_taut,
        seam_radius,
        meridian,
        height: H - lowest,
        wall_height: H - seam_z,
        width,
        iterations: eq.stats.iterations,
    }
}

/// Both membrane laws: the upper wall is taut in both, so hoop bulge and axial
/// stretch agree; the relaxed bottom disk has no hoop stiffness in compression,
/// so it wrinkles at its edge, pulls the seam in and sags deeper than StVK.
#[test]
fn calibration_cylinder_bulges_out_and_sags() {
    let c = Material::cotton();
    for hoop in [true, false] {
        let [stvk, relaxed] = [MembraneModel::StVK, MembraneModel::TensionField].map(|law| {
            let s = filled_cylinder(hoop, law);
            eprintln!(
                "calibration cylinder ({}, wall warp {}): height {:.2} mm (rest 210), wall {:.3} mm, meridian {:.3} mm, seam radius {:.3} mm, width {:.3} mm (rest 84), {} iterations, {:.1} % of the area not taut",
                law.name(),
                if hoop { "hoop" } else { "axial" },
                s.height * 1e3,
                s.wall_height * 1e3,
                s.meridian * 1e3,
                s.seam_radius * 1e3,
                s.width * 1e3,
                s.iterations,
                100.0 * s.wrinkled
            );
            s
        });
        // Hoop stress at the bottom of the wall is pR with p = ρgH; the hoop
        // modulus is Ex (warp) or Ey (weft).
        let e_hoop = if hoop { c.e_warp_pa } else { c.e_weft_pa };
        let hoop_strain = RHO * STANDARD_GRAVITY * H * R / (e_hoop * c.thickness_m);
        // The flat bottom has no bending stiffness: it sags into a shallow cap
        // of depth ~ R·(pR/(E h))^(1/3) (membrane plate scaling), millimetres here.
        let sag_scale = R * (RHO * STANDARD_GRAVITY * H * R / (c.e_weft_pa * c.thickness_m)).cbrt();
        for s in [&stvk, &relaxed] {
            assert!(s.upper_wall_taut, "the upper wall is in tension both ways");
            let dw = s.width - 2.0 * R;
            assert!(dw > 0.0, "the wall bulges out");
            assert!(
                dw > 0.2 * hoop_strain * 2.0 * R && dw < 3.0 * hoop_strain * 2.0 * R,
                "width change {dw} vs estimate {}",
                hoop_strain * 2.0 * R
            );
            let sag = s.height - s.wall_height;
            assert!(
                sag > 0.2 * sag_scale && sag < 3.0 * sag_scale,
                "bottom sag {sag} vs scale {sag_scale}"
            );
            // The wall hangs the fluid weight: axial tension ρgV/(2πR) stretches it.
            assert!(s.meridian > H, "the wall lengthens under the hung weight");
        }
        // With compression stiffness the seam stays near R and the wall stays straight.
        assert!(stvk.wall_height > H, "StVK: the straight wall lengthens");
        assert!(stvk.seam_radius > 0.98 * R);
        assert!(relaxed.seam_radius < stvk.seam_radius - 0.02 * R);
        assert!(relaxed.height - relaxed.wall_height > stvk.height - stvk.wall_height);
        assert!(relaxed.wrinkled > stvk.wrinkled);
    }
}
