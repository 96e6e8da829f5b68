//! `hil_sim` as a child process, and [`Hil`]: a plan and its rig saved in a temporary
//! directory with `hil_sim` running on them, and the real `formwork rig …` commands
//! run against it.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

use formwork_rig::description::RigDescription;
use formwork_rig::fixtures::ring_plan;
use formwork_rig::plan::RigPlan;

use crate::{bin, fast_rig, save_fixture};

/// How long [`HilSim::wait_event`] waits on a simulator that logs nothing at all (not
/// even its `clock` event every simulated second): a hung process, not a slow one.
pub const HANG_GUARD: Duration = Duration::from_secs(300);

/// `hil_sim` running as a child process.
pub struct HilSim {
    /// In a cell so that a wait (which takes `&self`) can ask whether it exited.
    child: std::cell::RefCell<Child>,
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
            child: child.into(),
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

    /// The first event matching `pred`, waiting for it up to `within` of *simulated*
    /// time — read from the events' own stamps, the simulator's `clock` event every
    /// simulated second included — so that a loaded machine, which slows the simulator
    /// against the wall clock, does not shorten the wait. `None` when the simulator's
    /// time passed `within` since the call without it, or its process ended; a
    /// simulator that stops logging altogether is given up after [`HANG_GUARD`].
    pub fn wait_event(
        &self,
        within: Duration,
        pred: impl Fn(&serde_json::Value) -> bool,
    ) -> Option<serde_json::Value> {
        self.wait_event_from(0, within, pred)
    }

    /// [`HilSim::wait_event`] among the events after the first `skip` (those logged
    /// since a moment the caller counted them).
    pub fn wait_event_from(
        &self,
        skip: usize,
        within: Duration,
        pred: impl Fn(&serde_json::Value) -> bool,
    ) -> Option<serde_json::Value> {
        let wall = Instant::now();
        let mut from = None;
        loop {
            let events = self.events();
            if let Some(e) = events.iter().skip(skip).find(|e| pred(e)) {
                return Some(e.clone());
            }
            let now_s = events.last().and_then(|e| e["t_s"].as_f64()).unwrap_or(0.0);
            let from_s = *from.get_or_insert(now_s);
            let exited = !matches!(self.child.borrow_mut().try_wait(), Ok(None));
            if now_s - from_s > within.as_secs_f64() || exited || wall.elapsed() > HANG_GUARD {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// SIGTERM, then wait for the exit.
    pub fn terminate(mut self) -> ExitStatus {
        let child = self.child.get_mut();
        crate::signal(child.id(), "TERM");
        child.wait().expect("wait for hil_sim")
    }
}

impl Drop for HilSim {
    fn drop(&mut self) {
        let child = self.child.get_mut();
        let _ = child.kill();
        let _ = child.wait();
    }
}

/// What a `formwork …` run gave: exit code, stdout (and the JSON object on it, `Null`
/// when there is none) and stderr.
#[derive(Debug)]
pub struct Outcome {
    /// The exit code (`None`: killed by a signal).
    pub code: Option<i32>,
    /// Everything written to stdout.
    pub stdout: String,
    /// The one JSON object on stdout (with `--json`).
    pub json: serde_json::Value,
    /// Everything written to stderr.
    pub stderr: String,
}

impl From<Output> for Outcome {
    fn from(out: Output) -> Self {
        Outcome {
            code: out.status.code(),
            json: serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }
}

impl Outcome {
    /// The JSON of a run that must have succeeded (else: panic with its stderr).
    pub fn ok(&self) -> &serde_json::Value {
        assert_eq!(self.code, Some(0), "{}\n{:#}", self.stderr, self.json);
        &self.json
    }

    /// The JSON objects of a stream, one a line (`rig monitor --json`); lines that are
    /// not JSON are left out.
    pub fn json_lines(&self) -> Vec<serde_json::Value> {
        self.stdout
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect()
    }

    /// The JSON report's `devices` array.
    pub fn devices(&self) -> &[serde_json::Value] {
        self.json["devices"]
            .as_array()
            .map_or(&[], |d| d.as_slice())
    }
}

/// A plan and its rig saved as plan.json and rig.toml in a temporary directory, with
/// `hil_sim --plan plan.json` running on them.
pub struct Hil {
    /// The plan.
    pub plan: RigPlan,
    /// The rig description.
    pub rig: RigDescription,
    /// Where the plan is saved.
    pub plan_path: PathBuf,
    /// Where the rig description is saved.
    pub rig_path: PathBuf,
    /// The simulator (dropped, i.e. killed, before the directory goes).
    pub sim: HilSim,
    _dir: tempfile::TempDir,
}

impl Hil {
    /// [`ring_plan`]`(strings)` on its [`fast_rig`], changed by `tune`, with `hil_sim`
    /// started with `sim_args` besides `--rig` and `--plan`.
    pub fn ring(strings: usize, tune: impl FnOnce(&mut RigDescription), sim_args: &[&str]) -> Hil {
        Hil::of(ring_plan(strings), tune, sim_args)
    }

    /// `plan` on its [`fast_rig`], changed by `tune`, with `hil_sim` started with
    /// `sim_args` besides `--rig` and `--plan`.
    pub fn of(plan: RigPlan, tune: impl FnOnce(&mut RigDescription), sim_args: &[&str]) -> Hil {
        let mut rig = fast_rig(&plan);
        tune(&mut rig);
        let dir = tempfile::tempdir().expect("temp dir");
        let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
        let sim = HilSim::start(dir.path(), &rig_path, Some(&plan_path), sim_args);
        Hil {
            plan,
            rig,
            plan_path,
            rig_path,
            sim,
            _dir: dir,
        }
    }

    /// The plan file as a command-line argument.
    pub fn plan_arg(&self) -> &str {
        self.plan_path.to_str().expect("utf-8 temp path")
    }

    /// `formwork rig SUB --rig RIG --port PORT ARGS…`.
    pub fn command(&self, sub: &str, args: &[&str]) -> Command {
        let mut cmd = Command::new(bin("formwork"));
        cmd.args(["rig", sub])
            .arg("--rig")
            .arg(&self.rig_path)
            .args(["--port", &self.sim.port])
            .args(args);
        cmd
    }

    /// `formwork rig SUB --rig RIG --port PORT ARGS… --json`, run to its end.
    pub fn run(&self, sub: &str, args: &[&str]) -> Outcome {
        let mut cmd = self.command(sub, args);
        cmd.arg("--json");
        cmd.output().expect("run formwork").into()
    }

    /// `formwork rig apply PLAN … --json`.
    pub fn apply(&self) -> Outcome {
        self.run("apply", &[self.plan_arg()])
    }

    /// `formwork rig status --plan PLAN … --json`.
    pub fn status(&self) -> Outcome {
        self.run("status", &["--plan", self.plan_arg()])
    }

    /// `formwork rig apply PLAN …` in the background (stdout discarded, stderr piped),
    /// returned once every unit `1..=last` moves (each waited for on the event log: the
    /// host writes targets as each device gets there, in no fixed order).
    pub fn apply_until_moving(&self, last: u8) -> Child {
        let host = self
            .command("apply", &[self.plan_arg()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start formwork rig apply");
        for unit in 1..=last {
            let moving = self.sim.wait_event(Duration::from_secs(60), |e| {
                crate::is_state(e, unit, "Moving")
            });
            assert!(moving.is_some(), "unit {unit} started moving");
        }
        host
    }

    /// Assert that every device in `report` holds within the verify tolerance and
    /// failed nothing.
    pub fn assert_holding(&self, report: &Outcome) {
        let devices = report.devices();
        assert!(!devices.is_empty(), "no devices in {:#}", report.json);
        for d in devices {
            self.assert_device_holds(d);
        }
    }

    /// Assert that device `d` of a report holds within the verify tolerance and failed
    /// nothing.
    pub fn assert_device_holds(&self, d: &serde_json::Value) {
        assert!(d["failure"].is_null(), "{d}");
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        let err = d["error_m"].as_f64().expect("error_m");
        assert!(
            err.abs() <= self.rig.motion.verify_tolerance_m,
            "{} off by {err} m",
            d["device"]
        );
    }
}
