//! The tunables and counters of a forward solve.

/// How a Newton iteration turns the Hessian into a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// [`Method::LineSearch`] until the relative residual is down to
    /// [`NewtonParams::exact_below`], then a trust region on the exact
    /// Hessian, its steps from Steihaug–Toint conjugate gradients
    /// preconditioned by the Cholesky factor of the projected Hessian, reused
    /// while it keeps CG short ([`super::trust`]); the line search takes over
    /// again should the trust region fail. The far field, which mostly decides
    /// which of a compressed StVK membrane's several equilibria is reached, is
    /// crossed as by the line search; a saddle met later may be left another
    /// way, so the equilibrium reached can differ from the line search's and
    /// this is not the default (docs/benchmarks.md, `plan_solves`). The
    /// optimizer's forward solves run it from the start
    /// ([`NewtonParams::exact_below`] infinite, `formwork_design::optimize::forward_defaults`).
    TrustRegion,
    /// A direct solve with the projected (or, after a full step, the exact)
    /// Hessian, raising a diagonal shift until the Cholesky succeeds, and a
    /// backtracking line search. The default.
    LineSearch,
}

/// Every tunable of the forward solve.
#[derive(Clone, Debug)]
pub struct NewtonParams {
    /// Step computation (default [`Method::LineSearch`]).
    pub method: Method,
    /// Most conjugate-gradient iterations per trust-region step (default 60).
    pub cg_iterations: usize,
    /// A step that took more CG iterations than this refactorizes the
    /// preconditioner at the next iteration (default 12).
    pub refactor_after: usize,
    /// Relative residual at which [`Method::TrustRegion`] hands over from the
    /// line search to the trust region (default 0.01; infinite: the trust
    /// region from the start).
    pub exact_below: f64,
    /// Relative force residual for convergence (default 1e-8).
    pub tolerance: f64,
    /// Relative residual accepted at intermediate load levels (default 1e-4).
    pub stage_tolerance: f64,
    /// Newton iterations over all load levels (default 200).
    pub max_iterations: usize,
    /// Newton iterations at one load level before it is declared failed (default 40).
    pub stage_iterations: usize,
    /// Armijo sufficient-decrease constant (default 1e-4).
    pub armijo: f64,
    /// Step halvings before a line search fails (default 40).
    pub max_backtracks: usize,
    /// Largest vertex move per step as a fraction of the rest bounding-box
    /// diagonal (default 0.1).
    pub max_step_fraction: f64,
    /// Smallest load-factor increment before continuation gives up (default 1e-3).
    pub min_load_increment: f64,
    /// Diagonal shifts tried per step, growing ×10 (default 16).
    pub max_shifts: usize,
    /// Relative residual a Newton-step linear solve must meet (default 1e-8).
    pub step_solve_tolerance: f64,
}

impl Default for NewtonParams {
    fn default() -> Self {
        Self {
            method: Method::LineSearch,
            cg_iterations: 60,
            refactor_after: 12,
            exact_below: 0.01,
            tolerance: 1e-8,
            stage_tolerance: 1e-4,
            max_iterations: 200,
            stage_iterations: 40,
            armijo: 1e-4,
            max_backtracks: 40,
            max_step_fraction: 0.1,
            min_load_increment: 1e-3,
            max_shifts: 16,
            step_solve_tolerance: 1e-8,
        }
    }
}

/// Counters of one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// Newton iterations (all load levels).
    pub iterations: usize,
    /// Numeric factorizations (failed ones included).
    pub factorizations: usize,
    /// Of those, the ones refused: a shifted Hessian that is not positive
    /// definite, a solve whose residual fails, or a step that does not descend.
    pub failed_factorizations: usize,
    /// Conjugate-gradient iterations (trust region only).
    pub cg_iterations: usize,
    /// Load levels attempted.
    pub load_levels: usize,
    /// Largest diagonal shift used, N/m.
    pub max_shift: f64,
}
