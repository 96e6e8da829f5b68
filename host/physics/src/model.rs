//! The physical model of one cast: membrane triangles with their rest shapes,
//! the load, the supports and the suspension (fixed vertices), validated once.

mod vertex_sets;

pub use vertex_sets::{boundary_vertices, top_vertices};

use nalgebra::{Point3, Vector2, Vector3};

use super::bending::Bending;
use super::hydrostatic::{Hydrostatic, Pressure};
use super::material::Material;
use super::membrane::MembraneElement;
use super::supports::{Cable, PlaneSupport, StringSupport};
use super::tension_field::{Law, MembraneModel, Regime};
use super::PhysicsError;

/// The load acting on the membrane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Load {
    /// No load (supports only).
    None,
    /// Uniform pressure on the outward side.
    Pressure(Pressure),
    /// Hydrostatic fill.
    Hydrostatic(Hydrostatic),
}

/// Everything the total energy Π(x̄) depends on except the deformed positions.
#[derive(Clone, Debug)]
pub struct Model {
    /// Number of vertices of the deformed mesh.
    pub n_vertices: usize,
    /// Triangles (vertex indices), counter-clockwise seen from outside.
    pub faces: Vec<[usize; 3]>,
    /// Per-triangle rest data, aligned with `faces`.
    pub membrane: Vec<MembraneElement>,
    /// Per-triangle rest corners in the panel frame (m, x = warp).
    pub rest: Vec<[Vector2<f64>; 3]>,
    /// The material every triangle is made of.
    pub material: Material,
    /// The membrane law of every triangle (set with
    /// [`Model::set_membrane_model`]).
    pub membrane_model: MembraneModel,
    /// The load.
    pub load: Load,
    /// Strings from the frame.
    pub strings: Vec<StringSupport>,
    /// Cables along vertex loops.
    pub cables: Vec<Cable>,
    /// One-sided planes.
    pub planes: Vec<PlaneSupport>,
    /// `fixed[v]`: vertex v is held at its given position (suspension).
    pub fixed: Vec<bool>,
    /// The bending energy, when enabled (set with [`Model::set_bending`]
    /// before building a solver: it adds Hessian couplings).
    pub bending: Option<Bending>,
}

fn finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_finite())
}

impl Model {
    /// A model with the membrane only, no load, no supports, and `fixed` held.
    ///
    /// `rest[t]` are triangle t's corners in its panel (m, x = warp). Errors on
    /// out-of-range indices, degenerate or non-finite rest triangles, and on a
    /// fixed set that leaves a rigid motion free (fewer than three non-collinear
    /// vertices, checked against `positions`).
    pub fn new(
        positions: &[Point3<f64>],
        faces: Vec<[usize; 3]>,
        rest: Vec<[Vector2<f64>; 3]>,
        material: &Material,
        fixed: &[usize],
    ) -> Result<Self, PhysicsError> {
        let m = Self::build(positions, faces, rest, material, fixed)?;
        let held: Vec<Vector3<f64>> = (0..m.n_vertices)
            .filter(|&v| m.fixed[v])
            .map(|v| positions[v].coords)
            .collect();
        if !spans_a_plane(&held) {
            return Err(PhysicsError::RigidMotionFree { fixed: held.len() });
        }
        Ok(m)
    }

    /// A free-floating closed membrane (an inflatable under pressure) with no
    /// fixed vertex. Its energy is invariant to the six rigid motions, so the
    /// Hessian is singular along them: the solver's diagonal shift regularizes
    /// those modes (the gradient has no component along them), and no
    /// factorization is kept for adjoint solves.
    pub fn new_floating(
        positions: &[Point3<f64>],
        faces: Vec<[usize; 3]>,
        rest: Vec<[Vector2<f64>; 3]>,
        material: &Material,
    ) -> Result<Self, PhysicsError> {
        Self::build(positions, faces, rest, material, &[])
    }

    fn build(
        positions: &[Point3<f64>],
        faces: Vec<[usize; 3]>,
        rest: Vec<[Vector2<f64>; 3]>,
        material: &Material,
        fixed: &[usize],
    ) -> Result<Self, PhysicsError> {
        material.validate()?;
        let n = positions.len();
        check_positions(positions, n)?;
        if rest.len() != faces.len() {
            return Err(PhysicsError::RestCount {
                faces: faces.len(),
                rest: rest.len(),
            });
        }
        let law = Law::new(MembraneModel::default(), material.stiffness());
        let mut membrane = Vec::with_capacity(faces.len());
        for (t, (f, r)) in faces.iter().zip(&rest).enumerate() {
            for &v in f {
                if v >= n {
                    return Err(PhysicsError::VertexIndex {
                        what: format!("face {t}"),
                        index: v,
                        n,
                    });
                }
            }
            membrane.push(MembraneElement::new(t, *r, law, material.thickness_m)?);
        }
        let mut fix = vec![false; n];
        for &v in fixed {
            if v >= n {
                return Err(PhysicsError::VertexIndex {
                    what: "fixed set".into(),
                    index: v,
                    n,
                });
            }
            fix[v] = true;
        }
        Ok(Self {
            n_vertices: n,
            faces,
            membrane,
            rest,
            material: material.clone(),
            membrane_model: law.model,
            load: Load::None,
            strings: Vec::new(),
            cables: Vec::new(),
            planes: Vec::new(),
            fixed: fix,
            bending: None,
        })
    }

    /// Enables the bending energy of [`super::bending`] with stiffness
    /// `stiffness_n_m` (N·m), its hinge angles and areas frozen at `reference`
    /// (m, one position per vertex: the shape the solution stays close to);
    /// `None` or 0 disables it.
    pub fn set_bending(
        &mut self,
        reference: &[Point3<f64>],
        stiffness_n_m: Option<f64>,
    ) -> Result<(), PhysicsError> {
        self.bending = match stiffness_n_m {
            Some(d) if d != 0.0 => {
                check_positions(reference, self.n_vertices)?;
                Some(Bending::new(reference, &self.faces, d)?)
            }
            _ => None,
        };
        Ok(())
    }

    /// Switches every triangle to the membrane law `model`.
    pub fn set_membrane_model(&mut self, model: MembraneModel) {
        let law = self.law_for(model);
        self.membrane_model = model;
        for e in &mut self.membrane {
            e.law = law;
        }
    }

    /// The constitutive law of this model's material under `model`.
    pub fn law_for(&self, model: MembraneModel) -> Law {
        Law::new(model, self.material.stiffness())
    }

    /// Sets the load after checking its constants.
    pub fn set_load(&mut self, load: Load) -> Result<(), PhysicsError> {
        match load {
            Load::None => {}
            Load::Pressure(p) => {
                if !p.pressure_pa.is_finite() {
                    return Err(PhysicsError::NonFinite {
                        what: "pressure_pa".into(),
                    });
                }
            }
            Load::Hydrostatic(h) => {
                let ok = h.density.is_finite()
                    && h.density > 0.0
                    && h.gravity.is_finite()
                    && h.gravity > 0.0;
                if !ok
                    || !h.fill_level.is_finite()
                    || !finite(&h.up)
                    || (h.up.norm() - 1.0).abs() > 1e-9
                {
                    return Err(PhysicsError::BadLoad(format!(
                        "hydrostatic load needs density > 0, gravity > 0, a finite fill level and a unit up vector (got {h:?})"
                    )));
                }
            }
        }
        self.load = load;
        Ok(())
    }

    /// Adds a string after checking its vertices, weights and cord constants.
    pub fn add_string(&mut self, s: StringSupport) -> Result<(), PhysicsError> {
        let what = format!("string {}", self.strings.len());
        let wsum: f64 = s.attachment.iter().map(|a| a.1).sum();
        for &(v, w) in &s.attachment {
            self.check_vertex(&what, v)?;
            if !w.is_finite() {
                return Err(PhysicsError::NonFinite { what });
            }
        }
        if s.attachment.is_empty() || (wsum - 1.0).abs() > 1e-9 || !finite(&s.anchor) {
            return Err(PhysicsError::BadSupport(format!(
                "{what}: attachment weights must sum to 1 and the anchor be finite"
            )));
        }
        cord(&what, s.rest_length_m, s.ea_n)?;
        self.strings.push(s);
        Ok(())
    }

    /// Adds a cable after checking its loop and cord constants.
    pub fn add_cable(&mut self, c: Cable) -> Result<(), PhysicsError> {
        let what = format!("cable {}", self.cables.len());
        if c.vertices.len() < 3 {
            return Err(PhysicsError::BadSupport(format!(
                "{what}: a loop needs at least 3 vertices"
            )));
        }
        for &v in &c.vertices {
            self.check_vertex(&what, v)?;
        }
        cord(&what, c.rest_length_m, c.ea_n)?;
        self.cables.push(c);
        Ok(())
    }

    /// Adds a plane after checking its point, unit normal, stiffness and contact
    /// vertices (sorted here so that membership is a binary search).
    pub fn add_plane(&mut self, mut p: PlaneSupport) -> Result<(), PhysicsError> {
        let what = format!("plane {}", self.planes.len());
        if let Some(c) = p.contact.as_mut() {
            c.sort_unstable();
            c.dedup();
            for &v in c.iter() {
                self.check_vertex(&what, v)?;
            }
        }
        let ok = finite(&p.origin) && finite(&p.normal) && (p.normal.norm() - 1.0).abs() < 1e-9;
        if !(ok && p.stiffness_n_per_m.is_finite() && p.stiffness_n_per_m > 0.0) {
            return Err(PhysicsError::BadSupport(format!(
                "{what}: needs a finite point, a unit normal and a positive stiffness"
            )));
        }
        self.planes.push(p);
        Ok(())
    }

    fn check_vertex(&self, what: &str, v: usize) -> Result<(), PhysicsError> {
        if v >= self.n_vertices {
            return Err(PhysicsError::VertexIndex {
                what: what.to_string(),
                index: v,
                n: self.n_vertices,
            });
        }
        Ok(())
    }

    /// Checks a deformed state: one finite position per vertex.
    pub fn check_state(&self, x: &[Point3<f64>]) -> Result<(), PhysicsError> {
        check_positions(x, self.n_vertices)
    }

    /// Enclosed volume Σ x̄₁·(x̄₂×x̄₃)/6 of the (closed, outward) mesh, m³.
    pub fn volume(&self, x: &[Point3<f64>]) -> f64 {
        self.faces
            .iter()
            .map(|f| Pressure::cone_volume(&f.map(|v| x[v].coords)))
            .sum()
    }

    /// The tension-field regime (taut, wrinkled, slack) of every triangle at
    /// `x`, under either membrane model.
    pub fn regimes(&self, x: &[Point3<f64>]) -> Vec<Regime> {
        self.faces
            .iter()
            .zip(&self.membrane)
            .map(|(f, e)| e.regime(&f.map(|v| x[v].coords)))
            .collect()
    }

    /// Share of the rest area (0..1) that is not taut at `x` — wrinkled or
    /// slack, i.e. where StVK would carry compression.
    pub fn not_taut_area_fraction(&self, x: &[Point3<f64>]) -> f64 {
        let (mut loose, mut total) = (0.0, 0.0);
        for (r, e) in self.regimes(x).iter().zip(&self.membrane) {
            total += e.volume;
            if *r != Regime::Taut {
                loose += e.volume;
            }
        }
        if total > 0.0 {
            loose / total
        } else {
            0.0
        }
    }

    /// The larger principal membrane tension of every triangle, N/m
    /// ([`MembraneElement::principal_tension`]).
    pub fn principal_tensions(&self, x: &[Point3<f64>]) -> Vec<f64> {
        self.faces
            .iter()
            .zip(&self.membrane)
            .map(|(f, e)| e.principal_tension(&f.map(|v| x[v].coords)))
            .collect()
    }

    /// Principal stretches (λ₁ ≥ λ₂) of every triangle, dimensionless.
    pub fn principal_stretches(&self, x: &[Point3<f64>]) -> Vec<[f64; 2]> {
        self.faces
            .iter()
            .zip(&self.membrane)
            .map(|(f, e)| e.principal_stretches(&f.map(|v| x[v].coords)))
            .collect()
    }
}

fn cord(what: &str, rest: f64, ea: f64) -> Result<(), PhysicsError> {
    if rest.is_finite() && rest > 0.0 && ea.is_finite() && ea > 0.0 {
        Ok(())
    } else {
        Err(PhysicsError::BadSupport(format!(
            "{what}: rest length ({rest} m) and EA ({ea} N) must be positive"
        )))
    }
}

fn check_positions(x: &[Point3<f64>], n: usize) -> Result<(), PhysicsError> {
    if x.len() != n {
        return Err(PhysicsError::StateLength {
            expected: n,
            got: x.len(),
        });
    }
    if let Some(v) = x.iter().position(|p| !finite(&p.coords)) {
        return Err(PhysicsError::NonFinite {
            what: format!("position of vertex {v}"),
        });
    }
    Ok(())
}

/// Whether the points contain three that are not collinear (relative to their
/// spread), i.e. holding them removes every rigid motion.
fn spans_a_plane(p: &[Vector3<f64>]) -> bool {
    let Some(a) = p.first() else { return false };
    let Some(b) = p
        .iter()
        .max_by(|u, v| (*u - a).norm().total_cmp(&(*v - a).norm()))
    else {
        return false;
    };
    let ab = b - a;
    let scale = ab.norm_squared();
    scale > 0.0 && p.iter().any(|c| ab.cross(&(c - a)).norm() > 1e-9 * scale)
}
