//! The paper's calibration cylinder (§7): 8.4 cm diameter, 21 cm high, cotton,
//! hung from its rim and filled with plaster (1130 kg/m³) to the rim. Prints the
//! deformed height and width and checks their direction and magnitude order
//! against membrane estimates.

mod physics_support;

use formwork::physics::rest::rest_from_surface_field;
use formwork::physics::{Hydrostatic, Load, Material, Model, STANDARD_GRAVITY};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Point3, Vector3};
use physics_support::cup;

const R: f64 = 0.042;
const H: f64 = 0.21;
const RHO: f64 = 1130.0;

struct Shape {
    height: f64,
    wall_height: f64,
    width: f64,
    iterations: usize,
}

/// Solves the filled cylinder with the wall's warp along `wall_warp`
/// (circumferential when `hoop`, else axial); the bottom disk's warp is x.
fn filled_cylinder(hoop: bool) -> Shape {
    let (x0, faces, rim) = cup(R, H, 48, 24, 8);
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
    let width = 2.0 * x.iter().map(|p| p.coords.xy().norm()).fold(0.0, f64::max);
    Shape {
        height: H - lowest,
        wall_height: H - seam_z,
        width,
        iterations: eq.stats.iterations,
    }
}

#[test]
fn calibration_cylinder_bulges_out_and_sags() {
    let c = Material::cotton();
    for hoop in [true, false] {
        let s = filled_cylinder(hoop);
        eprintln!(
            "calibration cylinder (wall warp {}): height {:.2} mm (rest 210), wall {:.3} mm, width {:.3} mm (rest 84), {} iterations",
            if hoop { "hoop" } else { "axial" },
            s.height * 1e3,
            s.wall_height * 1e3,
            s.width * 1e3,
            s.iterations
        );
        // Hoop stress at the bottom of the wall is pR with p = ρgH; the hoop
        // modulus is Ex (warp) or Ey (weft).
        let e_hoop = if hoop { c.e_warp_pa } else { c.e_weft_pa };
        let hoop_strain = RHO * STANDARD_GRAVITY * H * R / (e_hoop * c.thickness_m);
        let dw = s.width - 2.0 * R;
        assert!(dw > 0.0, "the wall bulges out");
        assert!(
            dw > 0.2 * hoop_strain * 2.0 * R && dw < 3.0 * hoop_strain * 2.0 * R,
            "width change {dw} vs estimate {}",
            hoop_strain * 2.0 * R
        );
        // The flat bottom has no bending stiffness: it sags into a shallow cap
        // of depth ~ R·(pR/(E h))^(1/3) (membrane plate scaling), millimetres here.
        let sag = s.height - s.wall_height;
        let sag_scale = R * (RHO * STANDARD_GRAVITY * H * R / (c.e_weft_pa * c.thickness_m)).cbrt();
        assert!(
            sag > 0.2 * sag_scale && sag < 3.0 * sag_scale,
            "bottom sag {sag} vs scale {sag_scale}"
        );
        // The wall hangs the fluid weight: axial tension ρgV/(2πR) stretches it.
        assert!(
            s.wall_height > H,
            "the wall lengthens under the hung weight"
        );
    }
}
