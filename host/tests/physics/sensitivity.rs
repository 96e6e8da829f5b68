//! The adjoint's mixed derivatives ∂g/∂X, ∂g/∂d, ∂g/∂h₀ and ∂g/∂ℓ against
//! central finite differences of the assembled gradient (relative error
//! < 1e-6), and one adjoint total derivative against re-solved equilibria.

use crate::support::physics::{rel, Rng};
use formwork::mesh::primitives::grid_square;
use formwork::physics::rest::rest_from_flat;
use formwork::physics::{
    boundary_vertices, Assembler, Cable, Hydrostatic, Load, Material, MembraneModel, Model, Regime,
    StringSupport,
};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Point3, Vector3};

const TOL: f64 = 1e-6;

fn hydro(up: Vector3<f64>, fill_level: f64) -> Hydrostatic {
    Hydrostatic {
        density: 1130.0,
        gravity: 9.81,
        up,
        fill_level,
    }
}

/// A clamped square with a hydrostatic load, a string and a cable, and a
/// random deformed state.
fn model(rng: &mut Rng) -> (Model, Vec<Point3<f64>>) {
    let m = grid_square(0.4, 6);
    let (p, f) = (m.positions, m.faces);
    let rest = rest_from_flat(&p, &f).unwrap();
    let border = boundary_vertices(p.len(), &f);
    let mut model = Model::new(&p, f, rest, &Material::cotton(), &border).unwrap();
    model
        .set_load(Load::Hydrostatic(hydro(
            Vector3::new(0.2, -0.1, 1.0).normalize(),
            0.05,
        )))
        .unwrap();
    model
        .add_string(StringSupport {
            anchor: Vector3::new(0.0, 0.0, 0.5),
            attachment: vec![(24, 0.3), (25, 0.3), (31, 0.4)],
            rest_length_m: 0.45,
            ea_n: 3e3,
        })
        .unwrap();
    model
        .add_cable(Cable {
            vertices: vec![16, 17, 18, 25, 32, 31, 30, 23],
            rest_length_m: 0.2,
            ea_n: 1e4,
        })
        .unwrap();
    let x = p
        .iter()
        .map(|q| Point3::new(q.x * 1.03, q.y * 1.02, 0.02) + rng.vec3(0.005))
        .collect();
    (model, x)
}

fn gradient(model: &Model, x: &[Point3<f64>]) -> Vec<Vector3<f64>> {
    Assembler::new(model).evaluate(model, x, 1.0, None).gradient
}

fn flat(g: &[Vector3<f64>]) -> Vec<f64> {
    g.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
}

/// (g(θ + h) − g(θ − h)) / 2h, flattened: the central difference of the assembled
/// gradient, with `gradient_at(s)` setting the parameter to θ + s and assembling.
fn central_gradient(h: f64, mut gradient_at: impl FnMut(f64) -> Vec<Vector3<f64>>) -> Vec<f64> {
    let plus = flat(&gradient_at(h));
    let minus = flat(&gradient_at(-h));
    plus.iter()
        .zip(minus)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

/// Under both membrane laws; the tension field's case includes wrinkled
/// triangles, whose relaxed tangent carries the wrinkle direction's change.
#[test]
fn rest_shape_derivative_matches_finite_differences() {
    for law in [MembraneModel::StVK, MembraneModel::TensionField] {
        let mut rng = Rng::new(11);
        let (mut m, x) = model(&mut rng);
        m.set_membrane_model(law);
        check_rest_derivative(&mut m, &x, &mut rng);
    }
}

fn check_rest_derivative(m: &mut Model, x: &[Point3<f64>], rng: &mut Rng) {
    let analytic = m.rest_derivative(x);
    let rest0 = m.rest.clone();
    let h = 1e-8;
    let regimes = m.regimes(x);
    let wrinkled: Vec<usize> = (0..m.faces.len())
        .filter(|&t| matches!(regimes[t], Regime::Wrinkled { .. }))
        .take(4)
        .collect();
    assert!(wrinkled.len() == 4, "the state has wrinkled triangles");
    for t in [0, 7, 23, 41, 71].into_iter().chain(wrinkled) {
        let f = m.faces[t];
        let mut fd = Vec::new();
        let mut an = Vec::new();
        for k in 0..6 {
            let g = central_gradient(h, |s| {
                let mut rest = rest0.clone();
                rest[t][k / 2][k % 2] += s;
                m.set_rest(rest).unwrap();
                gradient(m, x)
            });
            for (i, &v) in f.iter().enumerate() {
                for a in 0..3 {
                    fd.push(g[3 * v + a]);
                    an.push(analytic[t][(3 * i + a, k)]);
                }
            }
        }
        assert!(
            rel(&fd, &an) < TOL,
            "{}: triangle {t} ({:?}): {}",
            m.membrane_model.name(),
            regimes[t],
            rel(&fd, &an)
        );
    }
    m.set_rest(rest0).unwrap();
    // The vector–Jacobian product is the transpose applied to λ.
    let lambda: Vec<Vector3<f64>> = (0..m.n_vertices).map(|_| rng.vec3(1.0)).collect();
    let vjp = m.rest_vjp(x, &lambda);
    let t = 23;
    for k in 0..6 {
        let direct: f64 = m.faces[t]
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                (0..3)
                    .map(|a| lambda[v][a] * analytic[t][(3 * i + a, k)])
                    .sum::<f64>()
            })
            .sum();
        assert!((vjp[t][k] - direct).abs() <= 1e-12 * direct.abs().max(1.0));
    }
}

#[test]
fn hydrostatic_direction_and_level_derivatives_match_finite_differences() {
    let mut rng = Rng::new(12);
    let (mut m, x) = model(&mut rng);
    let Load::Hydrostatic(hy) = m.load else {
        unreachable!()
    };
    let (gd, gh) = m.hydrostatic_derivatives(&x, 1.0).unwrap();
    // The membrane's large internal forces cancel in the difference: a wider
    // step keeps their round-off below the tolerance.
    let h = 1e-5;
    for c in 0..3 {
        let fd = central_gradient(h, |s| {
            let mut up = hy.up;
            up[c] += s;
            // d is a free vector here (the caller chains its parametrization).
            m.load = Load::Hydrostatic(hydro(up, hy.fill_level));
            gradient(&m, &x)
        });
        let an: Vec<f64> = gd
            .iter()
            .flat_map(|mtx| [mtx[(0, c)], mtx[(1, c)], mtx[(2, c)]])
            .collect();
        assert!(rel(&fd, &an) < TOL, "d component {c}: {}", rel(&fd, &an));
    }
    let fd = central_gradient(h, |s| {
        m.load = Load::Hydrostatic(hydro(hy.up, hy.fill_level + s));
        gradient(&m, &x)
    });
    assert!(rel(&fd, &flat(&gh)) < TOL, "h0: {}", rel(&fd, &flat(&gh)));
}

#[test]
fn hydrostatic_density_derivative_matches_finite_differences() {
    let mut rng = Rng::new(14);
    let (mut m, x) = model(&mut rng);
    let Load::Hydrostatic(hy) = m.load else {
        unreachable!()
    };
    let an = flat(&m.hydrostatic_density_derivative(&x, 1.0).unwrap());
    // A step of 1 kg/m³ (about 1e-3 of ρ): the gradient is linear in ρ, so the
    // difference is exact up to the membrane's round-off.
    let fd = central_gradient(1.0, |s| {
        m.load = Load::Hydrostatic(Hydrostatic {
            density: hy.density + s,
            ..hy
        });
        gradient(&m, &x)
    });
    assert!(rel(&fd, &an) < TOL, "rho: {}", rel(&fd, &an));
    assert!(an.iter().any(|v| *v != 0.0), "the fill loads the square");
}

#[test]
fn rest_length_derivatives_match_finite_differences() {
    let mut rng = Rng::new(13);
    let (mut m, x) = model(&mut rng);
    let h = 1e-8;
    let sparse_to_dense = |pairs: Vec<(usize, Vector3<f64>)>, n: usize| {
        let mut d = vec![Vector3::zeros(); n];
        for (v, g) in pairs {
            d[v] += g;
        }
        flat(&d)
    };
    let an = sparse_to_dense(m.string_rest_length_derivative(0, &x), m.n_vertices);
    let l0 = m.strings[0].rest_length_m;
    let fd = central_gradient(h, |s| {
        m.strings[0].rest_length_m = l0 + s;
        gradient(&m, &x)
    });
    m.strings[0].rest_length_m = l0;
    assert!(
        an.iter().any(|v| *v != 0.0) && rel(&fd, &an) < TOL,
        "string: {}",
        rel(&fd, &an)
    );

    let an = sparse_to_dense(m.cable_rest_length_derivative(0, &x), m.n_vertices);
    let l0 = m.cables[0].rest_length_m;
    let fd = central_gradient(h, |s| {
        m.cables[0].rest_length_m = l0 + s;
        gradient(&m, &x)
    });
    assert!(
        an.iter().any(|v| *v != 0.0) && rel(&fd, &an) < TOL,
        "cable: {}",
        rel(&fd, &an)
    );
}

/// dO/dθ = −λᵀ ∂g/∂θ with H λ = ∂O/∂x̄, O = height of a vertex, against
/// central differences of re-solved equilibria.
#[test]
fn adjoint_total_derivative_matches_resolved_equilibria() {
    let mut rng = Rng::new(14);
    let (mut m, _) = model(&mut rng);
    m.cables.clear();
    let x0: Vec<Point3<f64>> = {
        let g = grid_square(0.4, 6);
        g.positions
    };
    let params = NewtonParams {
        tolerance: 1e-12,
        ..NewtonParams::default()
    };
    let probe = 24;
    let solve = |m: &Model| {
        let eq = Solver::new(m).unwrap().solve(m, &x0, &params).unwrap();
        assert!(
            eq.converged && eq.residual_rel <= 1e-12,
            "residual {}",
            eq.residual_rel
        );
        eq
    };
    let eq = solve(&m);
    let mut dobj = vec![Vector3::zeros(); m.n_vertices];
    dobj[probe] = Vector3::z();
    let (lam, res) = eq.solve_adjoint(&eq.gather(&dobj), 1e-10).unwrap();
    assert!(res <= 1e-10);
    let lam = eq.scatter(&lam);
    let dot =
        |pairs: &[(usize, Vector3<f64>)]| pairs.iter().map(|(v, g)| lam[*v].dot(g)).sum::<f64>();

    // θ = string rest length.
    let adj_l = -dot(&m.string_rest_length_derivative(0, &eq.positions));
    let h = 1e-6;
    let l0 = m.strings[0].rest_length_m;
    let mut z = [0.0; 2];
    for (s, sign) in [1.0, -1.0].iter().enumerate() {
        m.strings[0].rest_length_m = l0 + sign * h;
        z[s] = solve(&m).positions[probe].z;
    }
    m.strings[0].rest_length_m = l0;
    let fd_l = (z[0] - z[1]) / (2.0 * h);
    eprintln!("dz/dℓ: adjoint {adj_l:.8e}, re-solved {fd_l:.8e}");
    assert!(
        (adj_l - fd_l).abs() <= 1e-5 * fd_l.abs(),
        "adjoint {adj_l} vs {fd_l}"
    );

    // θ = one rest coordinate.
    let (t, k) = (30, 3);
    let adj_x = -m.rest_vjp(&eq.positions, &lam)[t][k];
    let rest0 = m.rest.clone();
    for (s, sign) in [1.0, -1.0].iter().enumerate() {
        let mut r = rest0.clone();
        r[t][k / 2][k % 2] += sign * h;
        m.set_rest(r).unwrap();
        z[s] = solve(&m).positions[probe].z;
    }
    m.set_rest(rest0).unwrap();
    let fd_x = (z[0] - z[1]) / (2.0 * h);
    eprintln!("dz/dX: adjoint {adj_x:.8e}, re-solved {fd_x:.8e}");
    assert!(
        (adj_x - fd_x).abs() <= 1e-5 * fd_x.abs(),
        "adjoint {adj_x} vs {fd_x}"
    );
}
