//! Cross-crate end-to-end and hardware-in-the-loop tests live in `tests/tests/`; this
//! library holds what they share: plan and rig fixtures, and `hil_sim` as a child
//! process.
//!
//! The binaries (`hil_sim`, `formwork`) are the ones `cargo test --workspace` builds
//! next to the test executables (`target/<profile>/`).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

use formwork::rig::description::RigDescription;
use formwork::rig::layout::{layout, LayoutDefaults};
use formwork::rig::plan::*;

/// Path of a workspace binary built beside the running test.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("test executables live in target/<profile>/deps");
    let path = dir.join(name);
    assert!(
        path.exists(),
        "{} is missing: run `cargo test --workspace --release` (or `cargo build --release -p {name}`)",
        path.display()
    );
    path
}

/// A plan with `n` strings on a ring of radius 0.4 m, anchors 0.5 m above the
/// suspension; string i is `S{i+1}` with unloaded length 0.3 + 0.04·i m and full
/// tension 20 + 5·i N, rising quadratically with the fill. No planes or cables.
pub fn ring_plan(n: usize) -> RigPlan {
    let strings = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let (x, y) = (0.4 * a.cos(), 0.4 * a.sin());
            let full = 20.0 + 5.0 * i as f64;
            StringSupport {
                id: format!("S{}", i + 1),
                anchor_m: [x, y, 0.5],
                attachment: Attachment {
                    panel: i % 2,
                    panel_point_m: [0.1, 0.02 * i as f64],
                    point_m: [0.5 * x, 0.5 * y, -0.2],
                },
                unloaded_length_m: 0.3 + 0.04 * i as f64,
                tension_full_n: full,
                tension_by_fill_n: FILL_FRACTIONS.map(|f| full * f * f),
            }
        })
        .collect();
    RigPlan {
        schema_version: PLAN_SCHEMA_VERSION,
        checksum: String::new(),
        model: ModelInfo {
            name: format!("ring{n}"),
            source_units: "m".into(),
        },
        units: PlanUnits::Si,
        frame: RigFrame {
            d: [0.0, 0.0, 1.0],
            x_axis: [1.0, 0.0, 0.0],
            origin_design_m: [0.0, 0.0, 0.0],
            base_z_m: -1.0,
        },
        suspension: Suspension {
            points_m: vec![[0.2, 0.0, 0.0], [0.0, 0.2, 0.0], [-0.2, 0.0, 0.0]],
            polygon_m: vec![[0.2, 0.0], [0.0, 0.2], [-0.2, 0.0]],
        },
        fill: Fill {
            level_m: 0.0,
            volume_m3: 0.02,
            density_kg_m3: 1500.0,
            mass_kg: 30.0,
        },
        strings,
        planes: vec![],
        cables: vec![],
    }
    .seal()
}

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

/// `hil_sim` running as a child process.
pub struct HilSim {
    child: Child,
    /// The pseudo-terminal to open.
    pub port: String,
    /// Its JSON-lines event log.
    pub events: PathBuf,
}

impl HilSim {
    /// Start `hil_sim --rig RIG [--plan PLAN] --events DIR/events.jsonl EXTRA…` and
    /// wait for the path it prints.
    pub fn start(dir: &Path, rig: &Path, plan: Option<&Path>, extra: &[&str]) -> HilSim {
        let events = dir.join("events.jsonl");
        let mut cmd = Command::new(bin("hil_sim"));
        cmd.arg("--rig").arg(rig).arg("--events").arg(&events);
        if let Some(p) = plan {
            cmd.arg("--plan").arg(p);
        }
        cmd.args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        let mut child = cmd.spawn().expect("start hil_sim");
        let stdout = child.stdout.take().expect("hil_sim stdout");
        let mut line = String::new();
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("read the pseudo-terminal path");
        let port = line.trim().to_string();
        assert!(port.starts_with("/dev/"), "hil_sim printed {line:?}");
        HilSim {
            child,
            port,
            events,
        }
    }

    /// The events logged so far.
    pub fn events(&self) -> Vec<serde_json::Value> {
        std::fs::read_to_string(&self.events)
            .unwrap_or_default()
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect()
    }

    /// Wait up to `timeout` for an event matching `pred`.
    pub fn wait_event(
        &self,
        timeout: Duration,
        pred: impl Fn(&serde_json::Value) -> bool,
    ) -> Option<serde_json::Value> {
        let start = Instant::now();
        while start.elapsed() < timeout {
            if let Some(e) = self.events().into_iter().find(&pred) {
                return Some(e);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }

    /// SIGTERM, then wait for the exit.
    pub fn terminate(mut self) -> ExitStatus {
        signal(self.child.id(), "TERM");
        self.child.wait().expect("wait for hil_sim")
    }
}

impl Drop for HilSim {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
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

/// `formwork rig apply PLAN --rig RIG --port PORT --json`, its exit code and JSON.
pub fn apply_json(plan: &Path, rig: &Path, port: &str) -> (Option<i32>, serde_json::Value, String) {
    let out = formwork(&[
        "rig",
        "apply",
        plan.to_str().expect("utf-8 path"),
        "--rig",
        rig.to_str().expect("utf-8 path"),
        "--port",
        port,
        "--json",
    ]);
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (
        out.status.code(),
        json,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `formwork rig status --rig RIG --port PORT --json`.
pub fn status_json(rig: &Path, port: &str) -> serde_json::Value {
    let out = formwork(&[
        "rig",
        "status",
        "--rig",
        rig.to_str().expect("utf-8 path"),
        "--port",
        port,
        "--json",
    ]);
    serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null)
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

/// A Python interpreter that imports `modules`: `$FORMWORK_PYTHON`, the CI venv
/// (`.ci/venv`), or `python3` on the PATH.
pub fn python_with(modules: &[&str]) -> Option<PathBuf> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.ci/venv/bin/python3");
    let candidates = std::env::var_os("FORMWORK_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([venv, PathBuf::from("python3")]);
    let probe = format!("import {}", modules.join(", "));
    candidates.into_iter().find(|py| {
        Command::new(py)
            .args(["-c", &probe])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    })
}

/// Whether `program` runs (`program -V` exits).
pub fn have_program(program: &str) -> bool {
    Command::new(program)
        .arg("-V")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

/// The shared register map as JSON for the Python peer: name, address, words,
/// access, range and default of every register.
pub fn register_map_json() -> String {
    use formwork_shared::registers::{Access, REGISTERS};
    let regs: Vec<serde_json::Value> = REGISTERS
        .iter()
        .map(|r| {
            serde_json::json!({
                "name": r.name,
                "addr": r.addr,
                "words": r.kind.words(),
                "access": if r.access == Access::ReadWrite { "rw" } else { "ro" },
                "min": r.min,
                "max": r.max,
                "default": r.default,
            })
        })
        .collect();
    serde_json::Value::Array(regs).to_string()
}

/// The Python peer script.
pub fn peer_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("python/modbus_peer.py")
}
