//! HIL: `rig apply` on a rig that is already set — the issue-23 scenario of a crew
//! restarting the host mid-pour. The same plan is verified without motion; another plan
//! or a loaded device is refused unless `--replace`, which still never homes under load.

use formwork_rig::applied::AppliedRecord;
use formwork_rig::fixtures::ring_plan;
use formwork_rig::plan::RigPlan;
use formwork_tests::{Hil, Outcome};

/// A 4-winch ring mid-pour: applied, the pour (`fill_seconds` long) under way, polled by
/// status reads until every cord pulls at least twice the homing limit.
fn loaded_ring(sim_args: &[&str]) -> Hil {
    let hil = Hil::ring(4, |rig| rig.motion.watchdog_s = 30.0, sim_args);
    hil.apply().ok();
    let limit = hil.rig.motion.homing_tension_limit_n;
    let loaded = (0..500).any(|_| {
        let status = hil.status();
        status.devices().len() == 4
            && status
                .devices()
                .iter()
                .all(|d| d["status"]["tension_n"].as_f64().unwrap_or(0.0) > 2.0 * limit)
    });
    assert!(loaded, "the pour never loaded every cord");
    hil
}

/// State changes the simulator logged so far.
fn state_changes(hil: &Hil) -> Vec<serde_json::Value> {
    hil.sim
        .events()
        .into_iter()
        .filter(|e| e["event"] == "state")
        .collect()
}

/// The ring plan with every string 5 mm longer: another plan id.
fn other_plan(dir: &std::path::Path) -> (RigPlan, std::path::PathBuf) {
    let mut plan = ring_plan(4);
    for s in &mut plan.strings {
        s.unloaded_length_m += 0.005;
    }
    let plan = plan.seal();
    let path = dir.join("other.json");
    plan.save(&path).unwrap();
    (plan, path)
}

fn refused(out: &Outcome, needles: &[&str]) {
    assert_eq!(out.code, Some(6), "{}", out.stderr);
    for n in needles {
        assert!(out.stderr.contains(n), "{n:?} not in {}", out.stderr);
    }
}

#[test]
fn reapplying_the_held_plan_mid_pour_verifies_without_motion() {
    let hil = loaded_ring(&["--fill-seconds", "8"]);
    let record = AppliedRecord::load(&AppliedRecord::path_for(&hil.rig_path))
        .unwrap()
        .expect("apply records what it set");
    assert_eq!(record.plan_id, format!("{:#010x}", hil.plan.plan_id()));
    assert_eq!(record.devices.len(), 4);
    let before = state_changes(&hil);
    let again = hil.apply();
    again.ok();
    hil.assert_holding(&again);
    for d in again.devices() {
        assert_eq!(d["resumed"], true, "{d}");
    }
    assert_eq!(again.json["bus"]["exceptions"], 0);
    assert_eq!(
        state_changes(&hil),
        before,
        "nothing moved, nothing disarmed"
    );

    // `rig home` on the loaded rig is refused before anything is sent.
    refused(
        &hil.run("home", &[]),
        &["nothing moved", "device W1 is loaded"],
    );
    assert_eq!(state_changes(&hil), before);
}

#[test]
fn another_plan_on_a_loaded_rig_is_refused_and_replace_never_homes() {
    let hil = loaded_ring(&["--fill-seconds", "8"]);
    let dir = tempfile::tempdir().unwrap();
    let (other, path) = other_plan(dir.path());
    let before = state_changes(&hil);
    let out = hil.run("apply", &[path.to_str().unwrap()]);
    refused(
        &out,
        &[
            "nothing moved",
            &format!("device W2 holds plan {:#010x}", hil.plan.plan_id()),
            "device W3 is loaded",
            "--replace",
        ],
    );
    assert_eq!(state_changes(&hil), before);

    let replaced = hil.run("apply", &[path.to_str().unwrap(), "--replace"]);
    let report = replaced.ok();
    assert_eq!(report["plan_id"], format!("{:#010x}", other.plan_id()));
    for (d, s) in replaced.devices().iter().zip(&other.strings) {
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        let off = d["status"]["measured_length_m"].as_f64().unwrap() - s.unloaded_length_m;
        assert!(off.abs() <= hil.rig.motion.verify_tolerance_m, "{d}");
    }
    let after = state_changes(&hil);
    let new = &after[before.len()..];
    assert!(
        new.iter().any(|e| e["to"] == "Moving"),
        "moved to the new plan"
    );
    assert!(
        new.iter().all(|e| e["to"] != "Homing"),
        "--replace homed a loaded device: {new:?}"
    );
    for e in new.iter().filter(|e| e["to"] == "Moving") {
        assert_eq!(e["plan_id"], other.plan_id() as i32, "{e}");
    }
}

#[test]
fn a_device_that_rebooted_under_load_is_not_homed_even_with_replace() {
    let hil = loaded_ring(&["--fill-seconds", "8", "--reboot", "2@pour+0.2"]);
    let out = hil.apply();
    refused(&out, &["device W2 is loaded", "device W2 restarted"]);
    let replaced = hil.run("apply", &[hil.plan_arg(), "--replace"]);
    refused(&replaced, &["device W2 is loaded", "it is not homed"]);
    let homing = state_changes(&hil)
        .into_iter()
        .filter(|e| e["to"] == "Homing" && e["tension_n"].as_f64().unwrap_or(0.0) > 1.0)
        .count();
    assert_eq!(homing, 0, "nothing homed under load");
}
