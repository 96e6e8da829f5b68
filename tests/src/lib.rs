//! Cross-crate end-to-end and hardware-in-the-loop tests live in `tests/tests/`; this
//! library holds what they share: the rig fixture, `hil_sim` as a child process with
//! the real `formwork` client run against it ([`hil`]), and the Python Modbus peer
//! ([`peer`]). The plans come from `formwork_rig::fixtures`, the same ones the host's
//! own tests use.
//!
//! The binaries (`hil_sim`, `formwork`) are the ones cargo builds next to the test
//! executables (`target/<profile>/`), rebuilt when stale ([`bins`]).

#![forbid(unsafe_code)]

pub mod bins;
pub mod hil;
pub mod peer;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use formwork_rig::description::RigDescription;
use formwork_rig::layout::{layout, LayoutDefaults};
use formwork_rig::plan::RigPlan;

pub use bins::bin;
pub use hil::{Hil, HilSim, Outcome};

/// The starting rig `formwork rig layout` writes for `plan`, with fast motion and a
/// short watchdog so that a test takes seconds.
pub fn fast_rig(plan: &RigPlan) -> RigDescription {
    let mut rig = layout(plan, &LayoutDefaults::default());
    rig.motion.max_velocity_m_s = 0.5;
    rig.motion.max_accel_m_s2 = 2.0;
    rig.motion.stop_decel_m_s2 = 5.0;
    rig.motion.homing_velocity_m_s = 0.1;
    rig.motion.watchdog_s = 1.0;
    rig.motion.arm_timeout_s = 30.0;
    rig.client.operation_timeout_s = 30.0;
    rig
}

/// Send signal `name` (e.g. `"INT"`) to process `pid`, through the shell's built-in
/// `kill` (present wherever `sh` is).
pub fn signal(pid: u32, name: &str) {
    let status = Command::new("sh")
        .arg("-c")
        .arg(format!("kill -{name} {pid}"))
        .status()
        .expect("run sh");
    assert!(status.success(), "kill -{name} {pid} failed");
}

/// Run the `formwork` binary with `args`.
pub fn formwork(args: &[&str]) -> Output {
    Command::new(bin("formwork"))
        .args(args)
        .output()
        .expect("run formwork")
}

/// A state-change event of `unit` into `to`.
pub fn is_state(e: &serde_json::Value, unit: u8, to: &str) -> bool {
    e["event"] == "state" && e["unit"] == unit && e["to"] == to
}

/// Save `plan` and `rig` into `dir` as plan.json and rig.toml; their paths.
pub fn save_fixture(dir: &Path, plan: &RigPlan, rig: &RigDescription) -> (PathBuf, PathBuf) {
    let (p, r) = (dir.join("plan.json"), dir.join("rig.toml"));
    plan.save(&p).expect("save plan.json");
    rig.save(&r).expect("save rig.toml");
    (p, r)
}

/// Report a missing peer: `SKIP: …` on stderr and `true` (the test returns), except
/// under `CI=true`, where a missing peer fails the test.
pub fn skip_without(peer: &str, why: &str) -> bool {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{peer} is required under CI=true: {why}");
    }
    eprintln!("SKIP: {peer} not available: {why}");
    true
}
