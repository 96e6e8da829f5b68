//! HIL: watching the pour with `formwork rig monitor` — the simulator's loads follow
//! the plan's expected tensions as the fill rises, and the monitor infers the fill
//! from the tensions.

use formwork_tests::{apply_json, fast_rig, formwork, ring_plan, save_fixture, HilSim};

#[test]
fn monitor_follows_the_pour_to_full_without_alarms() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let rig = fast_rig(&plan);
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &["--fill-seconds", "1.0", "--noise-n", "0.05"],
    );
    let (code, _, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(0), "{stderr}");
    let out = formwork(&[
        "rig",
        "monitor",
        "--rig",
        rig_path.to_str().unwrap(),
        "--port",
        &sim.port,
        "--plan",
        plan_path.to_str().unwrap(),
        "--duration",
        "2.0",
        "--interval",
        "0.1",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let last = &v["last"];
    let fill = last["fill"].as_f64().unwrap();
    assert!(fill >= 0.99, "the pour is over after 1 s: fill {fill}");
    for (s, p) in last["strings"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&plan.strings)
    {
        let t = s["tension_n"].as_f64().unwrap();
        assert!(
            (t - p.tension_full_n).abs() <= 0.02 * p.tension_full_n,
            "{}: {t} N measured, {} N planned",
            p.id,
            p.tension_full_n
        );
        assert_eq!(s["state"], "Holding");
    }
    assert_eq!(v["alarms"].as_array().unwrap().len(), 0, "{v:#}");
    assert!(sim.events().iter().any(|e| e["event"] == "pour_started"));
}

#[test]
fn monitor_raises_an_alarm_when_a_tension_leaves_its_expectation() {
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(4);
    let rig = fast_rig(&plan);
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &rig);
    // 15 N on S2 (25 N at full fill, rating 50 N): off the expectation, not a fault.
    let sim = HilSim::start(
        dir.path(),
        &rig_path,
        Some(&plan_path),
        &["--fill-seconds", "0.5", "--tension-spike", "2@move+3.0:15"],
    );
    let (code, _, stderr) = apply_json(&plan_path, &rig_path, &sim.port);
    assert_eq!(code, Some(0), "{stderr}");
    let out = formwork(&[
        "--json",
        "rig",
        "monitor",
        "--rig",
        rig_path.to_str().unwrap(),
        "--port",
        &sim.port,
        "--plan",
        plan_path.to_str().unwrap(),
        "--duration",
        "4.0",
        "--interval",
        "0.05",
    ]);
    assert!(
        out.status.success(),
        "an alarm is not a fault: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let alarms: Vec<&str> = v["alarms"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| a.as_str())
        .collect();
    assert!(
        alarms.iter().any(|a| a.starts_with("W2 (S2): tension")),
        "{alarms:?}"
    );
    assert!(
        alarms.iter().all(|a| a.starts_with("W2")),
        "only the spiked string: {alarms:?}"
    );
}
