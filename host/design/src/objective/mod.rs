//! The design objective of paper Eq. 9,
//!
//!   O(x̄, X; d) = w_d M̃_d + w_p M_p + w_l M̃_l + w_s M̃_s + w_e M̃_e,
//!
//! as a function of the deformed positions x̄ (one per target vertex, m), the panel
//! coordinates X (m) and the orientation d, with its gradients ∂O/∂x̄, ∂O/∂X and ∂O/∂d
//! — what the adjoint step needs.
//!
//! **Scale-free weights.** The paper's terms are raw sums in metres and its default
//! weights (0.005, 0.05, 1, 0.03, 0.005) were tuned on models whose bounding-box
//! diagonal D is 0.5–1 m (its Table 1). Every length-squared term is therefore measured
//! in units of the target's own diagonal: M̃ = M / D² for M_d, M_l, M_s and M_e (M_p is
//! already dimensionless). At D = 1 m the terms are the paper's; scaling the whole
//! problem (target, x̄, X) by any factor leaves O unchanged, so the same weights mean the
//! same balance for a 0.3 m and a 3 m model. The sums themselves are the paper's, per
//! vertex, per edge and per seam, so the balance is the paper's at a working resolution
//! like its own (a few thousand vertices).

pub mod deviation;
pub mod layout;
pub mod seams;
pub mod span;
pub mod suspension;

use crate::stability::suspension_set;
use deviation::DeviationTarget;
use formwork_mesh::TriMesh;
use nalgebra::{Point2, Point3, Unit, Vector2, Vector3};
pub use seams::Seam;

/// Term weights of Eq. 9, dimensionless (the terms are normalized, see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// w_d, shape deviation. Default 0.005.
    pub deviation: f64,
    /// w_p, suspension stability. Default 0.05.
    pub stability: f64,
    /// w_l, seam length mismatch. Default 1.
    pub seam_length: f64,
    /// w_s, seam smoothness. Default 0.03.
    pub seam_smoothness: f64,
    /// w_e, local-span similarity. Default 0.005.
    pub span: f64,
    /// Not a weight: the exponent p ≥ 2 of the deviation term's power mean
    /// ([`deviation`] module doc), dimensionless. Default 2, Eq. 4 itself;
    /// larger p weighs the worst vertices more.
    pub deviation_power: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            deviation: 0.005,
            stability: 0.05,
            seam_length: 1.0,
            seam_smoothness: 0.03,
            span: 0.005,
            deviation_power: 2.0,
        }
    }
}

/// The five terms, normalized (M̃ = M/D² for the length-squared ones) and unweighted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms {
    /// M̃_d.
    pub deviation: f64,
    /// M_p.
    pub stability: f64,
    /// M̃_l.
    pub seam_length: f64,
    /// M̃_s.
    pub seam_smoothness: f64,
    /// M̃_e.
    pub span: f64,
}

/// The hanging orientation the objective is evaluated for.
#[derive(Clone, Debug, PartialEq)]
pub struct Orientation {
    /// d, up during the cast (unit vector, model frame).
    pub up: Unit<Vector3<f64>>,
    /// The suspension set Ψ: vertices held by the frame.
    pub suspended: Vec<usize>,
}

impl Orientation {
    /// The orientation `up` with Ψ taken from the target: the vertices within
    /// ε = `epsilon_rel` × D of its top along `up`.
    pub fn from_target(target: &TriMesh, up: Unit<Vector3<f64>>, epsilon_rel: f64) -> Self {
        let suspended = suspension_set(&target.positions, &up, epsilon_rel * target.diag());
        Self { up, suspended }
    }
}

/// What one evaluation returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// O, dimensionless.
    pub value: f64,
    /// The terms behind it.
    pub terms: Terms,
    /// ∂O/∂x̄, 1/m, one per deformed vertex.
    pub grad_x: Vec<Vector3<f64>>,
    /// ∂O/∂X, 1/m, one per panel vertex.
    pub grad_panel: Vec<Vector2<f64>>,
    /// ∂O/∂d (explicit dependence, Ψ held fixed), tangent to the unit sphere at d.
    pub grad_d: Vector3<f64>,
}

/// Why the objective cannot be built or evaluated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ObjectiveError {
    /// The target has no faces or no extent.
    #[error("the target mesh is empty or has no extent")]
    EmptyTarget,
    /// An input array has the wrong length.
    #[error("{what}: expected {expected} entries, found {found}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Entries required.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// An index points outside the array it refers to.
    #[error("{what} {item}: index {index} is out of range (only {len} entries)")]
    Index {
        /// What holds the index.
        what: &'static str,
        /// Which of them.
        item: usize,
        /// The bad index.
        index: usize,
        /// Entries available.
        len: usize,
    },
    /// The deviation power is not a finite number ≥ 2.
    #[error("deviation power {0} is not a finite number ≥ 2")]
    DeviationPower(f64),
    /// A coordinate or weight is NaN or infinite (or a weight negative).
    #[error("{what} {index} is not finite (or a weight is negative)")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its index.
        index: usize,
    },
}

/// The objective for one target, seam layout, weight set and orientation.
#[derive(Clone, Debug)]
pub struct Objective {
    target: DeviationTarget,
    edges: Vec<[usize; 2]>,
    rest: Vec<f64>,
    seams: Vec<Seam>,
    weights: Weights,
    orientation: Orientation,
    diag: f64,
}

fn check_finite<'a>(
    what: &'static str,
    values: impl Iterator<Item = &'a f64>,
    per: usize,
) -> Result<(), ObjectiveError> {
    for (k, v) in values.enumerate() {
        if !v.is_finite() {
            return Err(ObjectiveError::NonFinite {
                what,
                index: k / per,
            });
        }
    }
    Ok(())
}

impl Objective {
    /// The objective of matching `target` (metres; vertex i corresponds to x̄_i) with
    /// panels sewn along `seams`, hung as `orientation`.
    pub fn new(
        target: TriMesh,
        seams: Vec<Seam>,
        weights: Weights,
        orientation: Orientation,
    ) -> Result<Self, ObjectiveError> {
        let n = target.positions.len();
        check_finite(
            "target vertex",
            target.positions.iter().flat_map(|p| p.coords.iter()),
            3,
        )?;
        let diag = target.diag();
        if target.faces.is_empty() || diag.is_nan() || diag <= 0.0 {
            return Err(ObjectiveError::EmptyTarget);
        }
        for (f, face) in target.faces.iter().enumerate() {
            if let Some(&v) = face.iter().find(|&&v| v >= n) {
                return Err(ObjectiveError::Index {
                    what: "target face",
                    item: f,
                    index: v,
                    len: n,
                });
            }
        }
        let w = [
            weights.deviation,
            weights.stability,
            weights.seam_length,
            weights.seam_smoothness,
            weights.span,
        ];
        if let Some(k) = w.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(ObjectiveError::NonFinite {
                what: "weight",
                index: k,
            });
        }
        let p = weights.deviation_power;
        if !(p.is_finite() && p >= 2.0) {
            return Err(ObjectiveError::DeviationPower(p));
        }
        let edges = target.edges();
        let rest = edges
            .iter()
            .map(|&[i, j]| (target.positions[i] - target.positions[j]).norm())
            .collect();
        let mut objective = Self {
            target: DeviationTarget::new(target),
            edges,
            rest,
            seams,
            weights,
            orientation: Orientation {
                up: Vector3::z_axis(),
                suspended: Vec::new(),
            },
            diag,
        };
        objective.set_orientation(orientation)?;
        Ok(objective)
    }

    /// Changes the orientation (and with it Ψ).
    pub fn set_orientation(&mut self, orientation: Orientation) -> Result<(), ObjectiveError> {
        let n = self.target.mesh().positions.len();
        if let Some(&v) = orientation.suspended.iter().find(|&&v| v >= n) {
            return Err(ObjectiveError::Index {
                what: "suspension set",
                item: 0,
                index: v,
                len: n,
            });
        }
        self.orientation = orientation;
        Ok(())
    }

    /// The current orientation.
    pub fn orientation(&self) -> &Orientation {
        &self.orientation
    }

    /// The target's bounding-box diagonal D, m: the length unit of the terms.
    pub fn length_scale(&self) -> f64 {
        self.diag
    }

    /// The weights.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    /// O and its gradients at deformed positions `x` (m, one per target vertex) and
    /// panel coordinates `panel` (m).
    pub fn evaluate(
        &self,
        x: &[Point3<f64>],
        panel: &[Point2<f64>],
    ) -> Result<Evaluation, ObjectiveError> {
        let mesh = self.target.mesh();
        let n = mesh.positions.len();
        if x.len() != n {
            return Err(ObjectiveError::Length {
                what: "deformed positions",
                expected: n,
                found: x.len(),
            });
        }
        check_finite("deformed vertex", x.iter().flat_map(|p| p.coords.iter()), 3)?;
        check_finite(
            "panel vertex",
            panel.iter().flat_map(|p| p.coords.iter()),
            2,
        )?;
        for (s, seam) in self.seams.iter().enumerate() {
            if let Some(&v) = seam.a.iter().chain(&seam.b).find(|&&v| v >= panel.len()) {
                return Err(ObjectiveError::Index {
                    what: "seam",
                    item: s,
                    index: v,
                    len: panel.len(),
                });
            }
        }
        let unit = 1.0 / (self.diag * self.diag);
        let w = &self.weights;

        let mut g_dev = vec![Vector3::zeros(); n];
        let mut g_sus = vec![Vector3::zeros(); n];
        let mut g_span = vec![Vector3::zeros(); n];
        let mut g_len = vec![Vector2::zeros(); panel.len()];
        let mut g_smooth = vec![Vector2::zeros(); panel.len()];
        let reference = self
            .orientation
            .suspended
            .first()
            .map_or(mesh.positions[0], |&i| mesh.positions[i]);
        let terms_raw = (
            self.target.deviation(x, w.deviation_power, &mut g_dev),
            suspension::suspension(
                mesh,
                x,
                &self.orientation.suspended,
                &self.orientation.up,
                &reference,
                &mut g_sus,
            ),
            seams::seam_length(panel, &self.seams, &mut g_len),
            seams::seam_smoothness(panel, &self.seams, &mut g_smooth),
            span::span(x, &self.edges, &self.rest, &mut g_span),
        );
        let terms = Terms {
            deviation: terms_raw.0 * unit,
            stability: terms_raw.1.value,
            seam_length: terms_raw.2 * unit,
            seam_smoothness: terms_raw.3 * unit,
            span: terms_raw.4 * unit,
        };
        let value = w.deviation * terms.deviation
            + w.stability * terms.stability
            + w.seam_length * terms.seam_length
            + w.seam_smoothness * terms.seam_smoothness
            + w.span * terms.span;
        let grad_x = (0..n)
            .map(|i| {
                g_dev[i] * (w.deviation * unit)
                    + g_sus[i] * w.stability
                    + g_span[i] * (w.span * unit)
            })
            .collect();
        let grad_panel = (0..panel.len())
            .map(|j| g_len[j] * (w.seam_length * unit) + g_smooth[j] * (w.seam_smoothness * unit))
            .collect();
        Ok(Evaluation {
            value,
            terms,
            grad_x,
            grad_panel,
            grad_d: terms_raw.1.grad_d * w.stability,
        })
    }
}

/// Central-difference checks shared by the term tests.
#[cfg(test)]
pub(crate) mod fd {
    use nalgebra::{Point, SVector};

    /// Checks the gradient `f` adds to its buffer against central differences of its
    /// value at `x` (3-D positions or 2-D panel coordinates, m), with a step of 1e-6 ×
    /// the points' extent and tolerance `tol` × (1 + |derivative|).
    pub fn check_gradient<const D: usize>(
        x: &[Point<f64, D>],
        f: impl Fn(&[Point<f64, D>], &mut [SVector<f64, D>]) -> f64,
        tol: f64,
    ) {
        let what = if D == 2 { "panel vertex" } else { "vertex" };
        let extent = x
            .iter()
            .map(|p| p.coords.abs().max())
            .fold(0.0, f64::max)
            .max(1e-3);
        let h = 1e-6 * extent;
        let mut g = vec![SVector::zeros(); x.len()];
        f(x, &mut g);
        let mut scratch = vec![SVector::zeros(); x.len()];
        let mut y = x.to_vec();
        for i in 0..x.len() {
            for k in 0..D {
                y[i][k] = x[i][k] + h;
                let up = f(&y, &mut scratch);
                y[i][k] = x[i][k] - h;
                let down = f(&y, &mut scratch);
                y[i][k] = x[i][k];
                let fd = (up - down) / (2.0 * h);
                assert!(
                    (fd - g[i][k]).abs() <= tol * (1.0 + fd.abs()),
                    "{what} {i} axis {k}: fd {fd} vs analytic {}",
                    g[i][k]
                );
            }
        }
    }
}
