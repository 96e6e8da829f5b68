//! HIL: watching the pour with `formwork rig monitor` — the simulator's loads follow
//! the plan's expected tensions as the fill rises, and the monitor tracks the fill
//! from the tensions, streaming one JSON snapshot a line.

use formwork_rig::fixtures::{peaked_plan, ring_plan, with_pour_seconds};
use formwork_rig::plan::RigPlan;
use formwork_tests::{fast_rig, save_fixture, Hil};
use serde_json::Value;

/// `plan` on a bus of `baud` applied with `hil_sim SIM_ARGS`, then `formwork rig
/// monitor --json` for `duration` s polling every `interval` s; the simulator and
/// every snapshot.
fn monitor_after_apply(
    plan: RigPlan,
    baud: u32,
    sim_args: &[&str],
    duration: &str,
    interval: &str,
) -> (Hil, Vec<Value>) {
    let hil = Hil::of(plan, |r| r.bus.baud = baud, sim_args);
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
    assert_eq!(watched.code, Some(0), "{}", watched.stderr);
    let snaps = watched.json_lines();
    assert!(!snaps.is_empty(), "no snapshot in {:?}", watched.stdout);
    assert_eq!(
        snaps.len(),
        watched.stdout.lines().count(),
        "one JSON object a line"
    );
    (hil, snaps)
}

/// [`monitor_after_apply`] of [`ring_plan`]`(4)` assuming a 6 s pour, at 115200 baud.
fn monitor_a_ring_assuming_6_s(sim_args: &[&str], duration: &str, interval: &str) -> Vec<Value> {
    let plan = with_pour_seconds(ring_plan(4), 6.0);
    monitor_after_apply(plan, 115_200, sim_args, duration, interval).1
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v:#}"))
}

/// Every alarm of every snapshot.
fn alarms(snaps: &[Value]) -> Vec<&Value> {
    snaps
        .iter()
        .flat_map(|s| s["alarms"].as_array().unwrap())
        .collect()
}

fn messages(snaps: &[Value]) -> Vec<&str> {
    alarms(snaps)
        .into_iter()
        .filter_map(|a| a["message"].as_str())
        .collect()
}

/// The checks of a pour watched to its end: the estimate never falls below the
/// previous poll's lower bound (a grid cell of slack), never moves by more than 10 %
/// of the volume between polls, ends within 5 % of full and unambiguous. Prints the
/// trace and returns its largest jump and final error.
fn check_trace(name: &str, snaps: &[Value]) -> (f64, f64) {
    let mut jump: f64 = 0.0;
    for w in snaps.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        jump = jump.max((num(b, "fill") - num(a, "fill")).abs());
        assert!(
            num(b, "fill") >= num(a, "fill_low") - 0.0025,
            "{name}: fell below the bounds: {a:#} → {b:#}"
        );
    }
    let trace: Vec<String> = snaps
        .iter()
        .map(|s| {
            format!(
                "{:.1}s {:.1}% [{:.1}, {:.1}]{}",
                num(s, "at_s"),
                100.0 * num(s, "fill"),
                100.0 * num(s, "fill_low"),
                100.0 * num(s, "fill_high"),
                if s["ambiguous"] == true { " ?" } else { "" }
            )
        })
        .collect();
    let last = snaps.last().unwrap();
    let error = (1.0 - num(last, "fill")).abs();
    eprintln!(
        "{name}: {} snapshots, max jump {:.1} %, final error {:.1} %\n  {}",
        snaps.len(),
        100.0 * jump,
        100.0 * error,
        trace.join("  ")
    );
    assert!(jump <= 0.1, "{name}: max jump {jump}");
    assert!(error <= 0.05, "{name}: final {last:#}");
    assert_eq!(last["ambiguous"], false, "{name}: {last:#}");
    (jump, error)
}

#[test]
fn monitor_tracks_a_peaked_one_string_pour_without_jumping() {
    // The pour: one string whose tension rises to 15.2 N at 70 % and falls to
    // 11.6 N at full fill — the tension it also has at 44 % — poured in 15 s, watched
    // for 20 s. A poll alone cannot tell 44 % from full; the pour's history can.
    let (_hil, snaps) = monitor_after_apply(
        with_pour_seconds(peaked_plan(), 15.0),
        115_200,
        &["--fill-seconds", "15", "--noise-n", "0.05"],
        "20",
        "0.5",
    );
    check_trace("peaked, 1 string, 15 s", &snaps);
    assert_eq!(messages(&snaps), Vec::<&str>::new());
}

#[test]
fn monitor_tracks_a_ring_of_strings_to_full() {
    let (hil, snaps) = monitor_after_apply(
        with_pour_seconds(ring_plan(4), 6.0),
        115_200,
        &["--fill-seconds", "6", "--noise-n", "0.05"],
        "8",
        "0.25",
    );
    check_trace("ring, 4 strings, 6 s", &snaps);
    assert_eq!(messages(&snaps), Vec::<&str>::new());
    // Mid-pour the four strings pin the fill to a few per cent.
    let mid: Vec<&Value> = snaps
        .iter()
        .filter(|s| (0.3..0.9).contains(&num(s, "fill")))
        .collect();
    assert!(!mid.is_empty());
    for s in mid {
        assert!(num(s, "fill_high") - num(s, "fill_low") <= 0.06, "{s:#}");
    }
    let last = snaps.last().unwrap();
    for (s, p) in last["strings"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&hil.plan.strings)
    {
        let t = num(s, "tension_n");
        assert!(
            (t - p.tension_full_n).abs() <= 0.02 * p.tension_full_n,
            "{s:#}"
        );
        assert_eq!(s["state"], "Holding");
    }
}

/// A 1 s pour of the ring on a bus of `baud` watched to its end: every string at its
/// full tension, Holding, read one after another, and no alarm at all; the last
/// poll's strings.
fn watch_a_fast_pour(baud: u32) -> Vec<Value> {
    let (hil, snaps) = monitor_after_apply(
        ring_plan(4),
        baud,
        &["--fill-seconds", "1.0", "--noise-n", "0.05"],
        "2.5",
        "0.1",
    );
    let last = snaps.last().unwrap();
    assert!(
        num(last, "fill") >= 0.99,
        "the pour is over after 1 s: {last:#}"
    );
    let strings = last["strings"].as_array().unwrap();
    assert_eq!(strings.len(), hil.plan.strings.len());
    let mut read_at = f64::NEG_INFINITY;
    for s in strings {
        let at = num(s, "at_s");
        assert!(at > read_at, "read one after another: {last:#}");
        read_at = at;
    }
    assert_eq!(messages(&snaps), Vec::<&str>::new());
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
    let at = |i: usize| num(&strings[i], "at_s");
    assert!(at(3) - at(0) >= 0.2, "{strings:#?}");
}

#[test]
fn monitor_alarms_on_a_tension_spike_on_one_string_during_a_pour() {
    // During a 1 s pour: 12 N more on S2 from 0.3 s (fill 0.3..0.6, 2..9 N
    // expected), 10 N less on S4 from 0.8 s (fill 0.8 to full, 22..35 N), each for
    // 0.3 s — longer than a poll, so every one is read while it lasts.
    let (_hil, snaps) = monitor_after_apply(
        ring_plan(4),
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
    let all = alarms(&snaps);
    for (device, id) in [("W2", "W2 (S2): tension"), ("W4", "W4 (S4): tension")] {
        assert!(
            all.iter().any(|a| a["kind"] == "deviation"
                && a["device"] == device
                && a["message"].as_str().unwrap().starts_with(id)),
            "{id}: {all:?}"
        );
    }
    assert!(
        all.iter()
            .all(|a| a["device"] == "W2" || a["device"] == "W4"),
        "only the strings off: {all:?}"
    );
    let w4: Vec<f64> = messages(&snaps)
        .iter()
        .filter(|a| a.starts_with("W4"))
        .filter_map(|a| a.split("tension ").nth(1)?.split(" N").next()?.parse().ok())
        .collect();
    assert!(
        !w4.is_empty() && w4.iter().all(|t| *t < 30.0),
        "a drop: {all:?}"
    );
}

#[test]
fn monitor_raises_an_alarm_when_a_tension_leaves_its_expectation() {
    // Full at once (no transient to alarm on), then 15 N on S2 (25 N at full fill,
    // rating 50 N): off the expectation, not a fault.
    let (_hil, snaps) = monitor_after_apply(
        ring_plan(4),
        115_200,
        &["--fill-seconds", "0", "--tension-spike", "2@move+3.0:15"],
        "4.0",
        "0.05",
    );
    let all = messages(&snaps);
    assert!(
        all.iter().any(|a| a.starts_with("W2 (S2): tension")),
        "{all:?}"
    );
    assert!(
        all.iter().all(|a| a.starts_with("W2")),
        "only the spiked string: {all:?}"
    );
}

#[test]
fn monitor_alarms_on_a_cut_string_and_keeps_tracking_the_fill() {
    // S3's cord is cut 3 s into a 6 s pour: its tension drops to nothing while the
    // other three strings carry on.
    let snaps =
        monitor_a_ring_assuming_6_s(&["--fill-seconds", "6", "--cut", "3@pour+3"], "7", "0.25");
    let all = alarms(&snaps);
    assert!(
        all.iter()
            .any(|a| a["kind"] == "deviation" && a["device"] == "W3"),
        "{all:?}"
    );
    assert!(all.iter().all(|a| a["device"] == "W3"), "only W3: {all:?}");
    let last = snaps.last().unwrap();
    assert!(num(last, "fill") >= 0.95, "{last:#}");
    assert!(
        num(&last["strings"][2], "tension_n").abs() < 0.5,
        "{last:#}"
    );
}

#[test]
fn monitor_alarms_on_a_stalled_pour_and_not_once_it_resumes() {
    // A 6 s pour paused 2 s in (a third full) for 2.5 s.
    let snaps = monitor_a_ring_assuming_6_s(
        &["--fill-seconds", "6", "--stall-pour", "pour+2:2.5"],
        "10",
        "0.25",
    );
    let stalled: Vec<&Value> = snaps
        .iter()
        .filter(|s| {
            s["alarms"]
                .as_array()
                .unwrap()
                .iter()
                .any(|a| a["kind"] == "stalled")
        })
        .collect();
    assert!(!stalled.is_empty(), "{:?}", messages(&snaps));
    for s in &stalled {
        assert!((0.25..0.42).contains(&num(s, "fill")), "{s:#}");
    }
    assert!(
        messages(&snaps)
            .iter()
            .all(|a| a.starts_with("fill stalled")),
        "{:?}",
        messages(&snaps)
    );
    let last = snaps.last().unwrap();
    assert!(last["alarms"].as_array().unwrap().is_empty(), "{last:#}");
    assert!(num(last, "fill") >= 0.95, "{last:#}");
}

#[test]
fn monitor_alarms_on_a_pour_ahead_of_the_plan() {
    // Poured in 2 s where the plan assumes 6 s.
    let snaps = monitor_a_ring_assuming_6_s(&["--fill-seconds", "2"], "3", "0.1");
    let all = alarms(&snaps);
    assert!(all.iter().any(|a| a["kind"] == "ahead"), "{all:?}");
    assert!(all.iter().all(|a| a["kind"] == "ahead"), "{all:?}");
    assert!(num(snaps.last().unwrap(), "fill") >= 0.95);
}

#[test]
fn monitor_refuses_a_version_2_plan_naming_both_versions() {
    // A plan written before the pour rate was part of it: refused before the bus is
    // opened, exit 3.
    let plan = ring_plan(2);
    let dir = tempfile::tempdir().unwrap();
    let (plan_path, rig_path) = save_fixture(dir.path(), &plan, &fast_rig(&plan));
    let mut old: Value = serde_json::from_str(&plan.to_json()).unwrap();
    old["schema_version"] = 2.into();
    old["fill"]
        .as_object_mut()
        .unwrap()
        .remove("pour_rate_m3_s");
    std::fs::write(&plan_path, old.to_string()).unwrap();
    let out = formwork_tests::formwork(&[
        "rig",
        "monitor",
        "--plan",
        plan_path.to_str().unwrap(),
        "--rig",
        rig_path.to_str().unwrap(),
        "--port",
        "/nonexistent/port",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("schema version 2") && stderr.contains("reads version 3"),
        "{stderr}"
    );
}
