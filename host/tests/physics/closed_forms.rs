//! Equilibria against closed forms: the pressurized StVK sphere and the
//! hydrostatic reactions (fluid weight, symmetry, translation invariance).

use crate::support::physics::cup;
use formwork::mesh::primitives::icosphere;
use formwork::physics::rest::rest_from_surface;
use formwork::physics::{Hydrostatic, Load, Material, Model, Pressure};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Point3, Vector3};

/// Radius ratio λ = r/R of an isotropic StVK spherical membrane under pressure p.
///
/// With equibiaxial Green strain e = ½(λ²−1), W = 4πR²h·E e²/(1−ν) and
/// Π = W − p·4πr³/3; dΠ/dr = 0 gives p = hE(λ²−1)/((1−ν)Rλ), i.e.
/// λ² − kλ − 1 = 0 with k = pR(1−ν)/(hE).
fn stvk_sphere_stretch(p: f64, r: f64, e: f64, nu: f64, h: f64) -> f64 {
    let k = p * r * (1.0 - nu) / (h * e);
    0.5 * (k + (k * k + 4.0).sqrt())
}

fn mean_radius(x: &[Point3<f64>]) -> f64 {
    let c: Vector3<f64> = x.iter().map(|p| p.coords).sum::<Vector3<f64>>() / x.len() as f64;
    x.iter().map(|p| (p.coords - c).norm()).sum::<f64>() / x.len() as f64
}

#[test]
fn pressurized_isotropic_sphere_matches_the_stvk_closed_form() {
    let (r, e, nu, h) = (0.1, 1e6, 0.3, 1e-3);
    let mesh = icosphere(r, 3);
    let (p0, f) = (mesh.positions, mesh.faces);
    let rest = rest_from_surface(&p0, &f, &Vector3::x());
    let mat = Material::isotropic("iso", e, nu, h).unwrap();
    let mut model = Model::new_floating(&p0, f, rest, &mat).unwrap();
    let mut solver = Solver::new(&model).unwrap();
    let mut x = p0.clone();
    let r0 = mean_radius(&p0);
    for target in [1.05, 1.2, 1.5] {
        let p = h * e * (target * target - 1.0) / ((1.0 - nu) * r * target);
        model
            .set_load(Load::Pressure(Pressure { pressure_pa: p }))
            .unwrap();
        let eq = solver.solve(&model, &x, &NewtonParams::default()).unwrap();
        assert!(eq.converged, "p = {p}: residual {}", eq.residual_rel);
        assert!(eq.residual_rel <= 1e-8);
        let lam = mean_radius(&eq.positions) / r0;
        let expect = stvk_sphere_stretch(p, r, e, nu, h);
        let err = (lam - expect).abs() / (expect - 0.0);
        eprintln!("sphere p = {p:.1} Pa: λ = {lam:.5}, closed form {expect:.5}, rel err {err:.2e}, {} iterations", eq.stats.iterations);
        assert!(err < 5e-3, "λ = {lam}, closed form {expect}");
        x = eq.positions;
    }
}

/// Wet volume by the divergence theorem with F = (x·d − h₀)·d (div F = 1,
/// zero on the fill plane, so the open rim lying in it adds nothing):
/// V = Σ_t (d·a_t)/6 · Σᵢ (x̄ᵢ·d − h₀).
fn wet_volume(x: &[Point3<f64>], faces: &[[usize; 3]], up: &Vector3<f64>, h0: f64) -> f64 {
    faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| x[v].coords);
            up.dot(&(b - a).cross(&(c - a))) / 6.0
                * [a, b, c].iter().map(|p| p.dot(up) - h0).sum::<f64>()
        })
        .sum()
}

/// The cup, moved rigidly (rotation then translation), hung from its rim and
/// filled with plaster to the rim.
fn filled_cup(
    rot: nalgebra::Rotation3<f64>,
    shift: Vector3<f64>,
) -> (Model, Vec<Point3<f64>>, Hydrostatic) {
    let (p, f, rim) = cup(0.042, 0.21, 32, 16, 6);
    let p: Vec<Point3<f64>> = p.iter().map(|q| rot * q + shift).collect();
    let up = rot * Vector3::z();
    let rest = rest_from_surface(&p, &f, &(rot * Vector3::z()));
    let mut m = Model::new(&p, f, rest, &Material::cotton(), &rim).unwrap();
    let fill_level = p[rim[0]].coords.dot(&up);
    let hy = Hydrostatic {
        density: 1130.0,
        gravity: 9.81,
        up,
        fill_level,
    };
    m.set_load(Load::Hydrostatic(hy)).unwrap();
    (m, p, hy)
}

#[test]
fn hydrostatic_reaction_is_the_fluid_weight_and_has_no_horizontal_part() {
    let (m, p, hy) = filled_cup(nalgebra::Rotation3::identity(), Vector3::zeros());
    let eq = Solver::new(&m)
        .unwrap()
        .solve(&m, &p, &NewtonParams::default())
        .unwrap();
    assert!(
        eq.converged && eq.residual_rel <= 1e-8,
        "residual {}",
        eq.residual_rel
    );
    let v = wet_volume(&eq.positions, &m.faces, &hy.up, hy.fill_level);
    let weight = hy.fluid_weight(v);
    let r = eq.reaction();
    eprintln!("cup: V = {v:.6e} m³, ρgV = {weight:.6} N, reaction = {r:?}, {} iterations, {} factorizations", eq.stats.iterations, eq.stats.factorizations);
    assert!(
        (r.dot(&hy.up) - weight).abs() <= 1e-6 * weight,
        "vertical reaction {} vs ρgV {weight}",
        r.dot(&hy.up)
    );
    let horizontal = (r - hy.up * r.dot(&hy.up)).norm();
    assert!(
        horizontal <= 1e-8 * weight,
        "horizontal reaction {horizontal} N"
    );
}

#[test]
fn hydrostatic_equilibrium_does_not_depend_on_where_the_model_sits() {
    let (m0, p0, _) = filled_cup(nalgebra::Rotation3::identity(), Vector3::zeros());
    let rot = nalgebra::Rotation3::new(Vector3::new(0.3, -0.5, 0.2));
    let shift = Vector3::new(12.0, -3.0, 4.5);
    let (m1, p1, _) = filled_cup(rot, shift);
    let e0 = Solver::new(&m0)
        .unwrap()
        .solve(&m0, &p0, &NewtonParams::default())
        .unwrap();
    let e1 = Solver::new(&m1)
        .unwrap()
        .solve(&m1, &p1, &NewtonParams::default())
        .unwrap();
    assert!(e0.converged && e0.residual_rel <= 1e-8 && e1.converged && e1.residual_rel <= 1e-8);
    let umax = e0
        .positions
        .iter()
        .zip(&p0)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    let diff = e0
        .positions
        .iter()
        .zip(&e1.positions)
        .map(|(a, b)| (rot * a + shift - b).norm())
        .fold(0.0, f64::max);
    eprintln!("moved cup: max displacement {umax:.3e} m, max difference {diff:.3e} m");
    assert!(
        diff <= 1e-6 * umax,
        "difference {diff} vs displacement {umax}"
    );
    assert!((e0.terms.total() - e1.terms.total()).abs() <= 1e-8 * e0.terms.membrane.abs());
}
