//! The simulator's event log: one JSON object per line (state changes, injected
//! faults, the start of the pour), stamped with simulation time — what tests read to
//! check what the firmware did and when.

use std::io::Write;

use serde_json::{Map, Value};

use crate::sim::Node;

/// Where events go: an optional JSON-lines file, and always the tracing log.
pub struct EventLog {
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl EventLog {
    /// Log to `path` (JSON lines) when given.
    pub fn new(path: Option<&std::path::Path>) -> std::io::Result<Self> {
        let file = match path {
            Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p)?)),
            None => None,
        };
        Ok(Self { file })
    }

    /// Record `event` at `t_us` for `node` (if any) with extra fields.
    pub fn log(&mut self, t_us: u64, node: Option<&Node>, event: &str, fields: &[(&str, Value)]) {
        let mut obj = Map::new();
        obj.insert("t_s".into(), (t_us as f64 * 1e-6).into());
        obj.insert("event".into(), event.into());
        if let Some(n) = node {
            obj.insert("unit".into(), n.config.unit_id.into());
            obj.insert("device".into(), n.id.clone().into());
        }
        for (k, v) in fields {
            obj.insert((*k).into(), v.clone());
        }
        let line = Value::Object(obj).to_string();
        tracing::info!(target: "hil_sim", "{line}");
        if let Some(f) = self.file.as_mut() {
            // A full disk must not stop the simulated rig; the tracing log still has it.
            let _ = writeln!(f, "{line}").and_then(|()| f.flush());
        }
    }
}
