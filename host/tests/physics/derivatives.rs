//! Every energy term's gradient and Hessian against central finite differences
//! on random deformed states (relative error < 1e-6), and the assembled total.

use crate::support::physics::{
    assert_matches_fd, assert_rel, central_differences, central_differences9, rel, Rng,
};
use formwork::mesh::primitives::grid_square;
use formwork::physics::membrane::MembraneElement;
use formwork::physics::{
    Assembler, Cable, HessianKind, Hydrostatic, Law, Load, Material, MembraneModel, Model,
    PlaneSupport, Pressure, StringSupport,
};
use nalgebra::{DMatrix, DVector, Point3, Vector2, Vector3};

const TOL: f64 = 1e-6;

fn random_triangle(rng: &mut Rng, scale: f64) -> [Vector2<f64>; 3] {
    loop {
        let t = [0; 3].map(|_| Vector2::new(rng.range(0.0, scale), rng.range(0.0, scale)));
        let d = (t[1] - t[0]).perp(&(t[2] - t[0]));
        if d > 0.2 * scale * scale {
            return t;
        }
    }
}

fn deform(rng: &mut Rng, rest: &[Vector2<f64>; 3], stretch: f64) -> [Vector3<f64>; 3] {
    let rot = nalgebra::Rotation3::new(rng.vec3(3.0));
    let a = nalgebra::Matrix3x2::new(
        stretch * rng.range(0.8, 1.2),
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
        stretch * rng.range(0.8, 1.2),
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
    );
    let off = rng.vec3(1.0);
    rest.map(|r| rot * (a * r) + off)
}

#[test]
fn membrane_gradient_and_hessian_match_finite_differences() {
    let mut rng = Rng::new(1);
    let mats = [
        Material::cotton(),
        Material::isotropic("iso", 1e9, 0.3, 1e-3).unwrap(),
    ];
    for trial in 0..40 {
        let m = &mats[trial % 2];
        let rest = random_triangle(&mut rng, 0.05);
        let e = MembraneElement::new(
            0,
            rest,
            Law::new(MembraneModel::StVK, m.stiffness()),
            m.thickness_m,
        )
        .unwrap();
        // Stretched, compressed and mixed states.
        let x = deform(&mut rng, &rest, [1.1, 0.9, 1.0, 1.3][trial % 4]);
        let (_, g, h) = e.energy_gradient_hessian(&x, false);
        let fd = central_differences9(
            x,
            1e-7 * 0.05,
            |y| e.energy(y),
            |y| e.energy_gradient_hessian(y, false).1,
        );
        assert_matches_fd(&format!("trial {trial}"), &fd, &g, &h, TOL);
        let (_, _, hp) = e.energy_gradient_hessian(&x, true);
        let ev = hp.symmetric_eigenvalues();
        assert!(
            ev.min() > -1e-9 * ev.max(),
            "projected Hessian not PSD: {}",
            ev.min()
        );
    }
}

#[test]
fn hydrostatic_gradient_and_hessian_match_finite_differences() {
    let mut rng = Rng::new(2);
    for trial in 0..40 {
        let up = rng.vec3(1.0).normalize();
        let hy = Hydrostatic {
            density: 1130.0,
            gravity: 9.81,
            up,
            fill_level: rng.range(-0.2, 0.6),
        };
        let x = [0; 3].map(|_| rng.vec3(0.5));
        // The wet integral is C² across the waterline: no state is skipped.
        let load = rng.range(0.2, 1.0);
        let (e, g, h) = hy.energy_gradient_hessian(&x, load);
        assert!((e - hy.energy(&x, load)).abs() <= 1e-12 * e.abs().max(1e-30));
        let fd = central_differences9(
            x,
            1e-6,
            |y| hy.energy(y, load),
            |y| hy.energy_gradient_hessian(y, load).1,
        );
        if g.norm() > 0.0 {
            assert_matches_fd(&format!("trial {trial}"), &fd, &g, &h, TOL);
        } else {
            assert_eq!(fd.0.norm(), 0.0);
        }
    }
}

/// The corner heights of the triangle `x` along `up`, sorted, and the two between
/// which a fill level cuts it: the lowest and middle corner (one corner wet) for
/// even `trial`, the middle and highest (two wet) for odd.
fn wet_band(x: &[Vector3<f64>; 3], up: &Vector3<f64>, trial: usize) -> ([f64; 3], f64, f64) {
    let mut h = x.map(|p| p.dot(up));
    h.sort_by(f64::total_cmp);
    let (lo, hi) = if trial.is_multiple_of(2) {
        (h[0], h[1])
    } else {
        (h[1], h[2])
    };
    (h, lo, hi)
}

/// Triangles the liquid surface cuts (one or two corners wet, some within a
/// micrometre of the surface): derivatives against finite differences, the
/// energy against a quadrature of ½ρg(d·n)∫φ₊² dA, and the force on a corner
/// continuous as it crosses the surface.
#[test]
fn hydrostatic_energy_is_exact_and_smooth_across_the_waterline() {
    let mut rng = Rng::new(12);
    let up = Vector3::new(0.1, -0.2, 1.0).normalize();
    for trial in 0..40 {
        let x = [0; 3].map(|_| rng.vec3(0.2));
        let (h, lo, hi) = wet_band(&x, &up, trial);
        let t = [rng.range(0.05, 0.95), 1e-5, 1.0 - 1e-5][trial % 3];
        let hy = Hydrostatic {
            density: 1800.0,
            gravity: 9.81,
            up,
            fill_level: lo + t * (hi - lo),
        };
        let (e, g, hm) = hy.energy_gradient_hessian(&x, 1.0);
        assert!((e - hy.energy(&x, 1.0)).abs() <= 1e-12 * e.abs().max(1e-30));
        // The step stays well inside the distance of the nearest corner to the
        // surface, over which the wet integral changes character.
        let near = x
            .iter()
            .map(|p| (hy.fill_level - p.dot(&up)).abs())
            .fold(f64::INFINITY, f64::min);
        let (gf, hf) = central_differences9(
            x,
            (1e-3 * near).min(1e-7),
            |y| hy.energy(y, 1.0),
            |y| hy.energy_gradient_hessian(y, 1.0).1,
        );
        let (rg, rh) = (
            rel(gf.as_slice(), g.as_slice()),
            rel(hf.as_slice(), hm.as_slice()),
        );
        assert!(
            rg < TOL && rh < 1e-4,
            "trial {trial}: gradient {rg:.1e}, hessian {rh:.1e}"
        );
        // Centroid rule on the n² sub-triangles of a uniform subdivision.
        let n = 200;
        let a = (x[1] - x[0]).cross(&(x[2] - x[0]));
        let mut sum = 0.0;
        let mut sample = |u: f64, v: f64| {
            let p = x[0] + (x[1] - x[0]) * (u / n as f64) + (x[2] - x[0]) * (v / n as f64);
            let phi = (hy.fill_level - p.dot(&up)).max(0.0);
            sum += phi * phi;
        };
        for i in 0..n {
            for j in 0..n - i {
                sample(i as f64 + 1.0 / 3.0, j as f64 + 1.0 / 3.0);
                if i + j + 1 < n {
                    sample(i as f64 + 2.0 / 3.0, j as f64 + 2.0 / 3.0);
                }
            }
        }
        // Π = ½ρg(d·n)∫φ₊² dA, each sub-triangle of area |a|/(2n²).
        let integral = sum * a.norm() / (2 * n * n) as f64;
        let quad = 0.5 * hy.density * hy.gravity * up.dot(&a.normalize()) * integral;
        // The rule's error sits in the cells the waterline cuts: bound it by the
        // energy scale of the whole triangle, ½ρg·(|a|/2)·(depth range)².
        let scale = 0.25 * hy.density * hy.gravity * a.norm() * (h[2] - h[0]).powi(2);
        assert!(
            (e - quad).abs() <= 1e-3 * quad.abs() + 1e-5 * scale,
            "trial {trial}: energy {e:e}, quadrature {quad:e}"
        );
    }
    // A corner crossing the surface: its force changes by O(δ), not by a jump.
    let x = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.1, 0.0, -0.05),
        Vector3::new(0.0, 0.1, 0.02),
    ];
    let force = |level: f64| {
        let hy = Hydrostatic {
            density: 1800.0,
            gravity: 9.81,
            up: Vector3::z(),
            fill_level: level,
        };
        hy.energy_gradient_hessian(&x, 1.0).1
    };
    let (below, above) = (force(-1e-9), force(1e-9));
    assert!(
        (below - above).norm() <= 1e-6 * force(0.01).norm(),
        "jump {:e}",
        (below - above).norm()
    );
}

#[test]
fn pressure_gradient_and_hessian_match_finite_differences() {
    let mut rng = Rng::new(3);
    let pr = Pressure {
        pressure_pa: 1234.0,
    };
    for trial in 0..20 {
        let x = [0; 3].map(|_| rng.vec3(0.5));
        let e = |y: &[Vector3<f64>; 3]| pr.energy_gradient_hessian(y, 0.7).0;
        let (_, g, h) = pr.energy_gradient_hessian(&x, 0.7);
        let fd = central_differences9(x, 1e-6, e, |y| pr.energy_gradient_hessian(y, 0.7).1);
        assert_matches_fd(&format!("trial {trial}"), &fd, &g, &h, TOL);
    }
}

/// A small perturbed grid with every term active: membrane, a given load,
/// a vertex string, a barycentric string, a taut cable and a penetrated plane.
fn full_model(load: Load, rng: &mut Rng) -> (Model, Vec<Point3<f64>>) {
    let mesh = grid_square(0.4, 4);
    let (p, f) = (mesh.positions, mesh.faces);
    let rest = formwork::physics::rest::rest_from_flat(&p, &f).unwrap();
    let fixed = [0, 1, 2, 3, 4, 5];
    let mut m = Model::new(&p, f, rest, &Material::cotton(), &fixed).unwrap();
    m.set_load(load).unwrap();
    let x: Vec<Point3<f64>> = p
        .iter()
        .map(|q| Point3::new(q.x * 1.02, q.y * 1.01, 0.0) + rng.vec3(0.01))
        .collect();
    m.add_string(StringSupport {
        anchor: Vector3::new(0.2, 0.2, 1.0),
        attachment: vec![(12, 1.0)],
        rest_length_m: 0.9,
        ea_n: 5e3,
    })
    .unwrap();
    m.add_string(StringSupport {
        anchor: Vector3::new(0.3, 0.1, 0.8),
        attachment: vec![(16, 0.2), (17, 0.5), (22, 0.3)],
        rest_length_m: 0.6,
        ea_n: 2e3,
    })
    .unwrap();
    m.add_cable(Cable {
        vertices: vec![6, 7, 8, 13, 18, 17, 16, 11],
        rest_length_m: 0.75,
        ea_n: 1e4,
    })
    .unwrap();
    m.add_plane(PlaneSupport {
        origin: Point3::new(0.0, 0.0, 0.004).coords,
        normal: Vector3::z(),
        stiffness_n_per_m: 1e5,
        contact: None,
    })
    .unwrap();
    m.add_plane(PlaneSupport {
        origin: Point3::new(0.0, 0.0, 0.006).coords,
        normal: Vector3::z(),
        stiffness_n_per_m: 2e5,
        contact: Some(vec![12, 3, 7, 5, 18]),
    })
    .unwrap();
    (m, x)
}

#[test]
fn assembled_total_energy_derivatives_match_finite_differences() {
    let mut rng = Rng::new(4);
    let loads = [
        Load::Hydrostatic(Hydrostatic {
            density: 1130.0,
            gravity: 9.81,
            up: Vector3::new(0.1, -0.2, 1.0).normalize(),
            fill_level: 0.3,
        }),
        Load::Pressure(Pressure { pressure_pa: 500.0 }),
    ];
    for load in loads {
        let (m, x) = full_model(load, &mut rng);
        let mut asm = Assembler::new(&m);
        let ev = asm.evaluate(&m, &x, 0.8, Some(HessianKind::Exact));
        assert!(
            ev.terms.strings > 0.0
                && ev.terms.cables > 0.0
                && ev.terms.planes > 0.0
                && ev.terms.load != 0.0
        );
        assert!(
            (ev.terms.total() - asm.energy(&m, &x, 0.8).total()).abs()
                < 1e-12 * ev.terms.membrane.abs()
        );
        let h = asm.hessian.to_dense();
        let g = DVector::from_vec(asm.gather(&ev.gradient));
        let n = asm.n_free();
        let (gf, hf) = central_differences(n, 1e-7, |k, delta| {
            let mut d = vec![0.0; n];
            d[k] = delta;
            let xs = asm.step(&x, &d, 1.0);
            let e = asm.energy(&m, &xs, 0.8).total();
            let evs = asm.evaluate(&m, &xs, 0.8, None);
            (e, DVector::from_vec(asm.gather(&evs.gradient)))
        });
        assert_rel("gradient", gf.as_slice(), g.as_slice(), TOL);
        assert_rel("hessian", hf.as_slice(), h.as_slice(), TOL);
    }
}

/// A support's energy, gradient and Hessian over its vertices.
type SupportTerm<'a> = dyn Fn(&[Point3<f64>]) -> (f64, DVector<f64>, DMatrix<f64>, Vec<usize>) + 'a;

#[test]
fn support_terms_alone_match_finite_differences() {
    let mut rng = Rng::new(5);
    let (m, x) = full_model(Load::None, &mut rng);
    let parts: Vec<Box<SupportTerm>> = vec![
        Box::new(|y| {
            let s = &m.strings[1];
            let (l, _) = s.evaluate(y);
            (l.0, l.1, l.2, s.attachment.iter().map(|a| a.0).collect())
        }),
        Box::new(|y| {
            let c = &m.cables[0];
            let (l, _) = c.evaluate(y);
            (l.0, l.1, l.2, c.vertices.clone())
        }),
    ];
    for part in &parts {
        let (e0, g, h, vs) = part(&x);
        assert!(e0 > 0.0);
        let (gf, hf) = central_differences(3 * vs.len(), 1e-7, |k, delta| {
            let mut y = x.clone();
            y[vs[k / 3]][k % 3] += delta;
            let (e, g, _, _) = part(&y);
            (e, g)
        });
        assert_rel("support gradient", gf.as_slice(), g.as_slice(), TOL);
        assert_rel("support hessian", hf.as_slice(), h.as_slice(), TOL);
    }
}

/// ∂g/∂d and ∂g/∂h₀ of one triangle the liquid surface cuts (one or two corners
/// wet) against central differences of its gradient.
#[test]
fn hydrostatic_direction_derivatives_hold_across_the_waterline() {
    let mut rng = Rng::new(13);
    for trial in 0..20 {
        let x = [0; 3].map(|_| rng.vec3(0.2));
        let up = (Vector3::z() + rng.vec3(0.3)).normalize();
        let (_, lo, hi) = wet_band(&x, &up, trial);
        let at = |up: Vector3<f64>, level: f64| Hydrostatic {
            density: 1800.0,
            gravity: 9.81,
            up,
            fill_level: level,
        };
        let level = lo + rng.range(0.2, 0.8) * (hi - lo);
        let (gd, gh) = at(up, level).direction_derivatives(&x, 1.0);
        let step = 1e-7;
        for c in 0..3 {
            let mut dp = up;
            let mut dm = up;
            dp[c] += step;
            dm[c] -= step;
            let fd = (at(dp, level).energy_gradient_hessian(&x, 1.0).1
                - at(dm, level).energy_gradient_hessian(&x, 1.0).1)
                / (2.0 * step);
            let an = gd.column(c).into_owned();
            assert!(
                rel(fd.as_slice(), an.as_slice()) < 1e-5,
                "trial {trial}, d[{c}]"
            );
        }
        let fd = (at(up, level + step).energy_gradient_hessian(&x, 1.0).1
            - at(up, level - step).energy_gradient_hessian(&x, 1.0).1)
            / (2.0 * step);
        assert!(
            rel(fd.as_slice(), gh.as_slice()) < 1e-5,
            "trial {trial}, h0"
        );
    }
}
