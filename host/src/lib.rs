//! formwork: from a target shape to the fabric panels, the hanging orientation,
//! the supports and the rig plan of a fabric-formwork cast.
//!
//! Data flows one way (see docs/architecture.md §1):
//! `mesh` → `panels` → `physics` → `solve` → `design` → `supports` → `export`, and
//! `rig` drives the support rig from the exported plan; `plan` runs every stage
//! of one model's inverse design, as `formwork plan` does.
//!
//! All quantities are SI (m, N, Pa, kg, s) unless a name says otherwise.

#![forbid(unsafe_code)]

pub use formwork_atomic as atomic;
pub use formwork_design as design;
pub use formwork_design::{model, panels, supports};
pub use formwork_export as export;
pub use formwork_mesh as mesh;
pub use formwork_physics as physics;
pub use formwork_physics::solve;
pub mod plan;
pub use formwork_rig as rig;
