//! Exit codes shared by every subcommand, and the mapping from library errors.
//!
//! 0 ok · 1 I/O or internal error · 2 usage (clap) · 3 invalid input · 4 solver did
//! not converge · 5 a requested bound not met · 6 rig refused the plan · 7 rig fault
//! or communication failure. Documented in docs/exit-codes.md.

use formwork::mesh::MeshError;
use std::process::ExitCode;

/// Why a subcommand stopped; the discriminant is the process exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Exit {
    /// I/O or internal error.
    Io = 1,
    /// Usage error (clap reports these itself).
    Usage = 2,
    /// A mesh, scene, design or plan file was rejected.
    Invalid = 3,
    /// The solver did not converge.
    NotConverged = 4,
    /// A requested bound (e.g. `--max-deviation`) was not met.
    BoundNotMet = 5,
    /// The rig refused the plan; nothing moved.
    RigRefused = 6,
    /// Rig fault or communication failure during an operation.
    RigFault = 7,
}

impl Exit {
    /// Every code with its meaning, in order: the single source of the table that
    /// `--help` and docs/exit-codes.md show.
    pub const TABLE: [(Exit, &'static str); 7] = [
        (Exit::Io, "I/O or internal error"),
        (Exit::Usage, "usage error (bad arguments)"),
        (
            Exit::Invalid,
            "invalid input: a mesh, scene, design or plan file was rejected",
        ),
        (Exit::NotConverged, "the solver did not converge"),
        (
            Exit::BoundNotMet,
            "a requested bound (for example --max-deviation) was not met",
        ),
        (Exit::RigRefused, "the rig refused the plan; nothing moved"),
        (
            Exit::RigFault,
            "rig fault or communication failure during an operation",
        ),
    ];

    /// The exit-code table as help text.
    pub fn help() -> String {
        let mut s = String::from("Exit codes:\n  0  success\n");
        for (code, meaning) in Self::TABLE {
            s.push_str(&format!("  {}  {meaning}\n", code as u8));
        }
        s
    }
}

/// A failed subcommand: its exit code and the message `formwork: <message>`.
#[derive(Debug)]
pub struct Failure {
    /// Exit code.
    pub exit: Exit,
    /// `<what>: <cause>`.
    pub message: String,
}

impl Failure {
    /// A failure with `exit`, reading `formwork: <what>: <cause>`.
    pub fn new(exit: Exit, what: impl std::fmt::Display, cause: impl std::fmt::Display) -> Self {
        Self {
            exit,
            message: format!("{what}: {cause}"),
        }
    }
}

impl From<MeshError> for Failure {
    fn from(e: MeshError) -> Self {
        let exit = if e.is_invalid_input() {
            Exit::Invalid
        } else {
            Exit::Io
        };
        Self {
            exit,
            message: e.to_string(),
        }
    }
}

/// Print the failure (if any) to stderr and turn it into the process exit code.
pub fn finish(result: Result<(), Failure>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("formwork: {}", f.message);
            ExitCode::from(f.exit as u8)
        }
    }
}
