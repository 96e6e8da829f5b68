//! How a plan tells its caller which stage it is in: a small trait the command
//! line implements with spinners, and [`Quiet`] for callers that show nothing.
//! The library itself never prints.

/// A stage of the plan, in the order it runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The intake mesh remeshed to the working resolution.
    WorkingMesh,
    /// Panels on the working mesh.
    Panels,
    /// The stability map of the sewn target.
    StabilityMap,
    /// The fill head chosen from the statics of the target.
    FillHead,
    /// The orientation search and the optimization of each start.
    Optimization,
    /// Supports placed, each followed by re-optimization.
    Supports,
    /// Seam equalization and the solve of the written design.
    Equalization,
    /// The robustness and pour checks of the written design.
    Checks,
    /// The statics of the written target.
    Statics,
    /// Every output rendered in memory, the rig plan's partial fills included.
    Outputs,
    /// The outputs written.
    Write,
}

impl Stage {
    /// The stage's label for a progress display.
    pub fn label(self) -> &'static str {
        match self {
            Self::WorkingMesh => "remeshing",
            Self::Panels => "panels",
            Self::StabilityMap => "stability map",
            Self::FillHead => "choosing the fill head",
            Self::Optimization => "optimizing panels and orientation",
            Self::Supports => "placing supports",
            Self::Equalization => "equalizing seams",
            Self::Checks => "robustness and pour checks",
            Self::Statics => "statics",
            Self::Outputs => "rendering outputs",
            Self::Write => "writing",
        }
    }
}

/// Receives the plan's stages as they begin and end (stages do not nest, but
/// a panel study runs the design stages once per count).
pub trait Progress: Sync {
    /// `stage` begins.
    fn begin(&self, stage: Stage);
    /// `stage` has ended, whether it succeeded or not.
    fn end(&self, stage: Stage);
}

/// A progress receiver that shows nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

impl Progress for Quiet {
    fn begin(&self, _: Stage) {}
    fn end(&self, _: Stage) {}
}

/// `f` run as `stage` of `progress`.
pub(super) fn in_stage<T>(progress: &dyn Progress, stage: Stage, f: impl FnOnce() -> T) -> T {
    progress.begin(stage);
    let out = f();
    progress.end(stage);
    out
}
