//! Equilibrium of the physics model: Newton's method on the total energy with a
//! sparse Cholesky (faer) whose symbolic analysis is done once per topology, and
//! implicit viscous relaxation for states with much slack fabric.

mod direction;
pub mod equilibrium;
pub mod factor;
pub mod newton;
pub mod params;
pub mod relax;
mod step;
mod symbolic;
#[cfg(test)]
mod symbolic_tests;
pub mod trust;

pub use equilibrium::Equilibrium;
pub use factor::{Factor, FactorError};
pub use newton::{residual_rel, Solver};
pub use params::{Method, NewtonParams, SolveStats};
pub use relax::RelaxParams;
pub use symbolic::SymbolicFactor;

use crate::PhysicsError;

/// Why a solve could not run (not converging is not an error: see
/// [`Equilibrium::converged`]).
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The model or the start state was rejected.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// The sparse factorization failed outside of the shift-and-retry path.
    #[error(transparent)]
    Factor(#[from] FactorError),
    /// The model handed to a solver has a different vertex count than the one it was built for.
    #[error("the model's topology differs from the one this solver was built for")]
    TopologyChanged,
    /// An adjoint solve was requested but no factorization is held (not
    /// converged, or the Hessian at equilibrium is not positive definite).
    #[error("no factorization of the equilibrium Hessian is available (not converged or not positive definite)")]
    NoFactorization,
}
