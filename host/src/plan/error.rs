//! Why a plan stopped, by stage, and the kind of each failure as the exit codes
//! tell them apart (docs/exit-codes.md).

use super::progress::Stage;
use crate::design::optimize::search::SearchError;
use crate::design::optimize::settle::SettleError;
use crate::design::optimize::written::WrittenError;
use crate::design::pour::PourError;
use crate::design::robustness::RobustnessError;
use crate::design::stability::StabilityError;
use crate::export::from_design::DesignShapeError;
use crate::export::plan::PlanBuildError;
use crate::export::run::ExportError;
use crate::mesh::MeshError;
use crate::panels::PanelError;
use crate::physics::StaticsError;
use crate::solve::SolveError;
use crate::supports::SupportError;

/// The kind of a failure: the `formwork` exit codes 1–4 (docs/exit-codes.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    /// I/O or internal error (exit 1).
    Io,
    /// An option out of range (exit 2).
    Usage,
    /// The model was rejected (exit 3).
    Invalid,
    /// A solve did not converge (exit 4).
    NotConverged,
}

/// Why a stage of the plan failed.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The working mesh could not be made.
    #[error(transparent)]
    WorkingMesh(#[from] MeshError),
    /// The panel stage failed on the model.
    #[error("{file}: {source}")]
    Panels {
        /// The model's name.
        file: String,
        /// The cause.
        source: PanelError,
    },
    /// The stability map of the sewn target could not be computed.
    #[error("{file}: {source}")]
    StabilityMap {
        /// The model's name.
        file: String,
        /// The cause.
        source: StabilityError,
    },
    /// A fill head was given for an open-top model, which is poured through
    /// its opening: the liquid's surface cannot stand above it.
    #[error("{file}: a fill head of {head_m} m was given, but the model is open-top: it is poured through its opening, whose free surface is the top of the liquid (leave out --fill-head)")]
    HeadOnOpening {
        /// The model's name.
        file: String,
        /// The head given, m.
        head_m: f64,
    },
    /// The statics that choose the fill head failed.
    #[error("{file}: {source}")]
    FillHead {
        /// The model's name.
        file: String,
        /// The cause.
        source: StaticsError,
    },
    /// The orientation search found no design.
    #[error("{file}: {source}")]
    Search {
        /// The model's name.
        file: String,
        /// The cause.
        source: SearchError,
    },
    /// Support placement failed.
    #[error("supports for {file}: {source}")]
    Supports {
        /// The model's name.
        file: String,
        /// The cause.
        source: SupportError,
    },
    /// The written design could not be solved.
    #[error("predicted shape: {0}")]
    Written(WrittenError),
    /// The statics of the written target failed.
    #[error("statics: {0}")]
    Statics(StaticsError),
    /// The robustness check's solver could not be built.
    #[error("robustness check: {0}")]
    RobustnessSolver(SolveError),
    /// The robustness check could not run.
    #[error("robustness check: {0}")]
    Robustness(RobustnessError),
    /// The pour check's solver could not be built.
    #[error("pour check: {0}")]
    PourSolver(SolveError),
    /// The pour check could not run.
    #[error("pour check: {0}")]
    Pour(PourError),
    /// The rig plan's solver could not be built.
    #[error("rig plan: {0}")]
    RigPlanSolver(SolveError),
    /// The rig plan could not be built.
    #[error("rig plan: {0}")]
    RigPlan(PlanBuildError),
    /// The written design's panels do not make a cutting pattern.
    #[error("patterns: {0}")]
    Patterns(DesignShapeError),
    /// The outputs could not be rendered.
    #[error("export: {0}")]
    Export(ExportError),
    /// The outputs could not be written.
    #[error("writing: {0}")]
    Write(ExportError),
}

impl PlanError {
    /// The stage that failed.
    pub fn stage(&self) -> Stage {
        match self {
            Self::WorkingMesh(_) => Stage::WorkingMesh,
            Self::Panels { .. } => Stage::Panels,
            Self::StabilityMap { .. } | Self::HeadOnOpening { .. } => Stage::StabilityMap,
            Self::FillHead { .. } => Stage::FillHead,
            Self::Search { .. } => Stage::Optimization,
            Self::Supports { .. } => Stage::Supports,
            Self::Written(_) => Stage::Equalization,
            Self::Statics(_) => Stage::Statics,
            Self::RobustnessSolver(_)
            | Self::Robustness(_)
            | Self::PourSolver(_)
            | Self::Pour(_) => Stage::Checks,
            Self::RigPlanSolver(_) | Self::RigPlan(_) | Self::Patterns(_) | Self::Export(_) => {
                Stage::Outputs
            }
            Self::Write(_) => Stage::Write,
        }
    }

    /// Whether the plan writes the best design it reached when this stops
    /// it: a solve or a check after the panels failed. A rejected model, an
    /// option out of range or an output that cannot be made is an error
    /// without a fallback.
    pub fn keeps_best(&self) -> bool {
        match self {
            Self::WorkingMesh(_)
            | Self::Panels { .. }
            | Self::StabilityMap { .. }
            | Self::HeadOnOpening { .. }
            | Self::Patterns(_)
            | Self::Export(_)
            | Self::Write(_) => false,
            Self::Supports { .. } => self.kind() != ErrorKind::Usage,
            Self::FillHead { .. }
            | Self::Search { .. }
            | Self::Written(_)
            | Self::Statics(_)
            | Self::RobustnessSolver(_)
            | Self::Robustness(_)
            | Self::PourSolver(_)
            | Self::Pour(_)
            | Self::RigPlanSolver(_)
            | Self::RigPlan(_) => true,
        }
    }

    /// The kind of this failure (its exit code).
    pub fn kind(&self) -> ErrorKind {
        match self {
            Self::WorkingMesh(e) if e.is_invalid_input() => ErrorKind::Invalid,
            Self::WorkingMesh(_) => ErrorKind::Io,
            Self::Panels { .. } | Self::StabilityMap { .. } => ErrorKind::Invalid,
            Self::HeadOnOpening { .. } => ErrorKind::Usage,
            Self::FillHead { .. } | Self::Search { .. } | Self::Statics(_) => {
                ErrorKind::NotConverged
            }
            Self::Supports { source, .. } => match source {
                SupportError::Option { .. } => ErrorKind::Usage,
                SupportError::TargetMismatch { .. } | SupportError::Mesh(_) => ErrorKind::Invalid,
                SupportError::Physics(_) | SupportError::Solve(_) | SupportError::Optimize(_) => {
                    ErrorKind::NotConverged
                }
            },
            Self::Written(WrittenError::Settle(SettleError::Solve(_))) => ErrorKind::NotConverged,
            Self::Written(_) => ErrorKind::Io,
            Self::RigPlanSolver(_) | Self::RigPlan(PlanBuildError::Solve { .. }) => {
                ErrorKind::NotConverged
            }
            Self::RobustnessSolver(_)
            | Self::Robustness(_)
            | Self::PourSolver(_)
            | Self::Pour(_)
            | Self::RigPlan(_)
            | Self::Patterns(_)
            | Self::Export(_)
            | Self::Write(_) => ErrorKind::Io,
        }
    }
}
