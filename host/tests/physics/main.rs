//! Integration tests of the physics and the solver: closed forms, derivatives, CalculiX, tension field, relaxation, trust region: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod bending;
mod calculix;
mod closed_forms;
mod cylinder;
mod derivatives;
mod errors;
mod naive_design;
mod pillow;
mod predictor;
mod relax;
mod sensitivity;
mod simulate_cli;
mod solve_trust_region;
mod statics;
mod tension_field;
