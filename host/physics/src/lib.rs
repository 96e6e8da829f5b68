//! Physics of the filled fabric container as one total potential energy
//! (docs/architecture.md §3): Π(x̄) = Σ membrane + load (hydrostatic fill or pressure)
//! + strings + cables + planes, with the suspension vertices held fixed.
//!
//! Everything works on plain arrays: deformed positions x̄ (m, one
//! `Point3` per vertex), triangles `[usize; 3]` and each triangle's rest corners in
//! its panel (m, 2-D, x = warp). Equilibrium (∇Π = 0 over the free vertices) is
//! found by [`solve`], the Newton and trust-region solvers of the same crate. [`wrinkles`] reads the paper's §8.6 wrinkle rule off
//! a state's principal stretches; it lives here, with the membrane it describes, so
//! the design, supports and export stages all use the one rule.

#![forbid(unsafe_code)]

pub mod assembly;
pub mod bending;
pub mod hydrostatic;
pub mod material;
pub mod membrane;
pub mod model;
pub mod rest;
pub mod scene;
pub mod sensitivity;
pub mod solve;
pub mod sparse;
pub mod statics;
pub mod supports;
pub mod tension_field;
pub mod wrinkles;

pub use assembly::{Assembler, EnergyTerms, Evaluation, HessianKind};
pub use bending::{plate_stiffness, Bending, BendingStiffness};
pub use hydrostatic::{Hydrostatic, Pressure, STANDARD_GRAVITY};
pub use material::{Material, MaterialSpec, MaterialTable};
pub use model::{boundary_vertices, top_vertices, Load, Model};
pub use statics::{solve_statics, Statics, StaticsError, StaticsFigures, StaticsParams};
pub use supports::{Cable, PlaneSupport, StringSupport};
pub use tension_field::{Law, MembraneModel, Regime};
pub use wrinkles::{predict_wrinkles, WrinkleMap};

/// Why a model, material or state was rejected.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PhysicsError {
    /// A material name that is neither a preset nor user-defined.
    #[error("unknown material `{name}` (known: {known})")]
    UnknownMaterial {
        /// The requested name.
        name: String,
        /// Names that exist.
        known: String,
    },
    /// A material TOML document that does not parse.
    #[error("material file: {0}")]
    MaterialToml(String),
    /// A material constant out of range.
    #[error("material `{name}`: {field} = {value} is not allowed")]
    BadMaterial {
        /// Material name.
        name: String,
        /// Offending field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A rest triangle with (near) zero or negative area.
    #[error(
        "triangle {triangle}: degenerate or clockwise rest shape (2·area = {twice_area:e} m²)"
    )]
    DegenerateRest {
        /// Triangle index.
        triangle: usize,
        /// Twice its signed rest area, m².
        twice_area: f64,
    },
    /// Rest shapes and faces differ in count.
    #[error("{rest} rest triangles for {faces} faces")]
    RestCount {
        /// Faces.
        faces: usize,
        /// Rest triangles.
        rest: usize,
    },
    /// A vertex index out of range.
    #[error("{what}: vertex {index} out of range (mesh has {n})")]
    VertexIndex {
        /// Where.
        what: String,
        /// The index.
        index: usize,
        /// Vertex count.
        n: usize,
    },
    /// NaN or infinity in an input.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: String,
    },
    /// A state with the wrong number of positions.
    #[error("state has {got} positions, model has {expected} vertices")]
    StateLength {
        /// Vertices of the model.
        expected: usize,
        /// Positions given.
        got: usize,
    },
    /// The fixed set does not remove every rigid motion.
    #[error("nothing holds the membrane: {fixed} fixed vertices, need three that are not collinear (rigid motion would be free)")]
    RigidMotionFree {
        /// Number of fixed vertices.
        fixed: usize,
    },
    /// A load with impossible constants.
    #[error("{0}")]
    BadLoad(String),
    /// A support with impossible constants.
    #[error("{0}")]
    BadSupport(String),
    /// A bending stiffness or bending reference that cannot be used.
    #[error("{0}")]
    BadBending(String),
    /// A flat rest mesh that is not flat.
    #[error("flat rest mesh: vertex {vertex} has z = {z} m (a single panel must lie in z = 0)")]
    NotFlat {
        /// Vertex index.
        vertex: usize,
        /// Its z, m.
        z: f64,
    },
}
