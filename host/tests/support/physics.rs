//! Shared helpers of the physics tests: a seeded generator, the cup mesh (a
//! cylinder with a ringed bottom disk and an open rim, which `mesh::primitives`
//! does not make), the paper's calibration cylinder filled to its rim, the
//! relative force residual of a state, and the CalculiX runner.
#![allow(dead_code)]

pub mod calculix;
pub mod naive;

use formwork::physics::membrane::{Mat9, Vec9};
use formwork::physics::rest::rest_from_surface_field;
use formwork::physics::{Hydrostatic, Load, Material, Model, STANDARD_GRAVITY};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

/// xorshift64*: deterministic, seeded, good enough for test states.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    pub fn vec3(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
}

/// A cylinder of radius r and height h along +z from z = 0: `na` segments
/// around, `nh` rings up, a closed bottom disk of `nr` rings (plus a centre
/// vertex) and an open top rim. Returns positions, faces and the rim vertices.
pub fn cup(
    r: f64,
    h: f64,
    na: usize,
    nh: usize,
    nr: usize,
) -> (Vec<Point3<f64>>, Vec<[usize; 3]>, Vec<usize>) {
    let mut p = Vec::new();
    let ring = |p: &mut Vec<Point3<f64>>, rad: f64, z: f64| {
        for i in 0..na {
            let a = std::f64::consts::TAU * i as f64 / na as f64;
            p.push(Point3::new(rad * a.cos(), rad * a.sin(), z));
        }
    };
    // Rings from the disk's innermost (k = 1) out to the wall's top.
    for k in 1..nr {
        ring(&mut p, r * k as f64 / nr as f64, 0.0);
    }
    for j in 0..=nh {
        ring(&mut p, r, h * j as f64 / nh as f64);
    }
    let id = |i: usize, j: usize| j * na + i % na;
    let mut f = Vec::new();
    let rings = nr - 1 + nh + 1;
    for j in 0..rings - 1 {
        for i in 0..na {
            // The same winding is outward (−z) on the disk and radial on the wall.
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let c = p.len();
    p.push(Point3::origin());
    for i in 0..na {
        f.push([c, id(i + 1, 0), id(i, 0)]);
    }
    let rim = (0..na).map(|i| id(i, rings - 1)).collect();
    (p, f, rim)
}

/// Relative difference ‖a − b‖ / ‖b‖.
/// The paper's calibration cylinder, coarse (radius 42 mm, height 210 mm, 24
/// segments, 12 wall rings, 4 bottom rings), cotton with the warp along the hoop
/// on the wall, hung from its rim and filled to it with ρ = 1130 kg/m³. Returns
/// the model, its rest (and target) positions and faces.
pub fn filled_calibration_cylinder() -> (Model, Vec<Point3<f64>>, Vec<[usize; 3]>) {
    let (x0, faces, rim) = cup(0.042, 0.21, 24, 12, 4);
    let rest = rest_from_surface_field(&x0, &faces, |c| {
        if c.z > 1e-9 {
            Vector3::new(-c.y, c.x, 0.0)
        } else {
            Vector3::x()
        }
    });
    let mut m = Model::new(&x0, faces.clone(), rest, &Material::cotton(), &rim).unwrap();
    m.set_load(Load::Hydrostatic(Hydrostatic {
        density: 1130.0,
        gravity: STANDARD_GRAVITY,
        up: Vector3::z(),
        fill_level: 0.21,
    }))
    .unwrap();
    (m, x0, faces)
}

pub fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n
}

/// Asserts [`rel`]`(fd, analytic)` < `tol`, naming `what` and the error.
pub fn assert_rel(what: &str, fd: &[f64], analytic: &[f64], tol: f64) {
    let e = rel(fd, analytic);
    assert!(e < tol, "{what} {e}");
}

/// Asserts that a triangle term's gradient `g` and Hessian `h` match their central
/// differences `fd` (from [`central_differences9`]) to [`rel`] < `tol`.
pub fn assert_matches_fd(what: &str, fd: &(Vec9, Mat9), g: &Vec9, h: &Mat9, tol: f64) {
    assert_rel(
        &format!("{what}: gradient"),
        fd.0.as_slice(),
        g.as_slice(),
        tol,
    );
    assert_rel(
        &format!("{what}: hessian"),
        fd.1.as_slice(),
        h.as_slice(),
        tol,
    );
}

/// Central differences, step `h` (m), of a scalar function of a triangle's nine
/// corner coordinates (`energy`) and of its gradient (`grad`): the finite-difference
/// gradient and Hessian at `x`.
pub fn central_differences9(
    x: [Vector3<f64>; 3],
    h: f64,
    energy: impl Fn(&[Vector3<f64>; 3]) -> f64,
    grad: impl Fn(&[Vector3<f64>; 3]) -> Vec9,
) -> (Vec9, Mat9) {
    let mut g = Vec9::zeros();
    let mut hm = Mat9::zeros();
    for k in 0..9 {
        let mut xp = x;
        let mut xm = x;
        xp[k / 3][k % 3] += h;
        xm[k / 3][k % 3] -= h;
        g[k] = (energy(&xp) - energy(&xm)) / (2.0 * h);
        hm.set_column(k, &((grad(&xp) - grad(&xm)) / (2.0 * h)));
    }
    (g, hm)
}

/// Central differences over `n` coordinates with step `h`: `at(k, δ)` returns the
/// energy and the gradient (length `n`) with coordinate `k` moved by δ = ±h; the
/// result is the finite-difference gradient and Hessian (column k from the
/// gradients at ±h).
pub fn central_differences(
    n: usize,
    h: f64,
    mut at: impl FnMut(usize, f64) -> (f64, DVector<f64>),
) -> (DVector<f64>, DMatrix<f64>) {
    let mut g = DVector::zeros(n);
    let mut hm = DMatrix::zeros(n, n);
    for k in 0..n {
        let (ep, gp) = at(k, h);
        let (em, gm) = at(k, -h);
        g[k] = (ep - em) / (2.0 * h);
        hm.set_column(k, &((gp - gm) / (2.0 * h)));
    }
    (g, hm)
}

/// Relative force residual of `x` under `model`'s load, Σ_free |∂Π/∂x̄ᵥ| / F
/// (F = Σᵥ |f_ext,ᵥ|, N): the solver's convergence measure.
pub fn residual(model: &Model, x: &[Point3<f64>]) -> f64 {
    let mut solver = formwork::solve::Solver::new(model).unwrap();
    let ev = solver.assembler.evaluate(model, x, 1.0, None);
    formwork::solve::residual_rel(&solver.assembler, &ev)
}
