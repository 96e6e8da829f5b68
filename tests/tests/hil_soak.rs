//! HIL soak: 8 winches, 30 cycles of apply → pour → monitor → stop → re-apply on one
//! simulated rig, alternating two plans, under 1 % bit flips, 5 % lost and 2 % delayed
//! replies, two reboots and one stall. From the simulator's event log it checks that
//! every move the firmware made was commanded for the plan it held, that no length left
//! the travel, that every fault reached the host's output, and that nothing homed under
//! load. The pours are short (0.5 s filling, 1.5 s full) so that the run stays within
//! minutes; the cycle count is the point.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use formwork_rig::fixtures::ring_plan;
use formwork_rig::plan::RigPlan;
use formwork_tests::{Hil, Outcome};
use serde_json::Value;

const CYCLES: usize = 30;
const DEVICES: usize = 8;
/// Attempts at setting the rig in one cycle (a fault or a reboot costs one or two).
const ATTEMPTS: usize = 6;
/// Simulated time any one awaited event may take.
const WAIT: Duration = Duration::from_secs(60);

/// The 8-string ring with short strings (0.12 … 0.155 m), so that homing (at most
/// 0.1 m/s, from there to the 50 mm end stop) and moves take about a second;
/// `longer_m` added to every string.
fn short_ring(longer_m: f64) -> RigPlan {
    let mut plan = ring_plan(DEVICES);
    for (i, s) in plan.strings.iter_mut().enumerate() {
        s.unloaded_length_m = 0.12 + 0.005 * i as f64 + longer_m;
    }
    plan.seal()
}

/// Everything the host printed, to look faults up in.
#[derive(Default)]
struct Reported(Vec<Outcome>);

impl Reported {
    fn keep(&mut self, out: Outcome) -> &Outcome {
        self.0.push(out);
        self.0.last().expect("just pushed")
    }

    /// Whether some output named `fault` for `device` (a report row or its stderr).
    fn names(&self, device: &str, fault: &str) -> bool {
        self.0.iter().any(|o| {
            o.devices()
                .iter()
                .any(|d| d["device"] == device && d.to_string().contains(fault))
                || o.stderr
                    .lines()
                    .any(|l| l.contains(device) && l.contains(fault))
        })
    }
}

struct Soak {
    hil: Hil,
    plans: [(RigPlan, PathBuf); 2],
    reported: Reported,
    _dir: tempfile::TempDir,
}

impl Soak {
    fn events(&self) -> Vec<Value> {
        self.hil.sim.events()
    }

    /// Wait until the simulator has logged `count` events named `name`.
    fn wait_count(&self, name: &str, count: usize) -> bool {
        loop {
            let events = self.events();
            if events.iter().filter(|e| e["event"] == name).count() >= count {
                return true;
            }
            let next = self
                .hil
                .sim
                .wait_event_from(events.len(), WAIT, |e| e["event"] == name);
            if next.is_none() {
                return false;
            }
        }
    }

    fn run(&mut self, sub: &str, args: &[&str]) -> &Outcome {
        let out = self.hil.run(sub, args);
        self.reported.keep(out)
    }

    /// Set plan `k` (`--replace`: the rig holds the other one), clearing faults and
    /// waiting out a pour that loads a device which lost its homing.
    fn set(&mut self, k: usize) {
        let path = self.plans[k].1.to_str().expect("utf-8 path").to_string();
        for _ in 0..ATTEMPTS {
            let n = self.events().len();
            let code = self.run("apply", &[&path, "--replace"]).code;
            match code {
                Some(0) => return,
                Some(7) => {
                    self.run("clear", &[]);
                }
                Some(6) => {
                    let ended = self
                        .hil
                        .sim
                        .wait_event_from(n, WAIT, |e| e["event"] == "pour_ended");
                    assert!(
                        ended.is_some(),
                        "a refused apply waits for the pour to end: {}",
                        self.reported.0.last().unwrap().stderr
                    );
                }
                other => panic!(
                    "rig apply exited {other:?}: {}",
                    self.reported.0.last().unwrap().stderr
                ),
            }
        }
        panic!("plan {k} not set in {ATTEMPTS} attempts");
    }
}

#[test]
fn thirty_cycles_under_faults_move_only_as_planned() {
    let started = Instant::now();
    let plan_a = short_ring(0.0);
    let dir = tempfile::tempdir().unwrap();
    let plan_b = short_ring(0.003);
    let path_b = dir.path().join("plan_b.json");
    plan_b.save(&path_b).unwrap();
    let hil = Hil::of(
        plan_a.clone(),
        |rig| {
            rig.motion.max_velocity_m_s = 0.5;
            rig.motion.max_accel_m_s2 = 5.0;
            rig.motion.stop_decel_m_s2 = 10.0;
            rig.motion.watchdog_s = 60.0;
        },
        &[
            "--fill-seconds",
            "0.5",
            "--pour-hold",
            "1.5",
            "--corrupt-rate",
            "0.01",
            "--drop-rate",
            "0.05",
            "--delay-rate",
            "0.02",
            "--reboot",
            "3@pour+0.2",
            "--reboot",
            "6@40",
            "--stall",
            "5@move+0.05:0.3",
        ],
    );
    let path_a = hil.plan_path.clone();
    let mut soak = Soak {
        hil,
        plans: [(plan_a, path_a), (plan_b, path_b)],
        reported: Reported::default(),
        _dir: dir,
    };
    let mut quiet_reapplies = 0;
    for cycle in 0..CYCLES {
        let k = cycle % 2;
        soak.set(k);
        let n = soak.events().len();
        let poured = soak
            .hil
            .sim
            .wait_event_from(n.saturating_sub(DEVICES * 4), WAIT, |e| {
                e["event"] == "pour_started"
            });
        assert!(poured.is_some(), "cycle {cycle}: the pour started");
        let path = soak.plans[k].1.to_str().unwrap().to_string();
        soak.run("status", &["--plan", &path]);
        soak.run("stop", &[]);
        let before = soak.events().len();
        let again = soak.run("apply", &[&path]);
        let code = again.code;
        if code == Some(0) {
            assert!(
                again.devices().iter().all(|d| d["resumed"] == true),
                "cycle {cycle}: {:#}",
                again.json
            );
            let moved: Vec<Value> = soak.events()[before..]
                .iter()
                .filter(|e| e["event"] == "state" && (e["to"] == "Homing" || e["to"] == "Moving"))
                .cloned()
                .collect();
            assert!(moved.is_empty(), "cycle {cycle}: re-apply moved {moved:?}");
            quiet_reapplies += 1;
        } else {
            // A reboot or a fault in this cycle: refused or failed, never moved blindly.
            assert!(
                matches!(code, Some(6 | 7)),
                "cycle {cycle}: {}",
                again.stderr
            );
        }
        assert!(
            soak.wait_count("pour_ended", cycle + 1),
            "cycle {cycle}: the pour ended"
        );
    }
    // A re-apply that meets lost or corrupted replies beyond the client's retries
    // exits 7 without moving, the safe outcome, so how many are quiet depends on
    // the fault draw as well as on the reboots and the stall; most must be.
    assert!(
        quiet_reapplies >= CYCLES / 2,
        "{quiet_reapplies} quiet re-applies"
    );

    let Soak {
        hil,
        plans,
        reported,
        ..
    } = soak;
    let limit = hil.rig.motion.homing_tension_limit_n;
    let tolerance = hil.rig.motion.stall_tolerance_m;
    let sim_events = {
        let events_path = hil.sim.events.clone();
        let status = hil.sim.terminate();
        assert!(status.success(), "hil_sim exits cleanly");
        std::fs::read_to_string(events_path)
            .unwrap()
            .lines()
            .filter_map(|l| serde_json::from_str::<Value>(l).ok())
            .collect::<Vec<_>>()
    };
    let device = |e: &Value| e["device"].as_str().unwrap_or_default().to_string();
    let mut moves = 0;
    let mut faults = Vec::new();
    for e in sim_events.iter().filter(|e| e["event"] == "state") {
        let (to, dev) = (&e["to"], device(e));
        if to == "Moving" {
            moves += 1;
            let held = e["plan_id"].as_i64().unwrap();
            let (plan, _) = plans
                .iter()
                .find(|(p, _)| i64::from(p.plan_id() as i32) == held)
                .unwrap_or_else(|| panic!("{dev} moved for plan id {held:#x}: {e}"));
            let serves = hil
                .rig
                .devices
                .iter()
                .find(|d| d.id == dev)
                .unwrap()
                .serves
                .clone();
            let string = plan.string(serves.as_deref().unwrap()).unwrap();
            let target = e["target_m"].as_f64().unwrap();
            assert!(
                (target - string.unloaded_length_m).abs() < 1e-6,
                "{dev} moved to {target} m, its plan says {} m: {e}",
                string.unloaded_length_m
            );
        }
        if to == "Homing" {
            let t = e["tension_n"].as_f64().unwrap();
            assert!(t <= limit, "{dev} homed under {t} N: {e}");
        }
        if to == "Fault" {
            assert_ne!(e["fault"], "HomingUnderLoad", "{e}");
            faults.push((dev, e["fault"].as_str().unwrap().to_string()));
        }
    }
    assert!(moves >= CYCLES * DEVICES, "{moves} moves");
    assert!(
        faults.iter().any(|(_, f)| f == "Stall"),
        "the injected stall faulted: {faults:?}"
    );
    for (dev, fault) in &faults {
        assert!(
            reported.names(dev, fault),
            "the host never reported {fault} on {dev}"
        );
    }
    let reboots = sim_events
        .iter()
        .filter(|e| e["event"] == "reboot_injected")
        .count();
    assert_eq!(reboots, 2);
    let summaries: Vec<&Value> = sim_events
        .iter()
        .filter(|e| e["event"] == "summary")
        .collect();
    assert_eq!(summaries.len(), DEVICES);
    for s in summaries {
        let lo = s["home_length_m"].as_f64().unwrap() - tolerance;
        let hi = s["travel_m"].as_f64().unwrap() + tolerance;
        let (min, max) = (
            s["min_length_m"].as_f64().unwrap(),
            s["max_length_m"].as_f64().unwrap(),
        );
        assert!(min >= lo && max <= hi, "left the travel {lo}..{hi}: {s}");
    }
    eprintln!(
        "soak: {CYCLES} cycles, {moves} moves, {} faults, {quiet_reapplies} quiet re-applies in {:.1} s",
        faults.len(),
        started.elapsed().as_secs_f64()
    );
}
