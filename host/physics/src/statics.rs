//! Statics of the target: the tension-only membrane stress field that best balances
//! the hydrostatic load on the target surface itself, and the load it cannot balance.
//!
//! A fabric membrane carries pressure only through tension (p = T₁κ₁ + T₂κ₂ with
//! T ⪰ 0). Where no tension field on the target shape balances the load, no panel set
//! can hold that shape: a support has to. This module finds, for a hanging direction
//! d, a held set Ψ (the frame) and a fill level, the load no tension can carry.
//!
//! **Unknowns.** Per face t a symmetric membrane stress resultant
//! N_t = \[a c; c b\] (N/m) in the face's tangent frame (e₁ along the first edge,
//! e₂ = n × e₁), and per vertex i not in Ψ a residual force rᵢ (N).
//!
//! **Element force (constant-strain triangle).** With the face's corners Xₖ in its
//! tangent frame (counter-clockwise), area A_t and the linear shape functions'
//! gradients ∇φₖ = ⊥(X_{k+2} − X_{k+1})/(2A_t), ⊥(u, v) = (−v, u), the membrane's
//! virtual work is A_t·N_t : δε with δε = sym Σₖ δuₖ ⊗ ∇φₖ, so the force the face
//! exerts on its corner k is
//!
//!   Fₖ = −A_t · \[e₁ e₂\] · N_t · ∇φₖ
//!      = −A_t·((a g₁ + c g₂) e₁ + (c g₁ + b g₂) e₂),  (g₁, g₂) = ∇φₖ,
//!
//! i.e. −A_t · N_t : ∂ε/∂xₖ. Under N_t = T·I each corner is pulled towards the
//! opposite edge by T times half its length. Σₖ Fₖ = 0: a face balances itself.
//!
//! **Load.** fᵢ = −∂Π_p/∂xᵢ, the hydrostatic potential of
//! [`crate::hydrostatic`] on the target (the forward model's own
//! discretization, exact on triangles the liquid surface cuts), with
//! p = ρg·max(0, h₀ + H − x·d), h₀ the top of Ψ and H ≥ 0 the fill head.
//!
//! **Problem.** With D the bounding-box diagonal and p̂ the largest pressure on the
//! surface,
//!
//!   minimize   Σ_{i∉Ψ} tᵢ + ε/(p̂D²)·Σ_t A_t‖N_t‖²_F   (N)
//!   subject to rᵢ = Σ_{t∋i} F_{t,i}(N_t) + fᵢ  (i ∉ Ψ),
//!              (tᵢ, rᵢ) ∈ Q⁴  (tᵢ ≥ |rᵢ|),
//!              (a + b, a − b, 2c) ∈ Q³ for every face  (N_t ⪰ 0),
//!
//! a convex quadratic program over second-order cones (‖N‖²_F = a² + b² + 2c²).
//! Σ|rᵢ| (N) is the least total support force that makes the target an
//! equilibrium: it puts the unbalanced load where tension fails. The squared
//! residual Σ|rᵢ|²/aᵢ does not: it is cheapest spread thin, and on a filled sphere
//! it leaves a residual of the same size at every vertex (it lightens the whole
//! container rather than hold its top), so its map says nothing about where. The
//! small ε-term makes the stress field, and with it r, unique. Held vertices have
//! no equation: the frame supplies any reaction. It is solved with clarabel
//! (interior point, QDLDL) in units scaled by D and p̂ (forces by p̂D², resultants
//! by p̂D), where the problem reads Σ t̃ᵢ + ε·Σ Ã_t‖Ñ_t‖² with every entry of order one.
//!
//! **Output.** |rᵢ|/aᵢ (Pa) is the load per area no tension can carry at vertex i,
//! rᵢ its direction; the principal values of N_t are the tensions that carry the
//! rest.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Matrix2, Point3, Unit, Vector2, Vector3};

use super::hydrostatic::Hydrostatic;
use formwork_mesh::TriMesh;

/// Why the statics could not be solved.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StaticsError {
    /// A parameter out of range, named.
    #[error("statics: {what} = {value} is not allowed ({why})")]
    Parameter {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    /// A face with (near) zero area.
    #[error("statics: face {face} is degenerate (area {area:e} m²)")]
    DegenerateFace {
        /// Face index.
        face: usize,
        /// Its area, m².
        area: f64,
    },
    /// The conic solver did not reach a solution.
    #[error("statics: the conic solver stopped with {status} after {iterations} iterations")]
    Solver {
        /// clarabel's status.
        status: String,
        /// Interior-point iterations.
        iterations: u32,
    },
    /// The solver's answer does not satisfy the equilibrium it was given.
    #[error("statics: the solution misses equilibrium by {relative:e} of the largest load")]
    Inaccurate {
        /// max |sᵢ − (fᵢ + Σ F)| / max |fᵢ|.
        relative: f64,
    },
}

/// Tunables of the statics problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticsParams {
    /// ε, the weight of the stress term ε/(p̂D²)·Σ A_t‖N_t‖² beside Σ|rᵢ|
    /// (dimensionless; default 1e-4: small beside Σ|rᵢ|, large enough to keep the
    /// interior-point iterations few).
    pub regularization: f64,
    /// A vertex is unbalanced when |rᵢ|/aᵢ exceeds this share of its pressure
    /// (dimensionless; default 0.05).
    pub unbalanced_share: f64,
    /// The pressure a vertex is compared against is at least this share of the
    /// largest pressure on the surface, so that vertices near the liquid surface
    /// (p → 0) are not called unbalanced by noise (dimensionless; default 0.05).
    pub pressure_floor_share: f64,
    /// The interior-point method's gap and feasibility tolerances (scaled problem;
    /// default 1e-7).
    pub tolerance: f64,
}

impl Default for StaticsParams {
    fn default() -> Self {
        Self {
            regularization: 1e-4,
            unbalanced_share: 0.05,
            pressure_floor_share: 0.05,
            tolerance: 1e-7,
        }
    }
}

impl StaticsParams {
    fn validate(&self) -> Result<(), StaticsError> {
        let check = |what, value: f64, ok: bool, why| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(StaticsError::Parameter { what, value, why })
            }
        };
        check(
            "regularization",
            self.regularization,
            self.regularization > 0.0,
            "must be > 0",
        )?;
        check(
            "unbalanced_share",
            self.unbalanced_share,
            self.unbalanced_share > 0.0,
            "must be > 0",
        )?;
        check(
            "pressure_floor_share",
            self.pressure_floor_share,
            (0.0..=1.0).contains(&self.pressure_floor_share),
            "must lie in [0, 1]",
        )?;
        check(
            "tolerance",
            self.tolerance,
            self.tolerance > 0.0 && self.tolerance < 1e-2,
            "must lie in (0, 0.01)",
        )
    }
}

/// How the conic solver ended.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverReport {
    /// clarabel's status (`Solved` or `AlmostSolved`).
    pub status: String,
    /// Interior-point iterations.
    pub iterations: u32,
    /// clarabel's primal residual (scaled problem).
    pub primal_residual: f64,
    /// clarabel's dual residual (scaled problem).
    pub dual_residual: f64,
    /// max |sᵢ − (fᵢ + Σ F)| / max |fᵢ|: the solver's residual slack against the
    /// residual recomputed from its resultants.
    pub equilibrium_residual: f64,
    /// The most negative principal resultant over max |N| (≥ −tolerance: tension only).
    pub cone_violation: f64,
}

/// The statics of one hanging target.
#[derive(Clone, Debug)]
pub struct Statics {
    /// Per face its stress resultant \[a c; c b\] in its tangent frame, N/m.
    pub resultants: Vec<Matrix2<f64>>,
    /// Per vertex the unbalanced force rᵢ, N (zero on held vertices).
    pub residual: Vec<Vector3<f64>>,
    /// Per vertex the hydrostatic load fᵢ, N.
    pub load: Vec<Vector3<f64>>,
    /// Per vertex its area aᵢ (⅓ rule), m².
    pub vertex_area: Vec<f64>,
    /// Per vertex the pressure ρg·max(0, h₀ + H − x·d), Pa.
    pub pressure: Vec<f64>,
    /// Per vertex whether the frame holds it.
    pub held: Vec<bool>,
    /// The fill head H above the top of the held set, m.
    pub fill_head_m: f64,
    /// The conic solver's account.
    pub solver: SolverReport,
}

/// The summary figures of a [`Statics`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StaticsFigures {
    /// Share of the surface area at vertices whose unbalanced load |rᵢ|/aᵢ exceeds
    /// [`StaticsParams::unbalanced_share`] of max(pᵢ, floor).
    pub unbalanced_area_fraction: f64,
    /// Σ|rᵢ| / Σ|fᵢ| over the vertices the frame does not hold.
    pub unbalanced_load_fraction: f64,
    /// max |rᵢ|/aᵢ, Pa.
    pub max_unbalanced_pa: f64,
    /// The pressure floor used near the liquid surface, Pa.
    pub pressure_floor_pa: f64,
    /// The fill head H, m.
    pub fill_head_m: f64,
}

/// The load of a target hung along `up` with the frame holding `held`: the fill
/// level is the top of the held set plus the head `fill_head_m` (m), as the forward
/// model sets it.
pub fn hanging_load(
    mesh: &TriMesh,
    held: &[usize],
    up: &Unit<Vector3<f64>>,
    density: f64,
    gravity: f64,
    fill_head_m: f64,
) -> Hydrostatic {
    let rim = held
        .iter()
        .map(|&v| mesh.positions[v].coords.dot(up))
        .fold(f64::NEG_INFINITY, f64::max);
    Hydrostatic {
        density,
        gravity,
        up: up.into_inner(),
        fill_level: rim + fill_head_m,
    }
}

/// ASCII PLY of the statics map on `mesh` (m): per vertex `unbalanced_pa` (|rᵢ|/aᵢ,
/// Pa), the unbalanced force `rx ry rz` (N), the pressure `pressure_pa` (Pa) and the
/// area-weighted principal resultants `tension_max_n_m`, `tension_min_n_m` (N/m).
pub fn statics_ply(mesh: &TriMesh, statics: &Statics) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = write!(
        s,
        "ply\nformat ascii 1.0\ncomment formwork statics: target mesh, metres; fill head {} m\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         property double unbalanced_pa\nproperty double rx\nproperty double ry\nproperty double rz\n\
         property double pressure_pa\nproperty double tension_max_n_m\nproperty double tension_min_n_m\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        statics.fill_head_m,
        mesh.positions.len(),
        mesh.faces.len()
    );
    let unbalanced = statics.unbalanced_pa();
    let tensions = statics.vertex_tensions(mesh);
    for (v, p) in mesh.positions.iter().enumerate() {
        let r = statics.residual[v];
        let _ = writeln!(
            s,
            "{} {} {} {} {} {} {} {} {} {}",
            p.x,
            p.y,
            p.z,
            unbalanced[v],
            r.x,
            r.y,
            r.z,
            statics.pressure[v],
            tensions[v][0],
            tensions[v][1]
        );
    }
    for f in &mesh.faces {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    s
}

/// The tangent frame (e₁, e₂) of a triangle and its corners' coordinates in it, m.
fn tangent_frame(x: &[Point3<f64>; 3]) -> ([Vector3<f64>; 2], [Vector2<f64>; 3], f64) {
    let u = x[1] - x[0];
    let w = x[2] - x[0];
    let n = u.cross(&w);
    let twice_area = n.norm();
    let e1 = u.normalize();
    let e2 = (n / twice_area).cross(&e1);
    let local = x.map(|p| Vector2::new((p - x[0]).dot(&e1), (p - x[0]).dot(&e2)));
    ([e1, e2], local, 0.5 * twice_area)
}

/// ∂Fₖ/∂(a, b, c) of one face: for each corner k the three columns (module doc).
fn corner_force_columns(x: &[Point3<f64>; 3]) -> ([[Vector3<f64>; 3]; 3], f64) {
    let ([e1, e2], p, area) = tangent_frame(x);
    let cols = std::array::from_fn(|k| {
        let e = p[(k + 2) % 3] - p[(k + 1) % 3];
        let g = Vector2::new(-e.y, e.x) / (2.0 * area);
        [
            -e1 * (area * g.x),
            -e2 * (area * g.y),
            -(e1 * g.y + e2 * g.x) * area,
        ]
    });
    (cols, area)
}

/// The force of the resultant `n` of a face with corners `x` on each corner, N.
pub fn corner_forces(x: &[Point3<f64>; 3], n: &Matrix2<f64>) -> [Vector3<f64>; 3] {
    let (cols, _) = corner_force_columns(x);
    cols.map(|c| c[0] * n[(0, 0)] + c[1] * n[(1, 1)] + c[2] * n[(0, 1)])
}

/// Principal values (max, min) of a symmetric 2×2 resultant, N/m.
pub fn principal(n: &Matrix2<f64>) -> [f64; 2] {
    let m = 0.5 * (n[(0, 0)] + n[(1, 1)]);
    let r = (0.25 * (n[(0, 0)] - n[(1, 1)]).powi(2) + n[(0, 1)].powi(2)).sqrt();
    [m + r, m - r]
}

/// The rows of A (as (row, column, value)) that make the slack s = −A·(a, b, c) the
/// cone vector (a + b, a − b, 2c) ∈ Q³ of the resultant whose a, b, c sit in columns
/// `col`..`col + 3`, written from row `row` on: \[a c; c b\] ⪰ 0 exactly when
/// a + b ≥ √((a − b)² + 4c²).
fn tension_cone_rows(row: usize, col: usize) -> [(usize, usize, f64); 5] {
    [
        (row, col, -1.0),
        (row, col + 1, -1.0),
        (row + 1, col, -1.0),
        (row + 1, col + 1, 1.0),
        (row + 2, col + 2, -2.0),
    ]
}

/// Solves the statics of `mesh` (outward-oriented, m) under `load`, with the frame
/// holding `held`; `fill_head_m` is recorded with the result.
pub fn solve_statics(
    mesh: &TriMesh,
    held: &[usize],
    load: &Hydrostatic,
    fill_head_m: f64,
    params: &StaticsParams,
) -> Result<Statics, StaticsError> {
    params.validate()?;
    let nv = mesh.positions.len();
    let nf = mesh.faces.len();
    let diag = mesh.diag();
    for (what, value) in [
        ("density", load.density),
        ("gravity", load.gravity),
        ("fill level", load.fill_level),
        ("fill head", fill_head_m),
    ] {
        if !value.is_finite() || (what != "fill level" && value < 0.0) {
            return Err(StaticsError::Parameter {
                what,
                value,
                why: "must be finite and ≥ 0",
            });
        }
    }
    let mut is_held = vec![false; nv];
    for &v in held {
        if let Some(h) = is_held.get_mut(v) {
            *h = true;
        }
    }
    let pressure: Vec<f64> = (mesh.positions.iter())
        .map(|p| load.density * load.gravity * (load.fill_level - p.coords.dot(&load.up)).max(0.0))
        .collect();
    let mut f = vec![Vector3::zeros(); nv];
    for face in &mesh.faces {
        let x = face.map(|v| mesh.positions[v].coords);
        let (_, grad, _) = load.energy_gradient_hessian(&x, 1.0);
        for k in 0..3 {
            f[face[k]] -= grad.fixed_rows::<3>(3 * k).into_owned();
        }
    }
    let vertex_area = mesh.vertex_areas();
    let p_hat = pressure.iter().copied().fold(0.0, f64::max);

    // Free vertices get residual unknowns, numbered after the 3·nf resultants.
    let mut row_of = vec![usize::MAX; nv];
    let mut n_free = 0;
    for v in 0..nv {
        if !is_held[v] {
            row_of[v] = n_free;
            n_free += 1;
        }
    }
    let faces: Vec<([[Vector3<f64>; 3]; 3], f64)> = (0..nf)
        .map(|t| corner_force_columns(&mesh.corners(t)))
        .collect();
    for (t, (_, area)) in faces.iter().enumerate() {
        if area.is_nan() || *area <= 1e-14 * diag * diag {
            return Err(StaticsError::DegenerateFace {
                face: t,
                area: *area,
            });
        }
    }
    let solver = if p_hat > 0.0 && n_free > 0 {
        Some(solve_conic(
            mesh, &faces, &f, &row_of, n_free, diag, p_hat, params,
        )?)
    } else {
        None
    };
    let (resultants, residual_free, report) = match solver {
        Some(s) => s,
        None => (
            vec![Matrix2::zeros(); nf],
            vec![Vector3::zeros(); n_free],
            SolverReport {
                status: "Trivial".to_string(),
                iterations: 0,
                primal_residual: 0.0,
                dual_residual: 0.0,
                equilibrium_residual: 0.0,
                cone_violation: 0.0,
            },
        ),
    };
    let residual = (0..nv)
        .map(|v| {
            if is_held[v] {
                Vector3::zeros()
            } else {
                residual_free[row_of[v]]
            }
        })
        .collect();
    Ok(Statics {
        resultants,
        residual,
        load: f,
        vertex_area,
        pressure,
        held: is_held,
        fill_head_m,
        solver: report,
    })
}

type ConicSolution = (Vec<Matrix2<f64>>, Vec<Vector3<f64>>, SolverReport);

/// Builds and solves the scaled conic program (module doc), and checks its answer.
///
/// The residual is not a variable: each free vertex's cone row block is
/// (tᵢ, fᵢ + Σ F_{t,i}(N_t)) ∈ Q⁴ itself, which keeps the KKT system small.
#[allow(clippy::too_many_arguments)]
fn solve_conic(
    mesh: &TriMesh,
    faces: &[([[Vector3<f64>; 3]; 3], f64)],
    f: &[Vector3<f64>],
    row_of: &[usize],
    n_free: usize,
    diag: f64,
    p_hat: f64,
    params: &StaticsParams,
) -> Result<ConicSolution, StaticsError> {
    let nf = faces.len();
    let n_res = 3 * nf;
    let (force_unit, area_unit) = (p_hat * diag * diag, diag * diag);
    // The operator columns scale like A·∇φ, i.e. by D; in scaled units divide by D.
    let col_unit = diag;

    // Columns: 3·nf resultants, then n_free bounds tᵢ ≥ |rᵢ|.
    let n = n_res + n_free;
    // P: 2ε·Ã_t·(1, 1, 2) on (a, b, c); q: 1 on every tᵢ.
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for (t, (_, area)) in faces.iter().enumerate() {
        let w = 2.0 * params.regularization * area / area_unit;
        for (k, s) in [1.0, 1.0, 2.0].into_iter().enumerate() {
            pi.push(3 * t + k);
            pj.push(3 * t + k);
            pv.push(w * s);
        }
    }
    let p_mat = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
    let mut q = vec![0.0; n];
    q[n_res..].fill(1.0);

    // Rows: 4 per free vertex for (tᵢ, rᵢ) ∈ Q⁴, then 3 per face for N_t ⪰ 0.
    let cone_row = 4 * n_free;
    let m = cone_row + 3 * nf;
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = vec![0.0; m];
    for (v, &r) in row_of.iter().enumerate() {
        if r != usize::MAX {
            ai.push(4 * r);
            aj.push(n_res + r);
            av.push(-1.0);
            for k in 0..3 {
                b[4 * r + 1 + k] = f[v][k] / force_unit;
            }
        }
    }
    for (t, (cols, _)) in faces.iter().enumerate() {
        for (corner, &v) in mesh.faces[t].iter().enumerate() {
            let r = row_of[v];
            if r == usize::MAX {
                continue;
            }
            for (k, col) in cols[corner].iter().enumerate() {
                for d in 0..3 {
                    ai.push(4 * r + 1 + d);
                    aj.push(3 * t + k);
                    av.push(-col[d] / col_unit);
                }
            }
        }
        for (i, j, val) in tension_cone_rows(cone_row + 3 * t, 3 * t) {
            ai.push(i);
            aj.push(j);
            av.push(val);
        }
    }
    let a_mat = CscMatrix::new_from_triplets(m, n, ai, aj, av);
    let mut cones = vec![SupportedConeT::SecondOrderConeT(4); n_free];
    cones.extend(std::iter::repeat_n(SupportedConeT::SecondOrderConeT(3), nf));
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: params.tolerance,
        tol_gap_rel: params.tolerance,
        tol_feas: params.tolerance,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings).map_err(|e| {
        StaticsError::Solver {
            status: e.to_string(),
            iterations: 0,
        }
    })?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(
        sol.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return Err(StaticsError::Solver {
            status: format!("{:?}", sol.status),
            iterations: sol.iterations,
        });
    }
    let res_unit = p_hat * diag;
    let resultants: Vec<Matrix2<f64>> = (0..nf)
        .map(|t| {
            let (a, bb, c) = (sol.x[3 * t], sol.x[3 * t + 1], sol.x[3 * t + 2]);
            Matrix2::new(a, c, c, bb) * res_unit
        })
        .collect();

    // The residual recomputed in SI from the resultants, against the solver's slack.
    let mut residual = vec![Vector3::zeros(); n_free];
    for (v, &r) in row_of.iter().enumerate() {
        if r != usize::MAX {
            residual[r] = f[v];
        }
    }
    for (t, (cols, _)) in faces.iter().enumerate() {
        let nt = &resultants[t];
        for (corner, &v) in mesh.faces[t].iter().enumerate() {
            let r = row_of[v];
            if r != usize::MAX {
                let c = &cols[corner];
                residual[r] += c[0] * nt[(0, 0)] + c[1] * nt[(1, 1)] + c[2] * nt[(0, 1)];
            }
        }
    }
    let f_max = f
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let equilibrium_residual = (0..n_free)
        .map(|r| {
            let slack = Vector3::from_fn(|k, _| sol.s[4 * r + 1 + k] * force_unit);
            (slack - residual[r]).norm()
        })
        .fold(0.0, f64::max)
        / f_max;
    let n_max = (resultants.iter())
        .map(|n| principal(n)[0].abs().max(principal(n)[1].abs()))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let cone_violation = resultants
        .iter()
        .map(|n| principal(n)[1].min(0.0))
        .fold(0.0, f64::min)
        / n_max;
    if equilibrium_residual > 1e-5 {
        return Err(StaticsError::Inaccurate {
            relative: equilibrium_residual,
        });
    }
    let report = SolverReport {
        status: format!("{:?}", sol.status),
        iterations: sol.iterations,
        primal_residual: sol.r_prim,
        dual_residual: sol.r_dual,
        equilibrium_residual,
        cone_violation,
    };
    Ok((resultants, residual, report))
}

impl Statics {
    /// |rᵢ|/aᵢ per vertex, Pa.
    pub fn unbalanced_pa(&self) -> Vec<f64> {
        (self.residual.iter().zip(&self.vertex_area))
            .map(|(r, a)| r.norm() / a)
            .collect()
    }

    /// Per vertex the area-weighted mean of its faces' principal resultants
    /// (max, min), N/m.
    pub fn vertex_tensions(&self, mesh: &TriMesh) -> Vec<[f64; 2]> {
        let mut sum = vec![[0.0; 2]; mesh.positions.len()];
        let mut weight = vec![0.0; mesh.positions.len()];
        for (t, face) in mesh.faces.iter().enumerate() {
            let [hi, lo] = principal(&self.resultants[t]);
            let a = mesh.face_area(t);
            for &v in face {
                sum[v][0] += a * hi;
                sum[v][1] += a * lo;
                weight[v] += a;
            }
        }
        (sum.into_iter().zip(weight))
            .map(|(s, w)| {
                if w > 0.0 {
                    [s[0] / w, s[1] / w]
                } else {
                    [0.0; 2]
                }
            })
            .collect()
    }

    /// The pressure below which a vertex is compared against the floor
    /// (`pressure_floor_share` of the largest pressure), Pa.
    pub fn pressure_floor(&self, params: &StaticsParams) -> f64 {
        params.pressure_floor_share * self.pressure.iter().copied().fold(0.0, f64::max)
    }

    /// Per vertex whether it is unbalanced: |rᵢ|/aᵢ > share · max(pᵢ, floor).
    pub fn unbalanced(&self, params: &StaticsParams) -> Vec<bool> {
        let floor = self.pressure_floor(params);
        (self.unbalanced_pa().into_iter().zip(&self.pressure))
            .map(|(u, &p)| u > params.unbalanced_share * p.max(floor))
            .collect()
    }

    /// The summary figures.
    pub fn figures(&self, params: &StaticsParams) -> StaticsFigures {
        let total_area: f64 = self.vertex_area.iter().sum();
        let flagged = self.unbalanced(params);
        let unbalanced_area: f64 = (flagged.iter().zip(&self.vertex_area))
            .filter(|(u, _)| **u)
            .map(|(_, a)| a)
            .sum();
        let free = || (0..self.held.len()).filter(|&v| !self.held[v]);
        let r_sum: f64 = free().map(|v| self.residual[v].norm()).sum();
        let f_sum: f64 = free().map(|v| self.load[v].norm()).sum();
        StaticsFigures {
            unbalanced_area_fraction: if total_area > 0.0 {
                unbalanced_area / total_area
            } else {
                0.0
            },
            unbalanced_load_fraction: if f_sum > 0.0 { r_sum / f_sum } else { 0.0 },
            max_unbalanced_pa: self.unbalanced_pa().into_iter().fold(0.0, f64::max),
            pressure_floor_pa: self.pressure_floor(params),
            fill_head_m: self.fill_head_m,
        }
    }
}

#[cfg(test)]
mod tests;
