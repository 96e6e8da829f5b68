//! Integration tests of supports: placement, their derivatives and re-optimization: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod adjoint;
mod aim;
mod meshes;
mod placement;
mod reoptimize;
