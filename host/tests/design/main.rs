//! Integration tests of inverse design: the objective, the optimizer, the orientation search, the pour and robustness checks, and the plan built on them: one module per file beside this one,
//! one test binary, sharing `../support`.

#[path = "../support/mod.rs"]
mod support;

mod fill_head;
mod objective;
mod opt_adjoint;
mod opt_compensate;
mod opt_lbfgs;
mod opt_plan;
mod opt_remesh;
mod opt_remesh_cli;
mod opt_robust;
mod opt_weights;
mod orientation;
mod pour;
mod robustness;
mod twins;
