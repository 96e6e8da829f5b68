//! Integration tests of segmentation, flattening, seams, panel remeshing and the panel study: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod cli;
mod equalize;
mod flatten;
mod meshes;
mod remesh;
mod segment;
mod study;
