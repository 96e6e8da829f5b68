//! The total energy Π(x̄) = Σ membrane + bending + load + strings + cables + planes, its
//! gradient over all vertices and its sparse Hessian over the free vertices.
//!
//! Bending ([`super::bending`]) joins the membrane when the model enables it.
//! Only the load (hydrostatic fill or pressure) is scaled by the continuation
//! factor `load`; supports and membrane are always at full strength.

use nalgebra::{Point3, Vector3};

use super::bending::Bending;
use super::membrane::subtract_geometric;
use super::model::{Load, Model};
use super::sparse::{element_pairs, element_slots, scatter, SlotTable, SymmetricCsc};

/// Which Hessian to assemble.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HessianKind {
    /// The exact second derivative of Π.
    Exact,
    /// Membrane geometric stiffness from tensile stress only (positive
    /// semi-definite membrane part), for Newton steps.
    Projected,
}

/// Π split by term, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyTerms {
    /// Membrane strain energy.
    pub membrane: f64,
    /// Load potential (hydrostatic or pressure), at the given load factor.
    pub load: f64,
    /// Strings.
    pub strings: f64,
    /// Cables.
    pub cables: f64,
    /// Planes.
    pub planes: f64,
    /// Bending ([`super::bending`]; 0 when off).
    pub bending: f64,
}

impl EnergyTerms {
    /// Total Π, J.
    pub fn total(&self) -> f64 {
        self.membrane + self.load + self.strings + self.cables + self.planes + self.bending
    }
}

/// Energy and per-vertex gradient of one state.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Energy by term, J.
    pub terms: EnergyTerms,
    /// ∂Π/∂x̄ᵥ for every vertex (fixed ones included: there it is the reaction
    /// the suspension exerts), N.
    pub gradient: Vec<Vector3<f64>>,
    /// Σᵥ |external force on v| (load and supports), N: the scale of the residual.
    pub external_force: f64,
}

/// Sparsity pattern and assembly tables of one model (built once).
#[derive(Clone, Debug)]
pub struct Assembler {
    /// `block[v]`: index of vertex v among the free vertices.
    pub block: Vec<Option<usize>>,
    /// The Hessian over the free degrees of freedom (3 per free vertex).
    pub hessian: SymmetricCsc,
    /// The projected Hessian on the same pattern, filled by
    /// [`Assembler::evaluate_pair`] (which puts the exact one in `hessian`).
    pub projected: SymmetricCsc,
    tri_slots: SlotTable,
    string_slots: SlotTable,
    cable_slots: SlotTable,
    vertex_slots: SlotTable,
    /// The bending Hessian on the pattern (constant; empty when bending is off).
    bending_values: Vec<f64>,
}

fn corners(x: &[Point3<f64>], f: &[usize; 3]) -> [Vector3<f64>; 3] {
    f.map(|v| x[v].coords)
}

impl Assembler {
    /// Builds the pattern of `model`'s Hessian and its element slot tables.
    pub fn new(model: &Model) -> Self {
        let mut block = vec![None; model.n_vertices];
        let mut free = 0;
        for (v, b) in block.iter_mut().enumerate() {
            if !model.fixed[v] {
                *b = Some(free);
                free += 1;
            }
        }
        let mut pairs = Vec::with_capacity(3 * model.faces.len());
        for f in &model.faces {
            element_pairs(&block, f, &mut pairs);
        }
        let string_vertices: Vec<Vec<usize>> = model
            .strings
            .iter()
            .map(|s| s.attachment.iter().map(|a| a.0).collect())
            .collect();
        for vs in string_vertices
            .iter()
            .chain(model.cables.iter().map(|c| &c.vertices))
        {
            element_pairs(&block, vs, &mut pairs);
        }
        let stencils = model.bending.as_ref().map_or(&[][..], |b| &b.stencils[..]);
        for s in stencils {
            element_pairs(&block, &s.vertices, &mut pairs);
        }
        let hessian = SymmetricCsc::from_block_pattern(free, &mut pairs);
        let tri_slots = SlotTable::new(
            model
                .faces
                .iter()
                .map(|f| element_slots(&hessian, &block, f)),
        );
        let string_slots = SlotTable::new(
            string_vertices
                .iter()
                .map(|vs| element_slots(&hessian, &block, vs)),
        );
        let cable_slots = SlotTable::new(
            model
                .cables
                .iter()
                .map(|c| element_slots(&hessian, &block, &c.vertices)),
        );
        let vertex_slots =
            SlotTable::new((0..model.n_vertices).map(|v| element_slots(&hessian, &block, &[v])));
        let mut bending_values = Vec::new();
        if !stencils.is_empty() {
            bending_values = vec![0.0; hessian.nnz()];
            for s in stencils {
                let slots = element_slots(&hessian, &block, &s.vertices);
                scatter(&mut bending_values, &slots, |i, j| {
                    Bending::element_entry(s, i, j)
                });
            }
        }
        Self {
            block,
            projected: hessian.clone(),
            hessian,
            tri_slots,
            string_slots,
            cable_slots,
            vertex_slots,
            bending_values,
        }
    }

    /// Number of free degrees of freedom.
    pub fn n_free(&self) -> usize {
        self.hessian.n
    }

    /// The free components of a per-vertex field, in Hessian order.
    pub fn gather(&self, field: &[Vector3<f64>]) -> Vec<f64> {
        let mut out = vec![0.0; self.n_free()];
        for (v, b) in self.block.iter().enumerate() {
            if let Some(b) = b {
                out[3 * b..3 * b + 3].copy_from_slice(field[v].as_slice());
            }
        }
        out
    }

    /// x̄ + α·Δ, with Δ over the free degrees of freedom.
    pub fn step(&self, x: &[Point3<f64>], delta: &[f64], alpha: f64) -> Vec<Point3<f64>> {
        let mut out = x.to_vec();
        for (v, b) in self.block.iter().enumerate() {
            if let Some(b) = b {
                out[v] += Vector3::new(delta[3 * b], delta[3 * b + 1], delta[3 * b + 2]) * alpha;
            }
        }
        out
    }

    /// Energy terms only (for the line search), J.
    pub fn energy(&self, model: &Model, x: &[Point3<f64>], load: f64) -> EnergyTerms {
        self.energy_terms(model, x, load, None)
    }

    /// [`Assembler::energy`], recording each triangle's tension angle (rad,
    /// None unless wrinkled) into `angles` for [`Assembler::evaluate_at`] at
    /// the same state.
    pub fn energy_recording(
        &self,
        model: &Model,
        x: &[Point3<f64>],
        load: f64,
        angles: &mut Vec<Option<f64>>,
    ) -> EnergyTerms {
        self.energy_terms(model, x, load, Some(angles))
    }

    fn energy_terms(
        &self,
        model: &Model,
        x: &[Point3<f64>],
        load: f64,
        mut angles: Option<&mut Vec<Option<f64>>>,
    ) -> EnergyTerms {
        let mut t = EnergyTerms::default();
        if let Some(a) = angles.as_deref_mut() {
            a.clear();
        }
        for (f, e) in model.faces.iter().zip(&model.membrane) {
            let c = corners(x, f);
            let (w, angle) = e.energy_and_angle(&c);
            t.membrane += w;
            if let Some(a) = angles.as_deref_mut() {
                a.push(angle);
            }
            t.load += match &model.load {
                Load::None => 0.0,
                Load::Hydrostatic(h) => h.energy(&c, load),
                Load::Pressure(p) => {
                    -p.pressure_pa * load * super::hydrostatic::Pressure::cone_volume(&c)
                }
            };
        }
        t.strings = model.strings.iter().map(|s| s.evaluate(x).0 .0).sum();
        t.cables = model.cables.iter().map(|c| c.evaluate(x).0 .0).sum();
        t.planes = model
            .planes
            .iter()
            .map(|p| {
                x.iter()
                    .enumerate()
                    .filter(|(v, _)| p.touches(*v))
                    .map(|(_, xi)| p.vertex(&xi.coords).0)
                    .sum::<f64>()
            })
            .sum();
        t.bending = model.bending.as_ref().map_or(0.0, |b| b.energy(x));
        t
    }

    /// Energy, gradient and (when `hessian` is given) the Hessian into
    /// `self.hessian`, at load factor `load`.
    pub fn evaluate(
        &mut self,
        model: &Model,
        x: &[Point3<f64>],
        load: f64,
        hessian: Option<HessianKind>,
    ) -> Evaluation {
        self.assemble(model, x, load, hessian, false, &[])
    }

    /// [`Assembler::evaluate`] with the tension angles that
    /// [`Assembler::energy_recording`] found at this very state `x` (one per
    /// triangle; the same result without searching them again).
    pub fn evaluate_at(
        &mut self,
        model: &Model,
        x: &[Point3<f64>],
        load: f64,
        hessian: Option<HessianKind>,
        angles: &[Option<f64>],
    ) -> Evaluation {
        self.assemble(model, x, load, hessian, false, angles)
    }

    /// Energy, gradient, the exact Hessian into `self.hessian` and the
    /// projected one into `self.projected`, in one pass: they differ only in
    /// the compressive geometric stiffness of StVK triangles.
    pub fn evaluate_pair(&mut self, model: &Model, x: &[Point3<f64>], load: f64) -> Evaluation {
        self.assemble(model, x, load, Some(HessianKind::Exact), true, &[])
    }

    /// The evaluation at `x`; `angles` (empty, or one per triangle) are the
    /// tension angles known at `x`.
    fn assemble(
        &mut self,
        model: &Model,
        x: &[Point3<f64>],
        load: f64,
        hessian: Option<HessianKind>,
        pair: bool,
        angles: &[Option<f64>],
    ) -> Evaluation {
        let n = model.n_vertices;
        let mut grad = vec![Vector3::zeros(); n];
        let mut ext = vec![Vector3::zeros(); n];
        let mut terms = EnergyTerms::default();
        let values = &mut self.hessian.values;
        values.iter_mut().for_each(|v| *v = 0.0);
        let projected = hessian == Some(HessianKind::Projected);
        let mut corrections = Vec::new();
        for (t, (f, e)) in model.faces.iter().zip(&model.membrane).enumerate() {
            let c = corners(x, f);
            let angle = angles.get(t).copied().flatten();
            let (we, g, mut h, compressive) = e.energy_gradient_hessian_at(&c, angle);
            if let Some(gneg) = compressive {
                if projected {
                    subtract_geometric(&mut h, &gneg);
                } else if pair {
                    corrections.push((t, gneg));
                }
            }
            terms.membrane += we;
            for (i, &v) in f.iter().enumerate() {
                grad[v] += g.fixed_rows::<3>(3 * i);
            }
            let lg = match &model.load {
                Load::None => None,
                Load::Hydrostatic(hy) => Some(hy.energy_gradient_hessian(&c, load)),
                Load::Pressure(p) => Some(p.energy_gradient_hessian(&c, load)),
            };
            if let Some((wl, gl, hl)) = lg {
                terms.load += wl;
                let area_load = match &model.load {
                    Load::Pressure(p) => Some(p.nodal_load(&c, load)),
                    _ => None,
                };
                for (i, &v) in f.iter().enumerate() {
                    match area_load {
                        // At a held vertex of an open mesh the cone-volume
                        // gradient carries the cone's fictitious flanks: its
                        // reaction takes the true nodal load −p·a_t/6 instead
                        // (equal on closed fans, so free vertices keep theirs).
                        Some(a) if model.fixed[v] => ext[v] -= a,
                        _ => ext[v] += gl.fixed_rows::<3>(3 * i),
                    }
                }
                h += hl;
            }
            if hessian.is_some() {
                scatter(values, self.tri_slots.get(t), |i, j| h[(i, j)]);
            }
        }
        for (k, s) in model.strings.iter().enumerate() {
            let ((we, g, h), _) = s.evaluate(x);
            terms.strings += we;
            for (a, &(v, _)) in s.attachment.iter().enumerate() {
                ext[v] += g.fixed_rows::<3>(3 * a);
            }
            if hessian.is_some() {
                scatter(values, self.string_slots.get(k), |i, j| h[(i, j)]);
            }
        }
        for (k, c) in model.cables.iter().enumerate() {
            let ((we, g, h), _) = c.evaluate(x);
            terms.cables += we;
            for (a, &v) in c.vertices.iter().enumerate() {
                ext[v] += g.fixed_rows::<3>(3 * a);
            }
            if hessian.is_some() {
                scatter(values, self.cable_slots.get(k), |i, j| h[(i, j)]);
            }
        }
        for p in &model.planes {
            for (v, xv) in x.iter().enumerate().filter(|(v, _)| p.touches(*v)) {
                let (we, g, h) = p.vertex(&xv.coords);
                if we == 0.0 {
                    continue;
                }
                terms.planes += we;
                ext[v] += g;
                if hessian.is_some() {
                    scatter(values, self.vertex_slots.get(v), |i, j| h[(i, j)]);
                }
            }
        }
        if let Some(b) = &model.bending {
            terms.bending = b.add_gradient(x, &mut grad);
            if hessian.is_some() {
                for (v, bv) in values.iter_mut().zip(&self.bending_values) {
                    *v += bv;
                }
            }
        }
        if pair {
            self.projected.values.copy_from_slice(&self.hessian.values);
            for (t, gneg) in &corrections {
                let slots = self.tri_slots.get(*t);
                let minus = -gneg;
                scatter(&mut self.projected.values, slots, |i, j| {
                    if i % 3 == j % 3 {
                        minus[(i / 3, j / 3)]
                    } else {
                        0.0
                    }
                });
            }
        }
        let mut external_force = 0.0;
        for (g, e) in grad.iter_mut().zip(&ext) {
            *g += e;
            external_force += e.norm();
        }
        Evaluation {
            terms,
            gradient: grad,
            external_force,
        }
    }
}
