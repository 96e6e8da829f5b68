use super::*;
use crate::fixtures::{ring_plan, with_plane};
use crate::layout::{layout, LayoutDefaults};
use crate::validate::{validate, Violation};

const EXAMPLE: &str = r#"
[bus]
baud = 115200
parity = "none"

[[device]]
id = "W1"
unit = 1
kind = "winch"
serves = "S1"
mount_m = [0.4, 0.0, 0.5]
spool_radius_m = 0.02
cord_diameter_m = 0.0015
steps_per_rev = 3200
travel_m = 1.5
tension_rating_n = 200.0
"#;

#[test]
fn example_parses_with_modbus_character_timing() {
    let rig = RigDescription::from_toml(EXAMPLE, Path::new("rig.toml")).unwrap();
    assert_eq!(rig.devices.len(), 1);
    assert_eq!(rig.devices[0].kind, DeviceKind::Winch);
    // No parity means two stop bits: 11 bits a character, 95.5 µs at 115200 baud.
    assert_eq!(rig.bus.bits_per_char(), 11);
    assert!((rig.bus.char_time_s() - 11.0 / 115_200.0).abs() < 1e-15);
    assert_eq!(rig.bus.t35_s(), 1.75e-3);
    let slow = BusConfig {
        baud: 9600,
        parity: Parity::Even,
        stop_bits: None,
    };
    assert!((slow.t35_s() - 3.5 * 11.0 / 9600.0).abs() < 1e-15);
    let ten = BusConfig {
        stop_bits: Some(1),
        ..rig.bus.clone()
    };
    assert_eq!(ten.bits_per_char(), 10);
}

#[test]
fn syntax_errors_name_the_file_and_line() {
    let text = EXAMPLE.replace("kind = \"winch\"", "kind = \"crane\"");
    let msg = RigDescription::from_toml(&text, Path::new("my/rig.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("my/rig.toml") && msg.contains("crane"),
        "{msg}"
    );
}

#[test]
fn every_description_problem_is_named() {
    let text = EXAMPLE
        .replace("unit = 1", "unit = 0")
        .replace("travel_m = 1.5", "travel_m = -1.0")
        + "\n[[device]]\nid = \"W1\"\nunit = 0\nkind = \"actuator\"\nmount_m = [0.0, 0.0, 0.0]\n\
           spool_radius_m = 0.001\nsteps_per_rev = 0\ntravel_m = 1.0\ntension_rating_n = 10.0\n";
    let err = RigDescription::from_toml(&text, Path::new("rig.toml")).unwrap_err();
    let RigDescriptionError::Invalid { problems, .. } = err else {
        panic!("expected Invalid");
    };
    let joined = problems.join("\n");
    for needle in [
        "device W1: unit id 0 is outside 1..=247",
        "device W1: travel_m -1 must be positive",
        "device W1: duplicate id",
        "device W1: steps_per_rev must be positive",
    ] {
        assert!(joined.contains(needle), "{needle:?} missing from\n{joined}");
    }
}

#[test]
fn layout_of_a_plan_validates_and_round_trips_through_toml() {
    let plan = with_plane(ring_plan(4));
    let rig = layout(&plan, &LayoutDefaults::default());
    assert_eq!(rig.devices.len(), 5);
    assert_eq!(rig.devices[4].kind, DeviceKind::Actuator);
    assert_eq!(rig.devices[4].mount_m, [0.0, 0.0, -1.0]);
    let units: Vec<u8> = rig.devices.iter().map(|d| d.unit).collect();
    assert_eq!(units, [1, 2, 3, 4, 5]);
    let assignments = validate(&plan, &rig).unwrap();
    assert_eq!(assignments.len(), 5);
    assert_eq!(assignments[2].support, "S3");
    assert_eq!(assignments[2].target_m, plan.strings[2].unloaded_length_m);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rig.toml");
    rig.save(&path).unwrap();
    assert_eq!(RigDescription::load(&path).unwrap(), rig);
}

#[test]
fn validation_names_each_violation() {
    let plan = with_plane(ring_plan(4));
    let mut rig = layout(&plan, &LayoutDefaults::default());
    rig.devices[0].serves = Some("S9".into()); // S1 unassigned, S9 unknown
    rig.devices[1].mount_m[0] += 0.05; // misplaced by 50 mm
    rig.devices[2].travel_m = 0.35; // S3 needs 0.38 m
    rig.devices[3].tension_rating_n = 30.0; // S4 peaks at 35 N
    rig.devices[4].serves = Some("S2".into()); // an actuator cannot serve a string
    let violations = validate(&plan, &rig).unwrap_err();
    let text: Vec<String> = violations.iter().map(ToString::to_string).collect();
    assert!(violations.contains(&Violation::Unassigned {
        what: "string",
        id: "S1".into()
    }));
    assert!(violations.contains(&Violation::Unassigned {
        what: "plane",
        id: "P1".into()
    }));
    for needle in [
        "device W1 serves \"S9\"",
        "device A1 serves \"S2\"",
        "device W2 is mounted 50.0 mm from where S2 needs it",
        "device W3: length 0.3800 m is outside its travel",
        "device W4: expected 35.0 N is not below its rating 30.0 N",
    ] {
        assert!(
            text.iter().any(|t| t.contains(needle)),
            "{needle:?} missing from {text:#?}"
        );
    }
    assert_eq!(violations.len(), 7, "{text:#?}");
}

#[test]
fn two_winches_on_one_string_are_refused() {
    let plan = ring_plan(2);
    let mut rig = layout(&plan, &LayoutDefaults::default());
    rig.devices[1].serves = Some("S1".into());
    rig.devices[1].mount_m = rig.devices[0].mount_m;
    let violations = validate(&plan, &rig).unwrap_err();
    assert!(violations.contains(&Violation::DoubleAssigned {
        id: "S1".into(),
        devices: vec!["W1".into(), "W2".into()]
    }));
    assert!(violations.contains(&Violation::Unassigned {
        what: "string",
        id: "S2".into()
    }));
}

/// Every number in `text` (outside comments) has at most `digits` decimals.
fn decimals_at_most(text: &str, digits: usize) -> Result<(), String> {
    for line in text.lines() {
        let value = line.split('#').next().unwrap_or("");
        for word in value.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e')) {
            if let Some((_, frac)) = word.split_once('.') {
                if frac.len() > digits {
                    return Err(format!("{word} in {line:?}"));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn written_file_is_rounded_and_names_every_unit() {
    let plan = with_plane(ring_plan(3));
    let mut rig = layout(&plan, &LayoutDefaults::default());
    rig.bus.stop_bits = Some(2);
    rig.devices[0].cord_length_m = Some(1.0 + 1.0 / 3.0);
    rig.devices[0].encoder_counts_per_rev = Some(4096);
    let text = rig.to_toml();
    // The register defaults in SI are not round doubles (0.05 m/s² came out as
    // 0.049999999999999996); written, they are.
    assert!(text.contains("max_accel_m_s2 = 0.05  # m/s²"), "{text}");
    assert!(text.contains("cord_length_m = 1.333333  # m"), "{text}");
    decimals_at_most(&text, 9).unwrap();
    for line in text.lines().filter(|l| l.contains(" = ")) {
        assert!(line.contains("  # "), "no unit comment on {line:?}");
    }
    let back = RigDescription::from_toml(&text, Path::new("rig.toml")).unwrap();
    assert_eq!(back, rig.rounded());
    assert_eq!(back.rounded(), back, "rounding twice changes nothing");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// Every rig.toml `rig layout --write` writes parses back to the same rig,
    /// over ring plans of any size, lengths, tensions and hardware defaults.
    #[test]
    fn every_written_layout_parses_back_to_the_same_rig(
        n in 1usize..7,
        length in 0.02f64..3.0,
        tension in 0.1f64..500.0,
        radius in 0.005f64..0.05,
        lead in 0.001f64..0.02,
        plane in proptest::bool::ANY,
    ) {
        let mut plan = ring_plan(n);
        for (i, s) in plan.strings.iter_mut().enumerate() {
            s.unloaded_length_m = length * (1.0 + 0.1 * i as f64) / 3.0;
            s.tension_full_n = tension * (1.0 + 0.07 * i as f64);
            s.anchor_m[0] += length / 7.0;
        }
        let plan = if plane { with_plane(plan.seal()) } else { plan.seal() };
        let defaults = LayoutDefaults {
            spool_radius_m: radius,
            actuator_lead_m: lead,
            ..LayoutDefaults::default()
        };
        let rig = layout(&plan, &defaults);
        proptest::prop_assert_eq!(&rig, &rig.rounded());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rig.toml");
        rig.save(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        proptest::prop_assert!(decimals_at_most(&text, 9).is_ok(), "{:?}", decimals_at_most(&text, 9));
        proptest::prop_assert_eq!(RigDescription::load(&path).unwrap(), rig.clone());
        validate(&plan, &rig).unwrap();
    }
}
