//! External supports as one-sided potentials: strings, cables and planes.
//!
//! * String j, anchor s (m) on the frame, attachment p = Σ wₖx̄ₖ (a vertex or a
//!   barycentric point), unloaded length ℓ (m), cord stiffness κ = EA/ℓ (N/m):
//!   W = ½κ·max(0, |p − s| − ℓ)².
//! * Cable k, a closed loop of mesh vertices of length L(x̄), rest length L⁰,
//!   κ = EA/L⁰: W = ½κ·max(0, L − L⁰)² (tension only).
//! * Plane k, point o and unit normal n, one-sided with penalty stiffness κ
//!   (N/m per vertex): W = ½κ·max(0, −(x̄ − o)·n)² summed over the vertices the
//!   plate can touch (all of them for an unbounded plane; a plate of finite
//!   extent, e.g. under a table top between its legs, touches only its region).
//!
//! Every term is convex in its own argument while taut (tension-only cords
//! and a contact penalty), so its Hessian is positive semi-definite.

use nalgebra::{DMatrix, DVector, Matrix3, Point3, Vector3};

/// Energy (J), gradient (N) and Hessian (N/m) of a support over its vertex list.
pub type Local = (f64, DVector<f64>, DMatrix<f64>);

/// A string from a frame anchor to a point of the membrane.
#[derive(Clone, Debug, PartialEq)]
pub struct StringSupport {
    /// Anchor on the frame, m.
    pub anchor: Vector3<f64>,
    /// Attachment point as (vertex, barycentric weight) pairs; weights sum to 1.
    pub attachment: Vec<(usize, f64)>,
    /// Unloaded (rest) length ℓ, m.
    pub rest_length_m: f64,
    /// Axial stiffness of the cord EA, N.
    pub ea_n: f64,
}

/// A tension-only cable sewn along a closed loop of vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct Cable {
    /// Loop vertices in order; the last connects back to the first.
    pub vertices: Vec<usize>,
    /// Rest length L⁰, m.
    pub rest_length_m: f64,
    /// Axial stiffness EA, N.
    pub ea_n: f64,
}

/// A rigid one-sided plane the membrane may not cross.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneSupport {
    /// A point of the plane, m.
    pub origin: Vector3<f64>,
    /// Unit normal pointing to the allowed side.
    pub normal: Vector3<f64>,
    /// Penalty stiffness per vertex, N/m.
    pub stiffness_n_per_m: f64,
    /// The vertices the plate can touch; `None`: every vertex (an unbounded plane).
    pub contact: Option<Vec<usize>>,
}

/// Energy, gradient and Hessian of ½κ·max(0, |r| − ℓ)² with respect to r, and
/// the derivative of the gradient with respect to ℓ (κ = EA/ℓ included).
fn taut_segment(
    r: &Vector3<f64>,
    rest: f64,
    ea: f64,
) -> (f64, Vector3<f64>, Matrix3<f64>, Vector3<f64>) {
    let len = r.norm();
    let stretch = len - rest;
    if stretch <= 0.0 || len == 0.0 {
        return (0.0, Vector3::zeros(), Matrix3::zeros(), Vector3::zeros());
    }
    let kappa = ea / rest;
    let u = r / len;
    let uu = u * u.transpose();
    let hess = (uu + (Matrix3::identity() - uu) * (stretch / len)) * kappa;
    // ∂/∂ℓ of κ(ℓ)·(L − ℓ)·u with κ = EA/ℓ: −EA·L/ℓ²·u.
    let dgrad_drest = -u * (ea * len / (rest * rest));
    (
        0.5 * kappa * stretch * stretch,
        u * (kappa * stretch),
        hess,
        dgrad_drest,
    )
}

impl StringSupport {
    /// Attachment position p, m.
    pub fn point(&self, x: &[Point3<f64>]) -> Vector3<f64> {
        self.attachment.iter().map(|&(v, w)| x[v].coords * w).sum()
    }

    /// Cord tension, N (zero when slack).
    pub fn tension(&self, x: &[Point3<f64>]) -> f64 {
        let stretch = (self.point(x) - self.anchor).norm() - self.rest_length_m;
        (self.ea_n / self.rest_length_m * stretch).max(0.0)
    }

    /// Energy, gradient and Hessian over `attachment`'s vertices, and ∂g/∂ℓ (N/m).
    pub fn evaluate(&self, x: &[Point3<f64>]) -> (Local, DVector<f64>) {
        let n = self.attachment.len();
        let r = self.point(x) - self.anchor;
        let (e, g, h, dg) = taut_segment(&r, self.rest_length_m, self.ea_n);
        let mut grad = DVector::zeros(3 * n);
        let mut dgrad = DVector::zeros(3 * n);
        let mut hess = DMatrix::zeros(3 * n, 3 * n);
        for (a, &(_, wa)) in self.attachment.iter().enumerate() {
            grad.fixed_rows_mut::<3>(3 * a).copy_from(&(g * wa));
            dgrad.fixed_rows_mut::<3>(3 * a).copy_from(&(dg * wa));
            for (b, &(_, wb)) in self.attachment.iter().enumerate() {
                hess.fixed_view_mut::<3, 3>(3 * a, 3 * b)
                    .copy_from(&(h * (wa * wb)));
            }
        }
        ((e, grad, hess), dgrad)
    }
}

impl Cable {
    /// Current loop length L, m.
    pub fn length(&self, x: &[Point3<f64>]) -> f64 {
        let n = self.vertices.len();
        (0..n)
            .map(|i| (x[self.vertices[(i + 1) % n]] - x[self.vertices[i]]).norm())
            .sum()
    }

    /// Cable tension, N (zero when slack).
    pub fn tension(&self, x: &[Point3<f64>]) -> f64 {
        (self.ea_n / self.rest_length_m * (self.length(x) - self.rest_length_m)).max(0.0)
    }

    /// Energy, gradient and Hessian over `vertices`, and ∂g/∂L⁰ (N/m).
    ///
    /// With tᵢ the unit edge vectors, ∂L = Σ edges (tᵢ at the head, −tᵢ at the
    /// tail); W'' = κ(∂L ∂Lᵀ + (L − L⁰)∂²L) with ∂²L the per-edge (I − ttᵀ)/|e|.
    pub fn evaluate(&self, x: &[Point3<f64>]) -> (Local, DVector<f64>) {
        let n = self.vertices.len();
        let mut dl = DVector::zeros(3 * n);
        let mut hess = DMatrix::zeros(3 * n, 3 * n);
        let len = self.length(x);
        let stretch = len - self.rest_length_m;
        if stretch <= 0.0 {
            return ((0.0, dl.clone(), hess), dl);
        }
        let kappa = self.ea_n / self.rest_length_m;
        for i in 0..n {
            let j = (i + 1) % n;
            let e = x[self.vertices[j]] - x[self.vertices[i]];
            let el = e.norm();
            if el == 0.0 {
                continue;
            }
            let t = e / el;
            let k = (Matrix3::identity() - t * t.transpose()) * (kappa * stretch / el);
            for (a, sa) in [(i, -1.0), (j, 1.0)] {
                let row = dl.fixed_rows(3 * a) + t * sa;
                dl.fixed_rows_mut::<3>(3 * a).copy_from(&row);
                for (b, sb) in [(i, -1.0), (j, 1.0)] {
                    let blk = hess.fixed_view::<3, 3>(3 * a, 3 * b) + k * (sa * sb);
                    hess.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&blk);
                }
            }
        }
        hess += &dl * dl.transpose() * kappa;
        let dgrad = &dl * (-self.ea_n * len / (self.rest_length_m * self.rest_length_m));
        (
            (
                0.5 * kappa * stretch * stretch,
                dl * (kappa * stretch),
                hess,
            ),
            dgrad,
        )
    }
}

impl PlaneSupport {
    /// Whether vertex `v` can touch the plate.
    pub fn touches(&self, v: usize) -> bool {
        self.contact
            .as_ref()
            .is_none_or(|c| c.binary_search(&v).is_ok())
    }

    /// Energy (J), gradient (N) and Hessian (N/m) of one vertex at `x`.
    pub fn vertex(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let depth = -(x - self.origin).dot(&self.normal);
        if depth <= 0.0 {
            return (0.0, Vector3::zeros(), Matrix3::zeros());
        }
        let k = self.stiffness_n_per_m;
        (
            0.5 * k * depth * depth,
            -self.normal * (k * depth),
            self.normal * self.normal.transpose() * k,
        )
    }
}
