//! The third-party Modbus peer: pymodbus through `tests/python/modbus_peer.py`, and
//! the register map it is given (so that the script holds no register numbers).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A Python interpreter that imports `modules`: `$FORMWORK_PYTHON`, the CI venv
/// (`.ci/venv`), or `python3` on the PATH.
pub fn python_with(modules: &[&str]) -> Option<PathBuf> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.ci/venv/bin/python3");
    let candidates = std::env::var_os("FORMWORK_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([venv, PathBuf::from("python3")]);
    let probe = format!("import {}", modules.join(", "));
    candidates.into_iter().find(|py| {
        Command::new(py)
            .args(["-c", &probe])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    })
}

/// Whether `program` runs (`program -V` exits).
pub fn have_program(program: &str) -> bool {
    Command::new(program)
        .arg("-V")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

/// The shared register map as JSON for the Python peer: name, address, words,
/// access, range and default of every register.
pub fn register_map_json() -> String {
    use formwork_shared::registers::{Access, REGISTERS};
    let regs: Vec<serde_json::Value> = REGISTERS
        .iter()
        .map(|r| {
            serde_json::json!({
                "name": r.name,
                "addr": r.addr,
                "words": r.kind.words(),
                "access": if r.access == Access::ReadWrite { "rw" } else { "ro" },
                "min": r.min,
                "max": r.max,
                "default": r.default,
            })
        })
        .collect();
    serde_json::Value::Array(regs).to_string()
}

/// The Python peer script.
pub fn peer_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("python/modbus_peer.py")
}
