//! HIL: watching the pour with `formwork rig monitor` — the simulator's loads follow
//! the plan's expected tensions as the fill rises, and the monitor infers the fill
//! from the tensions.

use formwork_tests::Hil;

/// A 4-winch ring on a bus of `baud` applied with `hil_sim SIM_ARGS`, then
/// `formwork rig monitor` for `duration` s polling every `interval` s; the monitor's
/// JSON.
fn monitor_after_apply(
    baud: u32,
    sim_args: &[&str],
    duration: &str,
    interval: &str,
) -> (Hil, serde_json::Value) {
    let hil = Hil::ring(4, |r| r.bus.baud = baud, sim_args);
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

/// A 1 s pour on a bus of `baud` watched to its end: every string at its full
/// tension, Holding, read one after another, and no alarm at all; the last poll's
/// strings.
fn watch_a_fast_pour(baud: u32) -> Vec<serde_json::Value> {
    let (hil, v) = monitor_after_apply(
        baud,
        &["--fill-seconds", "1.0", "--noise-n", "0.05"],
        "2.5",
        "0.1",
    );
    let last = &v["last"];
    let fill = last["fill"].as_f64().unwrap();
    assert!(fill >= 0.99, "the pour is over after 1 s: fill {fill}");
    let strings = last["strings"].as_array().unwrap();
    assert_eq!(strings.len(), hil.plan.strings.len());
    let mut read_at = f64::NEG_INFINITY;
    for (s, p) in strings.iter().zip(&hil.plan.strings) {
        let t = s["tension_n"].as_f64().unwrap();
        assert!(
            (t - p.tension_full_n).abs() <= 0.02 * p.tension_full_n,
            "{}: {t} N measured, {} N planned",
            p.id,
            p.tension_full_n
        );
        assert_eq!(s["state"], "Holding");
        let at = s["at_s"].as_f64().unwrap();
        assert!(at > read_at, "read one after another: {last:#}");
        read_at = at;
    }
    assert_eq!(v["alarms"].as_array().unwrap().len(), 0, "{v:#}");
    assert!(hil
        .sim
        .events()
        .iter()
        .any(|e| e["event"] == "pour_started"));
    strings.clone()
}

#[test]
fn monitor_follows_a_fast_pour_to_full_without_alarms() {
    // The reads of one poll lie tens of milliseconds apart (more on a loaded
    // machine) while the fill rises by a tenth every 0.1 s; each reading is compared
    // with the expectation at its own instant.
    watch_a_fast_pour(115_200);
}

#[test]
fn monitor_follows_a_fast_pour_read_over_a_slow_bus_without_alarms() {
    // At 9600 baud a status read takes ~80 ms of wire time: the four reads of a poll
    // span a quarter of the pour, and one fill for the whole poll would put the first
    // and last strings in alarm.
    let strings = watch_a_fast_pour(9600);
    let at = |i: usize| strings[i]["at_s"].as_f64().unwrap();
    assert!(at(3) - at(0) >= 0.2, "{strings:#?}");
}

#[test]
fn monitor_alarms_on_the_one_string_off_during_a_fast_pour() {
    // During a 1 s pour: 12 N more on S2 from 0.3 s (fill 0.3..0.6, 2..9 N
    // expected), 10 N less on S4 from 0.8 s (fill 0.8 to full, 22..35 N), each for
    // 0.3 s — longer than a poll, so every one is read while it lasts.
    let (_hil, v) = monitor_after_apply(
        115_200,
        &[
            "--fill-seconds",
            "1.0",
            "--tension-spike",
            "2@pour+0.3:12:0.3",
            "--tension-spike",
            "4@pour+0.8:-10:0.3",
        ],
        "2.0",
        "0.05",
    );
    let alarms = alarms(&v);
    for id in ["W2 (S2): tension", "W4 (S4): tension"] {
        assert!(alarms.iter().any(|a| a.starts_with(id)), "{id}: {alarms:?}");
    }
    assert!(
        alarms
            .iter()
            .all(|a| a.starts_with("W2") || a.starts_with("W4")),
        "only the strings off: {alarms:?}"
    );
    let w4: Vec<f64> = alarms
        .iter()
        .filter(|a| a.starts_with("W4"))
        .filter_map(|a| a.split("tension ").nth(1)?.split(" N").next()?.parse().ok())
        .collect();
    assert!(
        !w4.is_empty() && w4.iter().all(|t| *t < 30.0),
        "a drop: {alarms:?}"
    );
}

fn alarms(v: &serde_json::Value) -> Vec<&str> {
    v["alarms"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| a.as_str())
        .collect()
}

#[test]
fn monitor_raises_an_alarm_when_a_tension_leaves_its_expectation() {
    // Full at once (no transient to alarm on), then 15 N on S2 (25 N at full fill,
    // rating 50 N): off the expectation, not a fault.
    let (_hil, v) = monitor_after_apply(
        115_200,
        &["--fill-seconds", "0", "--tension-spike", "2@move+3.0:15"],
        "4.0",
        "0.05",
    );
    let alarms = alarms(&v);
    assert!(
        alarms.iter().any(|a| a.starts_with("W2 (S2): tension")),
        "{alarms:?}"
    );
    assert!(
        alarms.iter().all(|a| a.starts_with("W2")),
        "only the spiked string: {alarms:?}"
    );
}
