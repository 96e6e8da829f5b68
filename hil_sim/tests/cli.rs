//! `hil_sim` as a process: it refuses a bad rig description with a message, and on
//! SIGTERM it exits 0 and removes its link.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const RIG: &str = r#"
[bus]
baud = 115200
parity = "none"

[[device]]
id = "W1"
unit = 1
kind = "winch"
mount_m = [0.0, 0.0, 0.5]
spool_radius_m = 0.02
cord_diameter_m = 0.0015
steps_per_rev = 3200
travel_m = 1.0
tension_rating_n = 100.0
"#;

#[test]
fn bad_rig_description_is_refused_with_its_problem() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.toml");
    std::fs::write(&rig, RIG.replace("unit = 1", "unit = 0")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hil_sim"))
        .arg("--rig")
        .arg(&rig)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("hil_sim:") && err.contains("unit id 0"),
        "{err}"
    );
}

#[test]
fn prints_the_port_links_it_and_exits_cleanly_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    let rig = dir.path().join("rig.toml");
    std::fs::write(&rig, RIG).unwrap();
    let link = dir.path().join("bus");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hil_sim"))
        .arg("--rig")
        .arg(&rig)
        .arg("--link")
        .arg(&link)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let port = line.trim();
    assert!(port.starts_with("/dev/pts/"), "{line:?}");
    assert_eq!(std::fs::read_link(&link).unwrap().to_str(), Some(port));
    // The shell's built-in kill: no dependency on a kill binary.
    Command::new("sh")
        .arg("-c")
        .arg(format!("kill -TERM {}", child.id()))
        .status()
        .unwrap();
    assert!(child.wait().unwrap().success());
    assert!(!link.exists(), "link removed on exit");
}
