//! `plan.json` on disk: the content checksum and the seal, the plan id the
//! controllers confirm, and the checked JSON round trip and atomic save (the
//! integrity scheme is in [`super`]'s doc).

use std::path::Path;

use serde::Deserialize;

use super::{PlanError, PlanIssue, RigPlan, PLAN_SCHEMA_VERSION};
use formwork_atomic::write_atomic;

/// Only the version, read before anything else so that a future layout gets a
/// version error rather than a confusing field error.
#[derive(Deserialize)]
struct VersionProbe {
    schema_version: Option<u64>,
}

/// 64-bit FNV-1a: h ← (h ⊕ byte) · 0x100000001b3, from the offset basis 0xcbf29ce484222325.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl RigPlan {
    /// FNV-1a 64 of the canonical serialization with an empty `checksum`.
    fn content_hash(&self) -> u64 {
        let mut unsealed = self.clone();
        unsealed.checksum.clear();
        // Serializing plain data with string keys cannot fail.
        let canonical = serde_json::to_vec(&unsealed).unwrap_or_default();
        fnv1a64(&canonical)
    }

    /// The checksum of the content (independent of the stored `checksum` field).
    pub fn content_checksum(&self) -> String {
        format!("fnv1a64:{:016x}", self.content_hash())
    }

    /// This plan with `schema_version` and `checksum` set.
    pub fn seal(mut self) -> Self {
        self.schema_version = PLAN_SCHEMA_VERSION;
        self.checksum = self.content_checksum();
        self
    }

    /// The plan id the host writes to every controller and reads back to confirm the
    /// loaded plan: the low 32 bits of the content checksum (never 0, which the
    /// firmware uses for "no plan").
    pub fn plan_id(&self) -> u32 {
        match self.content_hash() as u32 {
            0 => 1,
            id => id,
        }
    }

    /// The sealed plan as pretty JSON (what [`RigPlan::save`] writes).
    pub fn to_json(&self) -> String {
        let sealed = self.clone().seal();
        serde_json::to_string_pretty(&sealed).unwrap_or_default() + "\n"
    }

    /// Parse, verify version and checksum, and check the content.
    pub fn from_json(text: &str) -> Result<Self, PlanError> {
        let probe: VersionProbe = serde_json::from_str(text)?;
        match probe.schema_version {
            Some(v) if v == u64::from(PLAN_SCHEMA_VERSION) => {}
            Some(found) => {
                return Err(PlanError::UnknownVersion {
                    found,
                    supported: PLAN_SCHEMA_VERSION,
                })
            }
            None => {
                return Err(PlanError::Invalid(vec![PlanIssue {
                    field: "schema_version".into(),
                    problem: "missing".into(),
                }]))
            }
        }
        let plan: RigPlan = serde_json::from_str(text)?;
        let computed = plan.content_checksum();
        if plan.checksum != computed {
            return Err(PlanError::Checksum {
                stored: plan.checksum,
                computed,
            });
        }
        let issues = plan.check();
        if issues.is_empty() {
            Ok(plan)
        } else {
            Err(PlanError::Invalid(issues))
        }
    }

    /// Read a plan file ([`RigPlan::from_json`] with the path in every error).
    pub fn load(path: &Path) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text).map_err(|e| PlanError::InFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// Check the content, then write the sealed plan atomically (temporary file in
    /// the same directory, then rename).
    pub fn save(&self, path: &Path) -> Result<(), PlanError> {
        let issues = self.check();
        if !issues.is_empty() {
            return Err(PlanError::Invalid(issues));
        }
        write_atomic(path, self.to_json().as_bytes()).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}
