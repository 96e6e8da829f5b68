//! The corpus run: plan every shape with `formwork --json plan` and tabulate.
//!
//! Each shape is planned by the `formwork` binary in its own process (so a hang is
//! ended by the per-shape timeout and a crash is a row, not the end of the run),
//! with the defaults plus `--open-top` for a vessel and any extra arguments, and
//! ended when it has used more CPU time than `cpu_timeout` (or more wall time than
//! `wall_timeout`). A row holds the exit code (none when ended), the reason (the `formwork:` error line,
//! else the first warning), panels, orientation, the written design's deviation
//! (max and mean, % of the bounding-box diagonal), the supports kept, the wrinkle-
//! prone area fraction and the seconds of each stage. Rows are appended to
//! `rows.jsonl` as they finish, so a run stopped part-way keeps what it did and
//! `--resume` goes on from there. The plans log at `RUST_LOG=warn,formwork=info`
//! (unless RUST_LOG is set), which names each stage as it starts, so a timed-out
//! row says which stage it was in.

use crate::Entry;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How to run the corpus.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The `formwork` binary.
    pub formwork: PathBuf,
    /// Directory for the rows, the table and each shape's plan output.
    pub out: PathBuf,
    /// CPU time (user + system, all threads) a plan may use before it is ended:
    /// on a shared machine wall time says more about the other load than about the
    /// plan.
    pub cpu_timeout: Duration,
    /// Wall-clock time a plan may take before it is ended whatever its CPU time.
    pub wall_timeout: Duration,
    /// Arguments added after the defaults (e.g. a coarse budget).
    pub extra: Vec<String>,
    /// Skip shapes that already have a row in `rows.jsonl`.
    pub resume: bool,
}

/// One planned shape.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Row {
    /// The corpus file stem.
    pub name: String,
    /// Family name.
    pub family: String,
    /// Longest side, m.
    pub size_m: f64,
    /// Process exit code; `None` when the timeout ended it.
    pub exit: Option<i32>,
    /// The error line, or the first warning.
    pub reason: String,
    /// Panels of the written design.
    pub panels: Option<u64>,
    /// Orientation: polar and azimuth angles of the up direction, degrees.
    pub orientation_deg: Option<(f64, f64)>,
    /// Written design's maximum deviation, fraction of the diagonal.
    pub max_rel_diag: Option<f64>,
    /// Written design's mean deviation, fraction of the diagonal.
    pub mean_rel_diag: Option<f64>,
    /// Supports kept: strings, plates, cables.
    pub supports: Option<(usize, usize, usize)>,
    /// Wrinkle-prone area fraction (§8.6) of the written design.
    pub wrinkle_area_fraction: Option<f64>,
    /// Seconds per stage as the plan reports them.
    pub seconds: BTreeMap<String, f64>,
    /// Wall-clock seconds of the whole process.
    pub wall_s: f64,
    /// CPU seconds (user + system, all threads) of the process: the growth of
    /// `getrusage(RUSAGE_CHILDREN)` over its run, which counts it once it has been
    /// waited for; `None` when that could not be read.
    #[serde(default)]
    pub cpu_s: Option<f64>,
    /// CPU seconds per stage, by the plan's own stage names (the keys of
    /// [`Row::seconds`], see [`stage_key`]): the CPU time sampled from /proc every
    /// 0.2 s while the log's last stage line named that stage. Empty where /proc
    /// is not readable.
    #[serde(default)]
    pub cpu_stages: BTreeMap<String, f64>,
}

/// The key in the plan's `seconds` of a stage its log names (the spinner label
/// `stage="…"` logged at info when the stage starts); unknown labels are kept.
/// Statics is reported once for the fill head's choice and the written design's
/// statics; the robustness and pour checks run under one label, so their CPU is
/// reported under `robustness` and the `pour` wall seconds are added to it.
pub fn stage_key(label: &str) -> &str {
    match label {
        "loading" => "load",
        "remeshing" => "working_mesh",
        "stability map" => "orientation",
        "choosing the fill head" | "statics" => "statics",
        "optimizing panels and orientation" => "optimization",
        "placing supports" => "supports",
        "equalizing seams" => "equalization",
        "robustness and pour checks" => "robustness",
        "rendering outputs" => "outputs",
        "writing" => "write",
        other => other,
    }
}

/// CPU seconds (user + system) of this process's waited-for children so far.
fn children_cpu_seconds() -> Option<f64> {
    use nix::sys::resource::{getrusage, UsageWho};
    let u = getrusage(UsageWho::RUSAGE_CHILDREN).ok()?;
    let s = |t: nix::sys::time::TimeVal| t.tv_sec() as f64 + 1e-6 * t.tv_usec() as f64;
    Some(s(u.user_time()) + s(u.system_time()))
}

/// The stage label of the last `stage="…"` line in `log`.
fn last_stage(log: &str) -> Option<&str> {
    log.lines().rev().find_map(|l| {
        l.split_once("stage=\"")
            .and_then(|(_, s)| s.split_once('"'))
            .map(|(s, _)| s)
    })
}

/// CPU seconds (user + system) process `pid` has used: fields 14 and 15 of
/// /proc/PID/stat, in clock ticks of 1/100 s (Linux's USER_HZ).
fn cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces; the fields after it are plain.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Why the run could not go on.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// File or process I/O.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The cause.
        source: std::io::Error,
    },
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> RunError {
    let what = what.into();
    move |source| RunError::Io { what, source }
}

/// Plan every entry of the corpus in `dir` (files named by `entries`), appending a
/// row each to `rows.jsonl` and calling `progress` after each; returns all rows of
/// the file (earlier ones kept with `resume`).
pub fn run(
    dir: &Path,
    entries: &[Entry],
    opts: &RunOptions,
    mut progress: impl FnMut(&Row),
) -> Result<Vec<Row>, RunError> {
    std::fs::create_dir_all(&opts.out).map_err(io(format!("creating {}", opts.out.display())))?;
    let rows_path = opts.out.join("rows.jsonl");
    let mut rows = if opts.resume {
        read_rows(&rows_path)
    } else {
        Vec::new()
    };
    if !opts.resume {
        std::fs::write(&rows_path, b"").map_err(io(format!("creating {}", rows_path.display())))?;
    }
    for e in entries {
        if rows.iter().any(|r| r.name == e.name) {
            continue;
        }
        let row = plan_one(&dir.join(&e.file), e, opts)?;
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&rows_path)
            .map_err(io(format!("opening {}", rows_path.display())))?;
        let line = serde_json::to_string(&row).expect("rows serialize");
        writeln!(f, "{line}").map_err(io(format!("writing {}", rows_path.display())))?;
        progress(&row);
        rows.push(row);
    }
    Ok(rows)
}

/// The rows already in a `rows.jsonl` (none when it is missing; bad lines skipped).
pub fn read_rows(path: &Path) -> Vec<Row> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// Plan one shape and read its row from the JSON and the log.
fn plan_one(file: &Path, e: &Entry, opts: &RunOptions) -> Result<Row, RunError> {
    let out = opts.out.join(&e.name);
    let stdout_path = opts.out.join(format!("{}.json", e.name));
    let stderr_path = opts.out.join(format!("{}.log", e.name));
    let stdout = std::fs::File::create(&stdout_path)
        .map_err(io(format!("creating {}", stdout_path.display())))?;
    let stderr = std::fs::File::create(&stderr_path)
        .map_err(io(format!("creating {}", stderr_path.display())))?;
    let mut cmd = Command::new(&opts.formwork);
    cmd.arg("--json")
        .arg("plan")
        .arg(file)
        .arg("--out")
        .arg(&out);
    if e.open_top {
        cmd.arg("--open-top");
    }
    cmd.args(&opts.extra)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr);
    if std::env::var_os("RUST_LOG").is_none() {
        // Each stage's start is logged at info: where a timed-out plan was.
        cmd.env("RUST_LOG", "warn,formwork=info");
    }
    let start = Instant::now();
    let cpu_before = children_cpu_seconds();
    let mut child = cmd
        .spawn()
        .map_err(io(format!("starting {}", opts.formwork.display())))?;
    let mut sampled = None;
    let mut cpu_stages: BTreeMap<String, f64> = BTreeMap::new();
    let mut stage = String::from("load");
    let status = loop {
        if let Some(s) = child.try_wait().map_err(io("waiting for formwork"))? {
            break Some(s);
        }
        if let Some(now) = cpu_seconds(child.id()) {
            *cpu_stages.entry(stage.clone()).or_default() += now - sampled.unwrap_or(0.0);
            sampled = Some(now);
        }
        let log = std::fs::read_to_string(&stderr_path).unwrap_or_default();
        if let Some(label) = last_stage(&log) {
            stage = stage_key(label).to_string();
        }
        let over_cpu = sampled.is_some_and(|c| c > opts.cpu_timeout.as_secs_f64());
        if over_cpu || start.elapsed() > opts.wall_timeout {
            // Our own child, by its handle.
            child.kill().map_err(io("ending formwork"))?;
            child.wait().map_err(io("waiting for formwork"))?;
            break None;
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    let wall_s = start.elapsed().as_secs_f64();
    let cpu_s = cpu_before
        .zip(children_cpu_seconds())
        .map(|(a, b)| b - a)
        .or(sampled);
    let json: Value = std::fs::read(&stdout_path)
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok())
        .unwrap_or(Value::Null);
    let log = std::fs::read_to_string(&stderr_path).unwrap_or_default();
    let mut row = row_of(&json, &log);
    row.name = e.name.clone();
    row.family = e.family.name().to_string();
    row.size_m = e.size_m;
    row.exit = status.and_then(|s| s.code());
    row.wall_s = wall_s;
    row.cpu_s = cpu_s;
    row.cpu_stages = cpu_stages;
    if status.is_none() {
        let stage = last_stage(&log).unwrap_or("");
        row.reason = format!(
            "ended after {:.0} CPU s ({wall_s:.0} s wall) in stage \"{stage}\"",
            cpu_s.unwrap_or(f64::NAN)
        );
    }
    Ok(row)
}

/// The row's figures from a plan's `--json` object and its log.
pub fn row_of(json: &Value, log: &str) -> Row {
    let f = |v: &Value| v.as_f64();
    let count = |v: &Value| v.as_array().map_or(0, Vec::len);
    let reason = log
        .lines()
        .find(|l| l.starts_with("formwork:"))
        .or_else(|| log.lines().find(|l| l.contains(" WARN ")))
        .map(|l| {
            l.split_once(" WARN ")
                .map_or(l, |(_, w)| w)
                .trim()
                .to_string()
        })
        .unwrap_or_default();
    let supports = &json["supports"]["figures"];
    Row {
        reason,
        panels: json["panels"]
            .as_u64()
            .or_else(|| json["panels"].as_array().map(|a| a.len() as u64)),
        orientation_deg: f(&json["orientation"]["polar_deg"])
            .zip(f(&json["orientation"]["azimuth_deg"])),
        max_rel_diag: f(&json["deviation"]["final"]["max_rel_diag"]),
        mean_rel_diag: f(&json["deviation"]["final"]["mean_rel_diag"]),
        supports: (!json["supports"].is_null()).then(|| {
            (
                count(&supports["strings"]),
                count(&supports["planes"]),
                count(&supports["cables"]),
            )
        }),
        wrinkle_area_fraction: f(&json["wrinkle_area_fraction"]),
        seconds: json["seconds"]
            .as_object()
            .map(|o| {
                o.iter()
                    .filter_map(|(k, v)| Some((k.clone(), v.as_f64()?)))
                    .collect()
            })
            .unwrap_or_default(),
        ..Row::default()
    }
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".into(), |x| format!("{:.2}", 100.0 * x))
}

/// The table of rows as Markdown, one line per shape.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| shape | size m | exit | panels | up (polar°, azimuth°) | max % | mean % | supports s/p/c | wrinkle % | wall s (stages) | CPU s (stages) | wall s | CPU s | reason |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let listed = |m: &BTreeMap<String, f64>| {
        m.iter()
            .filter(|(k, v)| **v >= 0.5 && k.as_str() != "total")
            .map(|(k, v)| format!("{k} {v:.0}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} | {} | {} |\n",
            r.name,
            r.size_m,
            r.exit.map_or("timeout".into(), |c| c.to_string()),
            r.panels.map_or("–".into(), |p| p.to_string()),
            r.orientation_deg
                .map_or("–".into(), |(p, a)| format!("{p:.0}, {a:.0}")),
            pct(r.max_rel_diag),
            pct(r.mean_rel_diag),
            r.supports
                .map_or("–".into(), |(a, b, c)| format!("{a}/{b}/{c}")),
            pct(r.wrinkle_area_fraction),
            listed(&r.seconds),
            listed(&r.cpu_stages),
            r.wall_s,
            r.cpu_s.map_or("–".into(), |c| format!("{c:.0}")),
            r.reason.replace('|', "/"),
        ));
    }
    s
}

/// The summary: shapes per exit code, per family, deviation and time quantiles.
pub fn summary(rows: &[Row]) -> String {
    let mut by_exit: BTreeMap<String, usize> = BTreeMap::new();
    for r in rows {
        *by_exit
            .entry(r.exit.map_or("timeout".into(), |c| format!("exit {c}")))
            .or_default() += 1;
    }
    let mut s = format!("{} shapes planned: ", rows.len());
    s.push_str(
        &by_exit
            .iter()
            .map(|(k, n)| format!("{n} {k}"))
            .collect::<Vec<_>>()
            .join(", "),
    );
    s.push_str(".\n\n| family | shapes | exit 0 | max % (median, worst) | mean % (median) | wall s (median, worst) | CPU s (median, worst) |\n|---|---|---|---|---|---|---|\n");
    let families: Vec<&str> = crate::Family::ALL
        .iter()
        .map(|f| f.name())
        .filter(|f| rows.iter().any(|r| r.family == *f))
        .collect();
    let quant = |mut v: Vec<f64>| -> (Option<f64>, Option<f64>) {
        v.sort_by(f64::total_cmp);
        (v.get(v.len() / 2).copied(), v.last().copied())
    };
    for fam in families.iter().chain(std::iter::once(&"all")) {
        let rs: Vec<&Row> = rows
            .iter()
            .filter(|r| *fam == "all" || r.family == *fam)
            .collect();
        let ok = rs.iter().filter(|r| r.exit == Some(0)).count();
        let (max_med, max_worst) = quant(rs.iter().filter_map(|r| r.max_rel_diag).collect());
        let (mean_med, _) = quant(rs.iter().filter_map(|r| r.mean_rel_diag).collect());
        let (t_med, t_worst) = quant(rs.iter().map(|r| r.wall_s).collect());
        let (c_med, c_worst) = quant(rs.iter().filter_map(|r| r.cpu_s).collect());
        let secs = |t: Option<f64>| t.map_or("–".into(), |t| format!("{t:.0}"));
        s.push_str(&format!(
            "| {fam} | {} | {ok} | {}, {} | {} | {}, {} | {}, {} |\n",
            rs.len(),
            pct(max_med),
            pct(max_worst),
            pct(mean_med),
            secs(t_med),
            secs(t_worst),
            secs(c_med),
            secs(c_worst),
        ));
    }
    s.push_str(&stage_summary(rows));
    s
}

/// Per stage over the rows (nothing when no row has stages): wall seconds as the plans report them (`pour` counted
/// in `robustness`, the stage it shares a label with) and sampled CPU seconds,
/// each as (median, worst) over the rows that have the stage.
fn stage_summary(rows: &[Row]) -> String {
    let mut wall: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut cpu: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for r in rows {
        let mut w: BTreeMap<&str, f64> = BTreeMap::new();
        for (k, v) in &r.seconds {
            let k = if k == "pour" {
                "robustness"
            } else {
                k.as_str()
            };
            *w.entry(k).or_default() += v;
        }
        for (k, v) in w {
            wall.entry(k).or_default().push(v);
        }
        for (k, v) in &r.cpu_stages {
            cpu.entry(k.as_str()).or_default().push(*v);
        }
    }
    let stages: std::collections::BTreeSet<&str> = wall
        .keys()
        .chain(cpu.keys())
        .copied()
        .filter(|k| *k != "total")
        .collect();
    if stages.is_empty() {
        return String::new();
    }
    let q = |v: Option<&Vec<f64>>| -> String {
        let Some(v) = v.filter(|v| !v.is_empty()) else {
            return "–".into();
        };
        let mut v = v.clone();
        v.sort_by(f64::total_cmp);
        format!("{:.0}, {:.0}", v[v.len() / 2], v[v.len() - 1])
    };
    let mut s = String::from(
        "\n| stage | wall s (median, worst) | CPU s (median, worst) |\n|---|---|---|\n",
    );
    for k in stages {
        s.push_str(&format!(
            "| {k} | {} | {} |\n",
            q(wall.get(k)),
            q(cpu.get(k))
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_has_one_line_per_family_in_corpus_order() {
        let row = |family: &str, exit: Option<i32>, max: f64| Row {
            family: family.into(),
            exit,
            max_rel_diag: Some(max),
            ..Row::default()
        };
        let rows = [
            row("handle", Some(0), 0.04),
            row("blob", Some(0), 0.03),
            row("handle", None, 0.0),
            row("blob", Some(4), 0.05),
        ];
        let s = summary(&rows);
        assert!(
            s.starts_with("4 shapes planned: 2 exit 0, 1 exit 4, 1 timeout."),
            "{s}"
        );
        let lines: Vec<&str> = s.lines().filter(|l| l.starts_with("| ")).skip(1).collect();
        assert_eq!(lines.len(), 3, "{s}");
        assert!(lines[0].starts_with("| blob | 2 | 1 | 5.00, 5.00 |"), "{s}");
        assert!(lines[1].starts_with("| handle | 2 | 1 |"), "{s}");
        assert!(lines[2].starts_with("| all | 4 | 2 |"), "{s}");
    }

    #[test]
    fn stage_seconds_are_summarized_by_the_plan_s_stage_names() {
        let row = |opt: f64, rob: f64, pour: f64, cpu_opt: f64| Row {
            seconds: [("optimization", opt), ("robustness", rob), ("pour", pour)]
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            cpu_stages: [(stage_key("optimizing panels and orientation"), cpu_opt)]
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            ..Row::default()
        };
        let s = stage_summary(&[row(10.0, 1.0, 2.0, 4.0), row(30.0, 3.0, 4.0, 8.0)]);
        assert!(s.contains("| optimization | 30, 30 | 8, 8 |"), "{s}");
        assert!(s.contains("| robustness | 7, 7 | – |"), "{s}");
        assert!(!s.contains("| pour |"), "{s}");
        assert_eq!(
            last_stage("a stage=\"panels\"\nb stage=\"placing supports\" x\n"),
            Some("placing supports")
        );
        assert_eq!(stage_key("placing supports"), "supports");
    }

    #[test]
    fn a_row_reads_the_plan_json_and_the_error_line() {
        let json: Value = serde_json::from_str(
            r#"{"panels": 9, "orientation": {"polar_deg": 12.0, "azimuth_deg": 90.0},
                "deviation": {"final": {"max_rel_diag": 0.02, "mean_rel_diag": 0.004}},
                "supports": {"figures": {"strings": [{}, {}], "planes": [], "cables": [{}]}},
                "wrinkle_area_fraction": 0.3, "seconds": {"optimize": 12.5, "intake": 0.1}}"#,
        )
        .unwrap();
        let log = "2026-01-01T00:00:00Z  WARN requested 8 panels; raised to 9\nformwork: solver: no orientation\n";
        let r = row_of(&json, log);
        assert_eq!(r.panels, Some(9));
        assert_eq!(r.orientation_deg, Some((12.0, 90.0)));
        assert_eq!((r.max_rel_diag, r.mean_rel_diag), (Some(0.02), Some(0.004)));
        assert_eq!(r.supports, Some((2, 0, 1)));
        assert_eq!(r.seconds["optimize"], 12.5);
        assert_eq!(r.reason, "formwork: solver: no orientation");
        let warned = row_of(&Value::Null, log.lines().next().unwrap());
        assert_eq!(warned.reason, "requested 8 panels; raised to 9");
        assert_eq!(warned.panels, None);
    }
}
