//! The tension-field density (strain space) and membrane element against
//! central finite differences in every regime (taut, wrinkled at several angles, slack) and near each regime
//! boundary, and against closed forms: StVK in biaxial tension, zero in full
//! compression, the uniaxial-stress energy of a strip whose lateral contraction
//! is free.

use crate::support::physics::{assert_matches_fd, central_differences9, Rng};
use formwork::physics::membrane::MembraneElement;
use formwork::physics::{Law, Material, MembraneModel, Regime};
use nalgebra::{Matrix2, Matrix3x2, Rotation3, Vector2, Vector3};

const TOL: f64 = 1e-6;
const SIZE: f64 = 0.05;

fn materials() -> [Material; 2] {
    [
        Material::cotton(),
        Material::isotropic("iso", 1e9, 0.3, 1e-3).unwrap(),
    ]
}

fn rest_triangle() -> [Vector2<f64>; 3] {
    [
        Vector2::new(0.0, 0.0),
        Vector2::new(SIZE, 0.01),
        Vector2::new(0.015, 0.9 * SIZE),
    ]
}

fn element(m: &Material, model: MembraneModel) -> MembraneElement {
    MembraneElement::new(
        0,
        rest_triangle(),
        Law::new(model, m.stiffness()),
        m.thickness_m,
    )
    .unwrap()
}

/// Deformed corners whose Green strain is the Voigt `eps` exactly: F = Q·[U; 0]
/// with U = √(I + 2E) and Q a random rotation, then a random translation.
fn with_strain(rng: &mut Rng, eps: &Vector3<f64>) -> [Vector3<f64>; 3] {
    let e = Matrix2::new(eps.x, 0.5 * eps.z, 0.5 * eps.z, eps.y);
    let eig = (Matrix2::identity() + e * 2.0).symmetric_eigen();
    assert!(eig.eigenvalues.min() > 0.0, "strain out of range");
    let u = eig.eigenvectors
        * Matrix2::from_diagonal(&eig.eigenvalues.map(f64::sqrt))
        * eig.eigenvectors.transpose();
    let f =
        Rotation3::new(rng.vec3(3.0)).matrix() * Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0) * u;
    let off = rng.vec3(1.0);
    rest_triangle().map(|r| f * r + off)
}

/// Voigt p(θ) = [cos²θ, sin²θ, cos θ sin θ] (uniaxial stress along θ) and the
/// Voigt strain n⊗n of the perpendicular n.
fn uniaxial(theta: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (s, c) = theta.sin_cos();
    (
        Vector3::new(c * c, s * s, c * s),
        Vector3::new(s * s, c * c, -2.0 * c * s),
    )
}

/// The elastic strain of a uniaxial stress `s` (Pa) along θ plus a wrinkling
/// strain `a` across it.
fn wrinkled_strain(law: &Law, theta: f64, s: f64, a: f64) -> Vector3<f64> {
    let (p, nn) = uniaxial(theta);
    law.k * p * s - nn * a
}

/// Strain of principal stresses (s1, s2) (Pa) along θ and θ + 90°.
fn stressed_strain(law: &Law, theta: f64, s1: f64, s2: f64) -> Vector3<f64> {
    let (p1, _) = uniaxial(theta);
    let (p2, _) = uniaxial(theta + std::f64::consts::FRAC_PI_2);
    law.k * (p1 * s1 + p2 * s2)
}

/// Strain of principal strains (e1, e2) along θ and θ + 90°.
fn principal_strain(theta: f64, e1: f64, e2: f64) -> Vector3<f64> {
    let (p, nn) = uniaxial(theta);
    Vector3::new(p.x, p.y, 2.0 * p.z) * e1 + nn * e2
}

fn check_derivatives(label: &str, e: &MembraneElement, x: [Vector3<f64>; 3]) {
    let (_, g, h) = e.energy_gradient_hessian(&x, false);
    let fd = central_differences9(
        x,
        1e-7 * SIZE,
        |y| e.energy(y),
        |y| e.energy_gradient_hessian(y, false).1,
    );
    assert_matches_fd(label, &fd, &g, &h, TOL);
    let ev = h.symmetric_eigenvalues();
    assert!(
        ev.min() > -1e-9 * ev.max(),
        "{label}: exact relaxed Hessian not PSD: {}",
        ev.min()
    );
    let (_, _, hp) = e.energy_gradient_hessian(&x, true);
    assert_eq!(h, hp, "{label}: the projected Hessian is the exact one");
}

#[test]
fn gradient_and_hessian_match_finite_differences_in_every_regime() {
    let mut rng = Rng::new(21);
    for m in materials() {
        let e = element(&m, MembraneModel::TensionField);
        let law = e.law;
        let s = 0.01 * m.e_warp_pa;
        let mut cases: Vec<(String, Vector3<f64>, &str)> = vec![
            (
                "taut".into(),
                stressed_strain(&law, 0.4, s, 0.5 * s),
                "taut",
            ),
            (
                "taut near the wrinkle boundary".into(),
                stressed_strain(&law, 1.1, s, 1e-3 * s),
                "taut",
            ),
            (
                "wrinkled near the taut boundary".into(),
                wrinkled_strain(&law, 2.0, s, 1e-4),
                "wrinkled",
            ),
            (
                "wrinkled near the slack boundary".into(),
                wrinkled_strain(&law, 0.7, 1e-3 * s, 0.02),
                "wrinkled",
            ),
            ("slack".into(), principal_strain(0.3, -0.01, -0.02), "slack"),
            (
                "slack near the wrinkle boundary".into(),
                principal_strain(2.4, -1e-4, -0.02),
                "slack",
            ),
        ];
        for theta in [0.0, 0.4, 0.9, 1.3, std::f64::consts::FRAC_PI_2, 2.2, 2.9] {
            cases.push((
                format!("wrinkled at {theta} rad"),
                wrinkled_strain(&law, theta, s, 0.03),
                "wrinkled",
            ));
        }
        for (label, eps, regime) in cases {
            let label = format!("{} {label}", m.name);
            let x = with_strain(&mut rng, &eps);
            let got = match e.regime(&x) {
                Regime::Taut => "taut",
                Regime::Wrinkled { .. } => "wrinkled",
                Regime::Slack => "slack",
            };
            assert_eq!(got, regime, "{label}");
            if regime == "slack" {
                let (w, g, h) = e.energy_gradient_hessian(&x, false);
                assert_eq!((w, g.norm(), h.norm()), (0.0, 0.0, 0.0), "{label}");
            } else {
                check_derivatives(&label, &e, x);
            }
        }
    }
}

#[test]
fn relaxed_is_stvk_in_biaxial_tension_and_zero_in_compression() {
    let mut rng = Rng::new(22);
    for m in materials() {
        let relaxed = element(&m, MembraneModel::TensionField);
        let stvk = element(&m, MembraneModel::StVK);
        for theta in [0.0, 0.5, 1.7] {
            let s = 0.01 * m.e_warp_pa;
            let x = with_strain(&mut rng, &stressed_strain(&stvk.law, theta, s, 0.3 * s));
            assert_eq!(
                relaxed.energy_gradient_hessian(&x, false),
                stvk.energy_gradient_hessian(&x, false)
            );
            assert_eq!(relaxed.energy(&x), stvk.energy(&x));
            let x = with_strain(&mut rng, &principal_strain(theta, -0.002, -0.03));
            assert!(stvk.energy(&x) > 0.0);
            assert_eq!(relaxed.energy(&x), 0.0);
        }
    }
}

/// A strip pulled to strain e along θ whose lateral contraction is free
/// stores ½·E(θ)·e² per unit volume, E(θ) = 1/(pᵀKp) the uniaxial modulus
/// along θ (1/S₁₁ = Ex along the warp, Ey along the weft).
#[test]
fn uniaxial_tension_of_an_orthotropic_sheet_is_the_closed_form() {
    let mut rng = Rng::new(23);
    let m = Material::cotton();
    let e = element(&m, MembraneModel::TensionField);
    let stvk = element(&m, MembraneModel::StVK);
    for (theta, modulus) in [
        (0.0, Some(m.e_warp_pa)),
        (std::f64::consts::FRAC_PI_2, Some(m.e_weft_pa)),
        (0.6, None),
        (2.3, None),
    ] {
        let (p, _) = uniaxial(theta);
        let e_theta = 1.0 / p.dot(&(e.law.k * p));
        if let Some(mo) = modulus {
            assert!((e_theta - mo).abs() < 1e-9 * mo, "θ {theta}");
        }
        let strain = 0.01;
        let s = e_theta * strain;
        // Lateral strain beyond the free contraction: the strip wrinkles.
        let x = with_strain(&mut rng, &wrinkled_strain(&e.law, theta, s, 0.02));
        let expected = e.volume * 0.5 * e_theta * strain * strain;
        let got = e.energy(&x);
        assert!(
            (got - expected).abs() < 1e-9 * expected,
            "θ {theta}: {got} vs {expected}"
        );
        assert!(
            stvk.energy(&x) > got,
            "StVK stores the lateral compression too"
        );
        let Regime::Wrinkled { angle } = e.regime(&x) else {
            panic!("θ {theta}: not wrinkled")
        };
        let d = (angle - theta).rem_euclid(std::f64::consts::PI);
        assert!(d.min(std::f64::consts::PI - d) < 1e-9, "θ {theta}: {angle}");
    }
}

// Strain space: the density alone.

fn cotton_law() -> Law {
    Law::new(MembraneModel::TensionField, Material::cotton().stiffness())
}

/// Voigt strain of the 2×2 tensor [[a, b], [b, d]].
fn tensor_voigt(a: f64, d: f64, b: f64) -> Vector3<f64> {
    Vector3::new(a, d, 2.0 * b)
}

#[test]
fn biaxial_tension_is_stvk_and_compression_is_free() {
    let law = cotton_law();
    let e = tensor_voigt(0.02, 0.01, 0.003);
    assert_eq!(law.relaxed(&e), law.stvk(&e));
    let r = law.relaxed(&tensor_voigt(-0.02, -0.01, 0.003));
    assert_eq!(r.regime, Regime::Slack);
    assert_eq!(
        (r.energy, r.stress, r.tangent.norm()),
        (0.0, Vector3::zeros(), 0.0)
    );
}

#[test]
fn uniaxial_stress_at_any_angle_is_the_closed_form() {
    // E = s·K·p(θ) − a·n⊗n: the elastic strain of a uniaxial stress s along
    // θ, with a wrinkling strain a across it. Relaxed: ψ = ½ s² pᵀKp, σ = s·p.
    let law = cotton_law();
    for (i, theta) in [0.0, 0.3, 0.7, 1.2, std::f64::consts::FRAC_PI_2, 2.5, 3.0]
        .into_iter()
        .enumerate()
    {
        let (sn, cs) = f64::sin_cos(theta);
        let p = Vector3::new(cs * cs, sn * sn, cs * sn);
        let s = 2e6 * (1.0 + i as f64);
        let a = 0.01 * (1.0 + 0.5 * i as f64);
        let n = (-sn, cs);
        let eps = law.k * p * s - tensor_voigt(n.0 * n.0, n.1 * n.1, n.0 * n.1) * a;
        let r = law.relaxed(&eps);
        let expected = 0.5 * s * s * p.dot(&(law.k * p));
        assert!((r.energy - expected).abs() < 1e-10 * expected, "θ {theta}");
        assert!(
            (r.stress - p * s).norm() < 1e-8 * s,
            "θ {theta}: {}",
            r.stress
        );
        let Regime::Wrinkled { angle } = r.regime else {
            panic!("θ {theta}: {:?}", r.regime)
        };
        let d = (angle - theta).rem_euclid(std::f64::consts::PI);
        assert!(d.min(std::f64::consts::PI - d) < 1e-9, "θ {theta}: {angle}");
        assert!((law.energy(&eps) - r.energy).abs() < 1e-12 * expected);
    }
}

#[test]
fn warp_strip_pulled_with_free_contraction_has_modulus_one_over_s11() {
    let m = Material::cotton();
    let law = cotton_law();
    let e = 0.01;
    // The weft contracts more than Poisson's ratio would make it.
    let r = law.relaxed(&tensor_voigt(e, -0.05, 0.0));
    let expected = 0.5 * e * e / law.k[(0, 0)];
    assert!((r.energy - expected).abs() < 1e-12 * expected);
    assert!((1.0 / law.k[(0, 0)] - m.e_warp_pa).abs() < 1e-6 * m.e_warp_pa);
}

#[test]
fn stress_and_tangent_match_finite_differences_in_every_regime() {
    let law = cotton_law();
    let states = [
        tensor_voigt(0.02, 0.01, 0.004),
        tensor_voigt(0.02, -0.03, 0.004),
        tensor_voigt(-0.01, 0.015, 0.01),
        tensor_voigt(0.001, -0.02, -0.012),
        tensor_voigt(-0.01, -0.02, 0.001),
    ];
    let regimes = ["taut", "wrinkled", "wrinkled", "wrinkled", "slack"];
    for (eps, regime) in states.into_iter().zip(regimes) {
        let r = law.relaxed(&eps);
        let got = match r.regime {
            Regime::Taut => "taut",
            Regime::Wrinkled { .. } => "wrinkled",
            Regime::Slack => "slack",
        };
        assert_eq!(got, regime, "{eps:?}");
        let h = 1e-7;
        for j in 0..3 {
            let mut ep = eps;
            let mut em = eps;
            ep[j] += h;
            em[j] -= h;
            let ds = (law.relaxed(&ep).stress - law.relaxed(&em).stress) / (2.0 * h);
            let dpsi = (law.energy(&ep) - law.energy(&em)) / (2.0 * h);
            let scale = law.c.norm();
            assert!(
                (ds - r.tangent.column(j)).norm() < 1e-6 * scale,
                "{eps:?} {j}"
            );
            assert!(
                (dpsi - r.stress[j]).abs() < 1e-6 * scale * eps.norm(),
                "{eps:?}"
            );
        }
        assert!(r.tangent.symmetric_eigenvalues().min() > -1e-9 * law.c.norm());
    }
}

/// The tension angle an energy evaluation found, handed to the density or the
/// element's assembly at the same strain, gives the same result bit for bit as
/// searching it again (the line search's trial is assembled that way); taut
/// and slack strains carry no angle.
#[test]
fn the_angle_an_energy_evaluation_found_gives_the_same_density_and_element() {
    let mut rng = Rng::new(27);
    for m in materials() {
        let law = Law::new(MembraneModel::TensionField, m.stiffness());
        let e = element(&m, MembraneModel::TensionField);
        for k in 0..24 {
            let theta = k as f64 * std::f64::consts::PI / 24.0 + 0.01;
            let eps = wrinkled_strain(
                &law,
                theta,
                1e6 * (1.0 + k as f64),
                1e-3 * (k % 5) as f64 + 1e-4,
            );
            let (w, angle) = law.energy_and_angle(&eps);
            assert!(angle.is_some(), "{}: wrinkled at {theta}", m.name);
            assert_eq!(w, law.energy(&eps));
            assert_eq!(law.density_at(&eps, angle), law.density(&eps));
            let x = with_strain(&mut rng, &eps);
            let (we, angle) = e.energy_and_angle(&x);
            assert_eq!(we, e.energy(&x));
            assert_eq!(
                e.energy_gradient_hessian_at(&x, angle),
                e.energy_gradient_hessian_split(&x)
            );
        }
        for eps in [
            tensor_voigt(0.01, 0.02, 0.001),
            tensor_voigt(-0.01, -0.02, 0.001),
        ] {
            assert_eq!(law.energy_and_angle(&eps).1, None);
        }
    }
}
