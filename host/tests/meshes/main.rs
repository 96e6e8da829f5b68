//! Integration tests of mesh intake, remeshing and the intake fuzzing: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod fuzz;
mod intake;
mod remesh;
