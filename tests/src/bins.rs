//! The workspace binaries the tests run (`formwork`, `hil_sim`), fresh.
//!
//! `cargo test --workspace` builds them next to the test executables
//! (`target/<profile>/`), but `cargo test -p formwork-tests` does not: this package
//! only links the rig client (`formwork-rig`), and a stable manifest cannot depend on another
//! package's binary. So before a test runs one, [`bin`] checks it against the
//! dependency list cargo wrote beside it (`<name>.d`: every source file of the
//! workspace it was built from), and when one of them is newer — or the binary is
//! missing — rebuilds both binaries with the cargo that runs the tests, once per test
//! process. (A change to a manifest or to Cargo.lock alone is not seen: those also
//! change when nothing the binaries are built from does, and cargo then leaves the
//! binaries as they are, which would make them look stale ever after.) Cargo holds its build lock only while it compiles, not
//! while the tests run, so the nested build does not wait on its parent.
//!
//! The nested build selects `formwork-tests` along with the binaries' packages, so
//! that `formwork-rig` gets the same features (`fixtures`) as in the build of the tests
//! and the libraries are not compiled a second time; only the binaries are linked.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::SystemTime;

/// The binaries the tests run, with their packages.
const BINS: [(&str, &str); 2] = [("formwork", "formwork"), ("hil_sim", "hil_sim")];

/// The workspace root (this package's parent directory).
fn workspace() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// `target/<profile>/` of the running test or bench executable.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent()
        .and_then(Path::parent)
        .expect("test executables live in target/<profile>/deps")
        .to_path_buf()
}

/// Path of workspace binary `name` (`formwork` or `hil_sim`) built beside the running
/// test, rebuilt first if its sources changed since (see the module doc).
pub fn bin(name: &str) -> PathBuf {
    static CHECKED: Mutex<bool> = Mutex::new(false);
    let dir = profile_dir();
    let path = dir.join(name);
    let mut checked = CHECKED.lock().unwrap_or_else(|e| e.into_inner());
    if !*checked {
        if let Some(why) = BINS.iter().find_map(|(b, _)| stale(&dir, b)) {
            build(&dir, &why);
        }
        *checked = true;
    }
    assert!(
        path.exists(),
        "{} is missing after building it: run `cargo build --release -p {name}`",
        path.display()
    );
    path
}

/// Why binary `name` in `dir` needs building, if it does.
fn stale(dir: &Path, name: &str) -> Option<String> {
    let built = match modified(&dir.join(name)) {
        Some(t) => t,
        None => return Some(format!("{name} is missing")),
    };
    let Ok(deps) = std::fs::read_to_string(dir.join(format!("{name}.d"))) else {
        return Some(format!("{name}.d is missing"));
    };
    inputs(&deps).into_iter().find_map(|p| match modified(&p) {
        Some(t) if t <= built => None,
        Some(_) => Some(format!("{} is newer than {name}", p.display())),
        None => Some(format!("{} (a source of {name}) is gone", p.display())),
    })
}

/// The source files a binary was built from, as its dep-info `deps` lists them (make
/// syntax, `target: dep dep …`, spaces in paths escaped).
fn inputs(deps: &str) -> Vec<PathBuf> {
    let first = deps.lines().next().unwrap_or_default();
    first
        .split_once(": ")
        .map_or(first, |(_, l)| l)
        .replace("\\ ", "\u{0}")
        .split_whitespace()
        .map(|d| PathBuf::from(d.replace('\u{0}', " ")))
        .collect()
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// Build every binary of [`BINS`] into `dir` with the cargo running the tests
/// (`CARGO`), in the profile and target directory `dir` belongs to.
fn build(dir: &Path, why: &str) {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace())
        .arg("build")
        .arg("--manifest-path")
        .arg(workspace().join("Cargo.toml"));
    match dir.file_name().and_then(|n| n.to_str()) {
        Some("debug") => {}
        Some("release") => {
            cmd.arg("--release");
        }
        Some(profile) => {
            cmd.args(["--profile", profile]);
        }
        None => panic!("{} is not a cargo profile directory", dir.display()),
    }
    let parent = dir.parent().expect("target/<profile>");
    // `target/<triple>/<profile>` when the tests were built with `--target`.
    let target_dir = if parent.join("CACHEDIR.TAG").exists() {
        parent.to_path_buf()
    } else {
        let triple = parent.file_name().and_then(|n| n.to_str()).expect("triple");
        cmd.args(["--target", triple]);
        parent.parent().expect("target/<triple>").to_path_buf()
    };
    cmd.arg("--target-dir").arg(target_dir);
    cmd.args(["-p", env!("CARGO_PKG_NAME")]);
    for (name, package) in BINS {
        cmd.args(["-p", package, "--bin", name]);
    }
    // Straight to stderr, past the test harness's capture: a build is worth seeing.
    let _ = writeln!(
        std::io::stderr(),
        "formwork-tests: {why}; building: {cmd:?}"
    );
    let status = cmd.status().expect("run cargo");
    assert!(status.success(), "building the binaries failed: {cmd:?}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn dep_info_lists_the_sources_with_spaces_kept() {
        let d = "/t/release/x: /w/a.rs /w/my\\ dir/b.rs\n\n";
        assert_eq!(
            inputs(d),
            [PathBuf::from("/w/a.rs"), PathBuf::from("/w/my dir/b.rs")]
        );
        assert!(inputs("").is_empty());
    }

    #[test]
    fn a_binary_older_than_a_source_or_without_dep_info_is_stale() {
        let dir = tempfile::tempdir().unwrap();
        let (bin, src) = (dir.path().join("x"), dir.path().join("a b.rs"));
        let set = |p: &Path, t: SystemTime| {
            std::fs::write(p, "").unwrap();
            std::fs::File::options()
                .write(true)
                .open(p)
                .unwrap()
                .set_modified(t)
                .unwrap();
        };
        let t0 = SystemTime::UNIX_EPOCH + Duration::from_secs(1_000_000);
        assert!(stale(dir.path(), "x").unwrap().contains("missing"));
        set(&src, t0);
        set(&bin, t0 + Duration::from_secs(1));
        assert!(stale(dir.path(), "x").unwrap().contains("x.d"));
        let deps = format!("{}: {}\n", bin.display(), src.display()).replace("a b", "a\\ b");
        std::fs::write(dir.path().join("x.d"), deps).unwrap();
        assert_eq!(stale(dir.path(), "x"), None);
        set(&src, t0 + Duration::from_secs(2));
        assert!(stale(dir.path(), "x").unwrap().contains("newer than x"));
        std::fs::remove_file(&src).unwrap();
        assert!(stale(dir.path(), "x").unwrap().contains("gone"));
    }
}
