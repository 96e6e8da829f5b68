//! The record `rig apply` leaves beside the rig description: which plan it set and the
//! boot counter each controller had then, so that a later `rig apply` of the same plan
//! (a crew restarting the host mid-pour) can tell "still holds it" from "rebooted since".
//!
//! For `rig.toml` it is `rig.applied.json`, written atomically after every apply that
//! set at least one device. It is evidence, not a requirement: without it (another
//! computer, a deleted file) the plan id each controller holds — which a reboot resets
//! to 0 — decides alone.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::client::OpReport;

/// One device as it was when the plan was set.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct AppliedDevice {
    /// Device id.
    pub device: String,
    /// Modbus unit id.
    pub unit: u8,
    /// Its `BOOT_COUNT` when it was verified holding the plan.
    pub boot_count: u16,
}

/// The plan last set on a rig and the devices that hold it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct AppliedRecord {
    /// The plan id, as `rig apply` prints it (`0x…`).
    pub plan_id: String,
    /// Every device verified holding it.
    pub devices: Vec<AppliedDevice>,
}

/// Why a record could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum AppliedError {
    /// Reading failed (other than the file being absent).
    #[error("cannot read {path}: {source}")]
    Read {
        /// The record.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a record.
    #[error("{path} is not an apply record: {source}")]
    Parse {
        /// The record.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
    /// Writing failed; the previous record is unchanged.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The record.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// The plan id as printed and recorded.
pub fn plan_id_text(plan_id: u32) -> String {
    format!("{plan_id:#010x}")
}

impl AppliedRecord {
    /// Where the record of the rig described by `rig_path` lives.
    pub fn path_for(rig_path: &Path) -> PathBuf {
        rig_path.with_extension("applied.json")
    }

    /// The record at `path`; `None` when there is none.
    pub fn load(path: &Path) -> Result<Option<AppliedRecord>, AppliedError> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => {
                return Err(AppliedError::Read {
                    path: path.into(),
                    source,
                })
            }
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|source| AppliedError::Parse {
                path: path.into(),
                source,
            })
    }

    /// The devices of `report` that hold `plan_id` (succeeded), with their boot counters.
    pub fn from_report(plan_id: u32, report: &OpReport) -> AppliedRecord {
        AppliedRecord {
            plan_id: plan_id_text(plan_id),
            devices: report
                .devices
                .iter()
                .filter(|d| d.failure.is_none())
                .filter_map(|d| {
                    Some(AppliedDevice {
                        device: d.device.clone(),
                        unit: d.unit,
                        boot_count: d.status.as_ref()?.boot_count,
                    })
                })
                .collect(),
        }
    }

    /// The boot counter per unit this record expects of `plan_id` (empty for another plan).
    pub fn expected_boots(&self, plan_id: u32) -> BTreeMap<u8, u16> {
        if self.plan_id != plan_id_text(plan_id) {
            return BTreeMap::new();
        }
        self.devices
            .iter()
            .map(|d| (d.unit, d.boot_count))
            .collect()
    }

    /// Write the record to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<(), AppliedError> {
        let mut text = serde_json::to_string_pretty(self).map_err(|e| AppliedError::Write {
            path: path.into(),
            source: e.into(),
        })?;
        text.push('\n');
        formwork_atomic::write_atomic(path, text.as_bytes()).map_err(|source| AppliedError::Write {
            path: path.into(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_expects_only_its_own_plan() {
        let dir = tempfile::tempdir().unwrap();
        let rig = dir.path().join("rig.toml");
        let path = AppliedRecord::path_for(&rig);
        assert_eq!(path, dir.path().join("rig.applied.json"));
        assert!(AppliedRecord::load(&path).unwrap().is_none());
        let record = AppliedRecord {
            plan_id: plan_id_text(0xDEAD_BEEF),
            devices: vec![AppliedDevice {
                device: "W1".into(),
                unit: 1,
                boot_count: 7,
            }],
        };
        record.save(&path).unwrap();
        let back = AppliedRecord::load(&path).unwrap().unwrap();
        assert_eq!(back, record);
        assert_eq!(back.expected_boots(0xDEAD_BEEF).get(&1), Some(&7));
        assert!(back.expected_boots(0x1234).is_empty());
        std::fs::write(&path, "{").unwrap();
        let err = AppliedRecord::load(&path).unwrap_err().to_string();
        assert!(
            err.contains("rig.applied.json is not an apply record"),
            "{err}"
        );
    }
}
