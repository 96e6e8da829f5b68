//! Conformance with a third-party Modbus implementation (pymodbus), both ways:
//! pymodbus as the master of hil_sim's firmware, and the host's client as the master
//! of a pymodbus server that emulates one winch's registers.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use formwork_rig::bus::BusError;
use formwork_rig::client::RigClient;
use formwork_rig::fixtures::ring_plan;
use formwork_shared::registers as reg;
use formwork_shared::state::{status, FaultCode, State};
use formwork_tests::peer::{have_program, peer_script, python_with, register_map_json};
use formwork_tests::{fast_rig, save_fixture, skip_without, HilSim};

#[test]
fn pymodbus_master_reads_and_writes_the_documented_registers() {
    let Some(python) = python_with(&["pymodbus", "serial"]) else {
        skip_without("pymodbus", "pip install pymodbus pyserial (.ci/run does)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let plan = ring_plan(1);
    let rig = fast_rig(&plan);
    let (_, rig_path) = save_fixture(dir.path(), &plan, &rig);
    let sim = HilSim::start(dir.path(), &rig_path, None, &[]);
    let expect = serde_json::json!({
        "PROTOCOL_VERSION": reg::PROTOCOL_REVISION,
        "STATE": State::NeedsHoming.as_u16(),
        "FAULT_CODE": FaultCode::None.as_u16(),
        // The firmware caps the travel at the cord on its spool.
        "TRAVEL_MAX": reg::TRAVEL_MAX
            .default
            .min(reg::TRAVEL_MAX.from_si(rig.devices[0].cord_length()).unwrap()),
        "target_ok": reg::TARGET_LENGTH.from_si(0.3).unwrap(),
        "absent_unit": 99,
    });
    let out = Command::new(python)
        .arg(peer_script())
        .args([
            "client",
            &sim.port,
            &register_map_json(),
            &expect.to_string(),
        ])
        .output()
        .unwrap();
    let result: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|_| {
        panic!(
            "peer output: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert!(
        out.status.success(),
        "pymodbus checks failed: {:#}",
        result["failed"]
    );
    let passed = result["passed"].as_array().unwrap();
    assert!(passed.len() >= reg::REGISTERS.len(), "{passed:?}");
}

struct Peer(Vec<Child>);

impl Drop for Peer {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

#[test]
fn host_client_drives_a_pymodbus_winch() {
    let Some(python) = python_with(&["pymodbus", "serial"]) else {
        skip_without("pymodbus", "pip install pymodbus pyserial (.ci/run does)");
        return;
    };
    if !have_program("socat") {
        skip_without("socat", "apt-get install socat (.ci/run does)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("server"), dir.path().join("client"));
    let socat = Command::new("socat")
        .arg(format!("pty,raw,echo=0,link={}", a.display()))
        .arg(format!("pty,raw,echo=0,link={}", b.display()))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut peer = Peer(vec![socat]);
    let start = Instant::now();
    while !(a.exists() && b.exists()) {
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "socat made no pty pair"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let values = serde_json::json!({
        "PROTOCOL_VERSION": reg::PROTOCOL_REVISION,
        "FIRMWARE_VERSION": 0x0103,
        "STATE": State::Holding.as_u16(),
        "STATUS_FLAGS": status::HOMED,
        "BOOT_COUNT": 3,
        "CURRENT_LENGTH": 612_340,
        "MEASURED_LENGTH": 612_345,
        "TENSION": 12_500,
        "FAULT_HISTORY_0": FaultCode::OverTension.as_u16(),
        "__omit__": ["TARGET_LENGTH"],
    });
    let mut server = Command::new(python)
        .arg(peer_script())
        .args([
            "server",
            a.to_str().unwrap(),
            &register_map_json(),
            &values.to_string(),
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(server.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert_eq!(line.trim(), "ready");
    peer.0.push(server);

    let plan = ring_plan(1);
    let mut rig = fast_rig(&plan);
    rig.client.reply_timeout_s = 0.3; // Python answers in milliseconds, not microseconds
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        let mut client = RigClient::open(&rig, b.to_str().unwrap()).unwrap();
        let s = client.status(1).await.unwrap();
        assert_eq!(s.state(), Some(State::Holding));
        assert_eq!(s.firmware, "1.3");
        assert_eq!(s.boot_count, 3);
        assert!(s.homed());
        assert!((s.measured_length_m - 0.612345).abs() < 1e-12);
        assert!((s.tension_n - 12.5).abs() < 1e-12);
        assert_eq!(s.fault_history, ["OverTension"]);
        assert_eq!(client.plan_id(1).await.unwrap(), 0);

        drop(client);
        let mut bus =
            formwork_rig::bus::Bus::open(b.to_str().unwrap(), &rig.bus, &rig.client).unwrap();
        let words = rig.config_words(&rig.devices[0], 0x1234_5678).unwrap();
        bus.write_words(1, &reg::PLAN_ID, &words).await.unwrap();
        let back = bus
            .read_range(1, &reg::PLAN_ID, &formwork_rig::status::CONFIG_LAST)
            .await
            .unwrap();
        assert_eq!(
            back, words,
            "config block written and read back, high word first"
        );

        let err = bus
            .write(1, &reg::TARGET_LENGTH, 300_000)
            .await
            .unwrap_err();
        assert!(
            matches!(err, BusError::Exception { code: 2, .. }),
            "a register the server lacks is an exception, not a retry: {err}"
        );
        // An unknown unit id: pymodbus 3.16.1's SimDevice server answers exception 04
        // (its datastore lookup fails) rather than staying silent, and other versions
        // may differ, so the test takes either — but the client must handle each: an
        // exception surfaces at once, not retried; silence costs the bounded retries
        // and then names the unit.
        let before = bus.stats();
        let err = bus
            .read_range(2, &reg::STATE, &reg::STATE)
            .await
            .unwrap_err();
        let attempts = bus.stats().attempts - before.attempts;
        match err {
            BusError::Exception { unit: 2, .. } => assert_eq!(attempts, 1, "{err}"),
            BusError::NoReply { unit: 2, .. } => {
                assert_eq!(attempts, u64::from(rig.client.retries) + 1, "{err}")
            }
            other => panic!("unit 2 neither refused nor stayed silent: {other}"),
        }
    });
}
