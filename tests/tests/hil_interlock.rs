//! HIL: the firmware's homing interlock on the simulated plant — Home refused while the
//! cord carries the pour, and a homing move that meets load stopped and latched.

use std::time::Duration;

use formwork_rig::bus::Bus;
use formwork_shared::registers as reg;
use formwork_shared::state::Command;
use formwork_tests::{is_state, Hil};

/// The rig default HOMING_TENSION_LIMIT, N.
fn homing_limit(hil: &Hil) -> f64 {
    hil.rig.motion.homing_tension_limit_n
}

#[test]
fn the_firmware_refuses_home_while_the_pour_loads_the_cord() {
    let hil = Hil::ring(
        2,
        |rig| rig.motion.watchdog_s = 30.0,
        &["--fill-seconds", "1"],
    );
    hil.apply().ok();
    let limit = homing_limit(&hil);
    // Wait, by status reads, until the pour loads every cord well above the limit.
    let loaded = (0..500).any(|_| {
        hil.status()
            .devices()
            .iter()
            .all(|d| d["status"]["tension_n"].as_f64().unwrap_or(0.0) > 2.0 * limit)
    });
    assert!(loaded, "the pour never loaded the cords");
    let rig = hil.rig.clone();
    let port = hil.sim.port.clone();
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
        .block_on(async {
            // Behind the host's back: disarm, then ask to home.
            let mut bus = Bus::open(&port, &rig.bus, &rig.client).unwrap();
            for d in &rig.devices {
                bus.write(d.unit, &reg::COMMAND, Command::Disarm.as_u16().into())
                    .await
                    .unwrap();
                let err = bus
                    .write(d.unit, &reg::COMMAND, Command::Home.as_u16().into())
                    .await
                    .unwrap_err();
                assert_eq!(err.exception().map(|e| e.code()), Some(4), "{err}");
            }
        });
    let homed = hil
        .sim
        .events()
        .into_iter()
        .filter(|e| e["event"] == "state" && e["to"] == "Homing")
        .filter(|e| e["tension_n"].as_f64().unwrap_or(0.0) > limit)
        .count();
    assert_eq!(homed, 0, "nothing homed under load");
    let status = hil.status();
    for d in status.devices() {
        assert_eq!(d["status"]["state"], "Ready", "{d}");
        assert!(d["status"]["fault_history"].as_array().unwrap().is_empty());
    }
    for (d, s) in status.devices().iter().zip(&hil.plan.strings) {
        let measured = d["status"]["measured_length_m"].as_f64().unwrap();
        let off = measured - s.unloaded_length_m;
        assert!(off.abs() <= hil.rig.motion.verify_tolerance_m, "{d}");
    }
}

#[test]
fn a_homing_move_that_meets_load_stops_and_says_why() {
    // The cast is half full and the cords hang slack: reeling in meets the load.
    let hil = Hil::ring(
        2,
        |_| {},
        &["--initial-fill", "0.5", "--initial-length", "0.5"],
    );
    let limit = homing_limit(&hil);
    let homed = hil.run("home", &[]);
    assert_eq!(homed.code, Some(7), "{}", homed.stderr);
    assert!(homed.stderr.contains("HomingUnderLoad"), "{}", homed.stderr);
    for (unit, s) in (1..=2u8).zip(&hil.plan.strings) {
        let fault = hil
            .sim
            .events()
            .into_iter()
            .find(|e| is_state(e, unit, "Fault"))
            .unwrap_or_else(|| panic!("unit {unit} did not fault"));
        assert_eq!(fault["from"], "Homing", "{fault}");
        assert_eq!(fault["fault"], "HomingUnderLoad", "{fault}");
        // Stopped at once: one control tick of reeling in past the limit at most.
        let tension = fault["tension_n"].as_f64().unwrap();
        assert!(
            tension <= limit + 0.15,
            "unit {unit}: {tension} N at the stop"
        );
        let length = fault["length_m"].as_f64().unwrap();
        assert!(
            length > s.unloaded_length_m,
            "unit {unit} stopped at {length} m"
        );
        let rest = hil
            .sim
            .wait_event(Duration::from_secs(60), |e| {
                e["event"] == "at_rest" && e["unit"] == unit
            })
            .expect("at rest after the stop");
        assert_eq!(rest["t_s"], fault["t_s"], "an immediate stop");
    }
    let status = hil.run("status", &[]);
    for d in status.devices() {
        assert_eq!(d["status"]["fault"], "HomingUnderLoad", "{d}");
        assert_eq!(d["status"]["fault_history"][0], "HomingUnderLoad", "{d}");
    }
}
