//! formwork: from a target shape to the fabric panels, the hanging orientation,
//! the supports and the rig plan of a fabric-formwork cast.
//!
//! Data flows one way (see docs/architecture.md §1):
//! `mesh` → `panels` → `physics` → `solve` → `design` → `supports` → `export`, and
//! `rig` drives the support rig from the exported plan.
//!
//! All quantities are SI (m, N, Pa, kg, s) unless a name says otherwise.

#![forbid(unsafe_code)]

pub use formwork_atomic as atomic;
pub mod design;
pub mod export;
pub mod mesh;
pub mod model;
pub mod panels;
pub mod physics;
pub use formwork_rig as rig;
pub mod solve;
pub mod supports;
