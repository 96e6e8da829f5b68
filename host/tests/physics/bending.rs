//! The quadratic hinge bending energy (physics::bending): derivatives against
//! finite differences, the cylinder and sphere closed forms, zero energy on flat
//! sheets and their affine images, and a filled cup solved with bending on.

use crate::support::physics::{assert_rel, central_differences, cup, Rng};
use formwork::mesh::primitives::{cylinder, grid_square, icosphere};
use formwork::physics::{
    plate_stiffness, Assembler, Bending, BendingStiffness, HessianKind, Hydrostatic, Load,
    Material, Model, PhysicsError,
};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{DVector, Matrix3, Point3, Rotation3, Vector3};
use std::f64::consts::PI;

const D: f64 = 3e-3;

fn cup_model(bending: Option<f64>) -> (Model, Vec<Point3<f64>>) {
    let (p, f, rim) = cup(0.1, 0.15, 16, 6, 4);
    let rest = formwork::physics::rest::rest_from_surface(&p, &f, &Vector3::x());
    let mut m = Model::new(&p, f, rest, &Material::cotton(), &rim).unwrap();
    m.set_bending(&p, bending).unwrap();
    (m, p)
}

#[test]
fn bending_hessian_and_gradient_match_finite_differences() {
    // Bending ≫ membrane so that a wrong bending term cannot hide in the total.
    let (plain, p) = cup_model(None);
    let (bent, _) = cup_model(Some(200.0));
    let mut rng = Rng::new(11);
    let x: Vec<Point3<f64>> = p.iter().map(|q| q + rng.vec3(0.01)).collect();
    let mut a0 = Assembler::new(&plain);
    let mut a1 = Assembler::new(&bent);
    assert!(
        a1.hessian.nnz() > a0.hessian.nnz(),
        "opposite pairs missing"
    );
    let e0 = a0.evaluate(&plain, &x, 1.0, Some(HessianKind::Exact));
    let e1 = a1.evaluate(&bent, &x, 1.0, Some(HessianKind::Exact));
    assert!(
        e1.terms.bending > 10.0 * e1.terms.membrane,
        "{:?}",
        e1.terms
    );
    assert_eq!(e0.terms.bending, 0.0);
    let n = a1.n_free();
    let b = bent.bending.as_ref().unwrap();
    let grad = |y: &[Point3<f64>]| {
        let mut g = vec![Vector3::zeros(); y.len()];
        b.add_gradient(y, &mut g);
        DVector::from_vec(a1.gather(&g))
    };
    let (gf, hf) = central_differences(n, 1e-6, |k, delta| {
        let mut d = vec![0.0; n];
        d[k] = 1.0;
        let y = a1.step(&x, &d, delta);
        (b.energy(&y), grad(&y))
    });
    assert_rel("bending gradient", gf.as_slice(), grad(&x).as_slice(), 1e-6);
    // The bending Hessian is what bending adds to the assembled one, on the
    // pattern that now couples the corners opposite each interior edge.
    let plain_h = a0.hessian.to_dense();
    let mut added = a1.hessian.to_dense();
    for c in 0..plain_h.ncols() {
        for r in 0..plain_h.nrows() {
            added[(r, c)] -= plain_h[(r, c)];
        }
    }
    assert_rel("bending hessian", hf.as_slice(), added.as_slice(), 1e-6);
    let membrane_only = e1.terms.total() - e1.terms.bending;
    assert!((membrane_only - e0.terms.total()).abs() < 1e-12 * e1.terms.total());
    assert!(
        (a1.energy(&bent, &x, 1.0).total() - e1.terms.total()).abs() < 1e-12 * e1.terms.total()
    );
    // The projected Hessian carries the same (PSD) bending part.
    a1.evaluate_pair(&bent, &x, 1.0);
    let pe = a1.projected.to_dense().symmetric_eigenvalues();
    assert!(
        pe.min() > -1e-9 * pe.max(),
        "projected not PSD: {}",
        pe.min()
    );
}

/// |E/E_exact − 1| of a tube of radius R, height H (2πRH·D/(2R²)) at a resolution.
fn cylinder_error(segments: usize) -> f64 {
    let (r, h) = (0.1, 0.4);
    let rings = (segments as f64 * h / (2.0 * PI * r)).round() as usize;
    let m = cylinder(r, h, segments, rings, false);
    let b = Bending::new(&m.positions, &m.faces, D).unwrap();
    let exact = 0.5 * D * 2.0 * PI * r * h / (r * r);
    b.energy(&m.positions) / exact - 1.0
}

#[test]
fn cylinder_energy_approaches_half_d_area_over_r_squared() {
    let errs: Vec<f64> = [16, 32, 64, 128].map(cylinder_error).to_vec();
    eprintln!("cylinder E/(½DA/R²) − 1 at 16, 32, 64, 128 segments: {errs:?}");
    // Second order: the error falls ~4× per halving of the edge.
    assert!(errs[3].abs() < 2e-4, "{errs:?}");
    assert!(
        errs.windows(2).all(|w| w[1].abs() < 0.3 * w[0].abs()),
        "{errs:?}"
    );
}

#[test]
fn sphere_energy_approaches_eight_pi_d_at_any_radius() {
    let errs: Vec<f64> = (1..=5)
        .map(|s| {
            let m = icosphere(0.2, s);
            let b = Bending::new(&m.positions, &m.faces, D).unwrap();
            b.energy(&m.positions) / (8.0 * PI * D) - 1.0
        })
        .collect();
    eprintln!("sphere E/(8πD) − 1 at subdivisions 1..5: {errs:?}");
    assert!(errs[0].abs() < 1e-2 && errs[4].abs() < 1e-3, "{errs:?}");
    let big = icosphere(3.0, 4);
    let small = icosphere(0.03, 4);
    let e = |m: &formwork::mesh::TriMesh| {
        Bending::new(&m.positions, &m.faces, D)
            .unwrap()
            .energy(&m.positions)
    };
    assert!((e(&big) / e(&small) - 1.0).abs() < 1e-9);
}

#[test]
fn flat_sheet_and_its_affine_images_store_no_bending_energy() {
    let m = grid_square(0.3, 8);
    let b = Bending::new(&m.positions, &m.faces, D).unwrap();
    assert_eq!(b.stencils.len(), m.faces.len());
    let scale = b
        .stencils
        .iter()
        .map(|s| s.weights[0].abs())
        .fold(0.0, f64::max);
    let rot = Rotation3::new(Vector3::new(0.3, -1.1, 0.7));
    let shear = Matrix3::new(1.1, 0.2, 0.0, -0.1, 0.9, 0.3, 0.05, 0.4, 1.0);
    let maps = [Matrix3::identity(), *rot.matrix(), rot * shear];
    for (i, a) in maps.iter().enumerate() {
        let x: Vec<Point3<f64>> = m
            .positions
            .iter()
            .map(|p| Point3::from(a * p.coords + Vector3::new(0.4, -2.0, 1.0)))
            .collect();
        let mut g = vec![Vector3::zeros(); x.len()];
        let e = b.add_gradient(&x, &mut g);
        assert!(e.abs() < 1e-24 * scale * scale, "map {i}: E = {e}");
        let gmax = g.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(gmax < 1e-12 * scale * scale, "map {i}: |g| = {gmax}");
    }
    // Bending the same sheet costs energy, and a rigid motion does not change it.
    let bent: Vec<Point3<f64>> = m
        .positions
        .iter()
        .map(|p| Point3::new(p.x, p.y, 2.0 * p.x * p.x))
        .collect();
    let moved: Vec<Point3<f64>> = bent.iter().map(|p| rot * p + Vector3::z()).collect();
    let e = b.energy(&bent);
    assert!(e > 0.0);
    assert!((b.energy(&moved) / e - 1.0).abs() < 1e-12);
}

#[test]
fn material_plate_stiffness_is_the_geometric_mean_of_warp_and_weft() {
    let c = Material::cotton();
    let nu_yx = c.nu_warp_weft * c.e_weft_pa / c.e_warp_pa;
    let den = 12.0 * (1.0 - c.nu_warp_weft * nu_yx);
    let dw = c.e_warp_pa * c.thickness_m.powi(3) / den;
    let df = c.e_weft_pa * c.thickness_m.powi(3) / den;
    assert!((plate_stiffness(&c) - (dw * df).sqrt()).abs() < 1e-15);
    assert!(plate_stiffness(&c) > 1e-3 && plate_stiffness(&c) < 5e-3);
    assert_eq!(
        BendingStiffness::Material.resolve(&c),
        Some(plate_stiffness(&c))
    );
    assert_eq!(BendingStiffness::Off.resolve(&c), None);
    assert_eq!(BendingStiffness::Value(0.0).resolve(&c), None);
    assert_eq!(
        BendingStiffness::parse("2e-3"),
        Ok(BendingStiffness::Value(2e-3))
    );
    assert_eq!(
        BendingStiffness::parse("on"),
        Ok(BendingStiffness::Material)
    );
    assert!(BendingStiffness::parse("-1").is_err());
    assert!(BendingStiffness::parse("NaN").is_err());
}

#[test]
fn bad_bending_input_is_rejected_with_its_cause() {
    let m = grid_square(0.3, 2);
    assert!(matches!(
        Bending::new(&m.positions, &m.faces, f64::NAN),
        Err(PhysicsError::BadBending(_))
    ));
    let mut flat = m.positions.clone();
    flat[4] = flat[0];
    assert!(matches!(
        Bending::new(&flat, &m.faces, D),
        Err(PhysicsError::BadBending(_))
    ));
    flat[4] = Point3::new(f64::INFINITY, 0.0, 0.0);
    assert!(matches!(
        Bending::new(&flat, &m.faces, D),
        Err(PhysicsError::NonFinite { .. })
    ));
    let (mut model, p) = cup_model(None);
    assert!(matches!(
        model.set_bending(&p[..3], Some(D)),
        Err(PhysicsError::StateLength { .. })
    ));
}

#[test]
fn filled_cup_with_bending_converges_close_to_the_membrane() {
    let fill = Load::Hydrostatic(Hydrostatic {
        density: 1800.0,
        gravity: 9.81,
        up: Vector3::z(),
        fill_level: 0.15,
    });
    let mut shapes = Vec::new();
    for bending in [
        None,
        BendingStiffness::Material.resolve(&Material::cotton()),
    ] {
        let (mut m, p) = cup_model(bending);
        m.set_load(fill).unwrap();
        let eq = Solver::new(&m)
            .unwrap()
            .solve(&m, &p, &NewtonParams::default())
            .unwrap();
        assert!(eq.converged, "bending {bending:?}");
        assert!(eq.residual_rel < 1e-6, "residual {}", eq.residual_rel);
        assert_eq!(eq.terms.bending > 0.0, bending.is_some());
        shapes.push(eq.positions);
    }
    let moved = shapes[0]
        .iter()
        .zip(&shapes[1])
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    eprintln!("cup: bending moves a vertex by {moved:e} m");
    assert!(moved > 0.0 && moved < 1e-3, "{moved}");
}

#[test]
fn optimizer_bending_setting_reaches_its_forward_solves() {
    use formwork::design::objective::Weights;
    use formwork::design::optimize::{Physical, Problem};
    use formwork::physics::MembraneModel;
    let design = crate::support::physics::naive::naive_egg(2, 6);
    let up = nalgebra::Unit::new_normalize(Vector3::z());
    for bending in [BendingStiffness::Off, BendingStiffness::Material] {
        let physical = Physical {
            membrane: MembraneModel::TensionField,
            bending,
            ..Physical::default()
        };
        let problem = Problem::new(&design, physical, Weights::default());
        let params = problem.params_of(&design, up);
        let model = problem.model(&params, &problem.suspended(&up)).unwrap();
        let d = model.bending.as_ref().map(|b| b.stiffness_n_m);
        assert_eq!(d, bending.resolve(&Material::cotton()));
        let newton = NewtonParams {
            tolerance: 1e-9,
            max_iterations: 60,
            ..NewtonParams::default()
        };
        let x0 = &problem.target.positions;
        let eq = Solver::new(&model)
            .unwrap()
            .solve(&model, x0, &newton)
            .unwrap();
        assert!(
            eq.converged && eq.residual_rel <= 1e-9,
            "{bending:?}: {}",
            eq.residual_rel
        );
        assert_eq!(eq.terms.bending > 0.0, d.is_some());
    }
}
