//! HIL: watching the pour with `formwork rig monitor` — the simulator's loads follow
//! the plan's expected tensions as the fill rises, and the monitor infers the fill
//! from the tensions.

use formwork_tests::Hil;

/// A 4-winch ring applied with `hil_sim SIM_ARGS`, then `formwork rig monitor` for
/// `duration` s polling every `interval` s; the monitor's JSON.
fn monitor_after_apply(
    sim_args: &[&str],
    duration: &str,
    interval: &str,
) -> (Hil, serde_json::Value) {
    let hil = Hil::ring(4, |_| {}, sim_args);
    hil.apply().ok();
    let watched = hil.run(
        "monitor",
        &[
            "--plan",
            hil.plan_arg(),
            "--duration",
            duration,
            "--interval",
            interval,
        ],
    );
    // An alarm is not a fault: the monitor exits 0 either way.
    let json = watched.ok().clone();
    (hil, json)
}

#[test]
fn monitor_follows_the_pour_to_full_without_alarms() {
    // A 3 s pour: fast for a cast, slow enough that the tens of milliseconds between
    // the reads of one poll (more on a loaded machine) stay far inside the alarm band.
    let (hil, v) = monitor_after_apply(
        &["--fill-seconds", "3.0", "--noise-n", "0.05"],
        "4.0",
        "0.1",
    );
    let last = &v["last"];
    let fill = last["fill"].as_f64().unwrap();
    assert!(fill >= 0.99, "the pour is over after 3 s: fill {fill}");
    let strings = last["strings"].as_array().unwrap();
    assert_eq!(strings.len(), hil.plan.strings.len());
    for (s, p) in strings.iter().zip(&hil.plan.strings) {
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
    assert!(hil
        .sim
        .events()
        .iter()
        .any(|e| e["event"] == "pour_started"));
}

#[test]
fn monitor_raises_an_alarm_when_a_tension_leaves_its_expectation() {
    // Full at once (no transient to alarm on), then 15 N on S2 (25 N at full fill,
    // rating 50 N): off the expectation, not a fault.
    let (_hil, v) = monitor_after_apply(
        &["--fill-seconds", "0", "--tension-spike", "2@move+3.0:15"],
        "4.0",
        "0.05",
    );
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
