//! The independent reference: a CalculiX (`ccx`) deck for a clamped square
//! membrane under pressure, run live, and its centre deflection read back.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use nalgebra::Point3;

/// Whether `ccx` can be run; prints `SKIP` (or panics under `CI=true`) when not.
pub fn available(test: &str) -> bool {
    let ok = Command::new("ccx").arg("-v").output().is_ok();
    if !ok {
        if std::env::var("CI").as_deref() == Ok("true") {
            panic!("{test}: CalculiX `ccx` is required under CI=true");
        }
        eprintln!("SKIP: {test}: CalculiX `ccx` not found (apt-get install calculix-ccx)");
    }
    ok
}

/// Writes the deck: M3D3 membrane elements, isotropic E (Pa), ν, thickness h (m);
/// a first NLGEOM step stretches the border in-plane by `prestretch` of its
/// coordinates (a flat membrane has no out-of-plane stiffness to start from),
/// then pressure p (Pa) on the outward (+z) side under NLGEOM.
#[allow(clippy::too_many_arguments)]
pub fn square_deck(
    x: &[Point3<f64>],
    faces: &[[usize; 3]],
    border: &[usize],
    centre: usize,
    e: f64,
    nu: f64,
    h: f64,
    p: f64,
    prestretch: f64,
) -> String {
    let mut d = String::from("*HEADING\nformwork clamped square membrane\n*NODE\n");
    for (i, q) in x.iter().enumerate() {
        writeln!(d, "{}, {:.12e}, {:.12e}, {:.12e}", i + 1, q.x, q.y, q.z).unwrap();
    }
    d.push_str("*ELEMENT, TYPE=M3D3, ELSET=EALL\n");
    for (i, f) in faces.iter().enumerate() {
        writeln!(d, "{}, {}, {}, {}", i + 1, f[0] + 1, f[1] + 1, f[2] + 1).unwrap();
    }
    writeln!(d, "*NSET, NSET=CENTER\n{}", centre + 1).unwrap();
    writeln!(d, "*MATERIAL, NAME=FABRIC\n*ELASTIC\n{e:e}, {nu}").unwrap();
    writeln!(d, "*MEMBRANE SECTION, ELSET=EALL, MATERIAL=FABRIC\n{h:e}").unwrap();
    d.push_str("*STEP, NLGEOM\n*STATIC\n1., 1.\n*BOUNDARY\n");
    for &b in border {
        let q = x[b];
        writeln!(d, "{}, 1, 1, {:.12e}", b + 1, prestretch * q.x).unwrap();
        writeln!(d, "{}, 2, 2, {:.12e}", b + 1, prestretch * q.y).unwrap();
        writeln!(d, "{}, 3, 3, 0.", b + 1).unwrap();
    }
    d.push_str("*END STEP\n*STEP, NLGEOM, INC=1000\n*STATIC\n0.01, 1., 1e-8, 0.1\n*DLOAD\n");
    writeln!(d, "EALL, P, {:e}", -p).unwrap();
    d.push_str("*NODE PRINT, NSET=CENTER\nU\n*END STEP\n");
    d
}

/// Runs `ccx` on `deck` in `dir` (one thread) and returns the last printed
/// displacement of the CENTER node (m) and the CPU time ccx used (s, sampled
/// from /proc every 10 ms while it runs).
pub fn run(dir: &Path, deck: &str) -> Result<([f64; 3], f64), String> {
    std::fs::write(dir.join("square.inp"), deck).map_err(|e| e.to_string())?;
    let log = std::fs::File::create(dir.join("ccx.log")).map_err(|e| e.to_string())?;
    let mut child = Command::new("ccx")
        .arg("-i")
        .arg("square")
        .current_dir(dir)
        .env("OMP_NUM_THREADS", "1")
        .stdout(log.try_clone().map_err(|e| e.to_string())?)
        .stderr(log)
        .spawn()
        .map_err(|e| e.to_string())?;
    let mut cpu = 0.0;
    loop {
        if let Some(c) = process_cpu_seconds(child.id()) {
            cpu = c;
        }
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let said = || std::fs::read_to_string(dir.join("ccx.log")).unwrap_or_default();
    let dat = std::fs::read_to_string(dir.join("square.dat"))
        .map_err(|e| format!("no .dat ({e}); ccx said: {}", said()))?;
    let mut last = None;
    let mut lines = dat.lines();
    while let Some(l) = lines.next() {
        if l.contains("displacements") {
            let row = lines.by_ref().find(|r| !r.trim().is_empty());
            let v: Vec<f64> = row
                .unwrap_or_default()
                .split_whitespace()
                .skip(1)
                .filter_map(|t| t.parse().ok())
                .collect();
            if v.len() == 3 {
                last = Some([v[0], v[1], v[2]]);
            }
        }
    }
    last.map(|u| (u, cpu))
        .ok_or_else(|| format!("no displacement in square.dat; ccx said: {}", said()))
}

/// utime + stime of a running process, s, from /proc/PID/stat (10 ms ticks).
pub fn process_cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}
