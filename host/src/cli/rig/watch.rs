//! `rig status`, `rig clear` and `rig monitor`: reading the rig while it holds.

use std::io::Write;
use std::time::{Duration, Instant};

use formwork::rig::description::RigDescription;
use formwork::rig::monitor::{AlarmKind, Pour, Reading, Snapshot};
use formwork::rig::plan::RigPlan;
use formwork::rig::validate::Assignment;
use serde::Serialize;

use super::{mm, open};
use crate::cli::exit::{Exit, Failure};
use crate::cli::output::emit;
use crate::cli::Ctx;

#[derive(Serialize)]
struct StatusRow {
    device: String,
    unit: u8,
    support: Option<String>,
    planned_m: Option<f64>,
    plan_id: Option<String>,
    status: Option<formwork::rig::status::DeviceStatus>,
    error: Option<String>,
}

pub(super) async fn run_status(
    rig: &RigDescription,
    plan: Option<&RigPlan>,
    port: &str,
    ctx: &Ctx,
) -> Result<(), Failure> {
    let mut client = open(rig, port)?;
    let mut rows = Vec::new();
    for (d, s) in client.status_all().await {
        let planned_m = plan.zip(d.serves.as_deref()).and_then(|(p, id)| {
            p.string(id)
                .map(|s| s.unloaded_length_m)
                .or_else(|| p.plane(id).map(|pl| pl.height_above_base_m))
        });
        let plan_id = match &s {
            Ok(_) => client
                .plan_id(d.unit)
                .await
                .ok()
                .map(|id| format!("{:#010x}", id as u32)),
            Err(_) => None,
        };
        let (status, error) = match s {
            Ok(s) => (Some(s), None),
            Err(e) => (None, Some(e.to_string())),
        };
        rows.push(StatusRow {
            device: d.id.clone(),
            unit: d.unit,
            support: d.serves.clone(),
            planned_m,
            plan_id,
            status,
            error,
        });
    }
    #[derive(Serialize)]
    struct Out<'a> {
        devices: &'a [StatusRow],
    }
    emit(ctx, &Out { devices: &rows }, |w| {
        writeln!(
            w,
            "{:<6} {:>4} {:<7} {:<12} {:<11} {:>10} {:>11} {:>9} {:>5} {:<10} faults",
            "device",
            "unit",
            "support",
            "state",
            "fault",
            "planned mm",
            "measured mm",
            "tension N",
            "boots",
            "plan id"
        )?;
        for r in &rows {
            match &r.status {
                Some(s) => writeln!(
                    w,
                    "{:<6} {:>4} {:<7} {:<12} {:<11} {:>10} {:>11.2} {:>9.2} {:>5} {:<10} {}",
                    r.device,
                    r.unit,
                    r.support.as_deref().unwrap_or("-"),
                    s.state,
                    s.fault,
                    mm(r.planned_m),
                    s.measured_length_m * 1e3,
                    s.tension_n,
                    s.boot_count,
                    r.plan_id.as_deref().unwrap_or("-"),
                    s.fault_history.join(" ")
                )?,
                None => writeln!(
                    w,
                    "{:<6} {:>4} {:<7} no reply: {}",
                    r.device,
                    r.unit,
                    r.support.as_deref().unwrap_or("-"),
                    r.error.as_deref().unwrap_or("")
                )?,
            }
        }
        Ok(())
    })?;
    let missing: Vec<&str> = rows
        .iter()
        .filter(|r| r.status.is_none())
        .map(|r| r.device.as_str())
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(Failure::new(
            Exit::RigFault,
            "rig status",
            format!("no reply from {}", missing.join(", ")),
        ))
    }
}

pub(super) async fn run_clear(rig: &RigDescription, port: &str, ctx: &Ctx) -> Result<(), Failure> {
    let mut client = open(rig, port)?;
    let results = client.clear_faults().await;
    #[derive(Serialize)]
    struct Row {
        device: String,
        result: String,
        ok: bool,
    }
    let rows: Vec<Row> = results
        .into_iter()
        .map(|(device, r)| match r {
            Ok(result) => Row {
                device,
                result,
                ok: true,
            },
            Err(e) => Row {
                device,
                result: e.to_string(),
                ok: false,
            },
        })
        .collect();
    emit(
        ctx,
        &serde_json::json!({ "devices": rows.iter().map(|r| serde_json::json!({"device": r.device, "result": r.result, "ok": r.ok})).collect::<Vec<_>>() }),
        |w| {
            for r in &rows {
                writeln!(w, "{:<6} {}", r.device, r.result)?;
            }
            Ok(())
        },
    )?;
    if rows.iter().all(|r| r.ok) {
        Ok(())
    } else {
        Err(Failure::new(
            Exit::RigFault,
            "rig clear",
            "some devices could not be cleared",
        ))
    }
}

/// `rig monitor`: a snapshot every `interval` s until `duration` s or Ctrl-C; with
/// `--json` each snapshot is one JSON object on its own line of stdout (a stream).
pub(super) async fn run_monitor(
    plan: &RigPlan,
    rig: &RigDescription,
    assignments: &[Assignment],
    port: &str,
    duration: Option<f64>,
    interval: f64,
    ctx: &Ctx,
) -> Result<(), Failure> {
    let mut client = open(rig, port)?;
    let start = Instant::now();
    let period = Duration::from_secs_f64(interval.max(0.05));
    // The alarms (kind, device) of the last snapshot: one is logged when it is raised,
    // not again at every snapshot while it lasts.
    let mut active: Vec<(AlarmKind, Option<String>)> = Vec::new();
    let ctrl_c = tokio::signal::ctrl_c();
    tokio::pin!(ctrl_c);
    let mut pour = Pour::new(plan);
    let last: Snapshot = loop {
        let mut readings = Vec::new();
        for a in assignments {
            let (status, at) = client.status_sampled(a.device.unit).await;
            readings.push(Reading {
                status: status.ok(),
                at_s: at.saturating_duration_since(start).as_secs_f64(),
            });
        }
        let snap = pour.snapshot(plan, assignments, &readings);
        emit(ctx, &snap, |w| write_snapshot(w, &snap))?;
        let now: Vec<(AlarmKind, Option<String>)> = snap
            .alarms
            .iter()
            .map(|a| (a.kind, a.device.clone()))
            .collect();
        for (a, key) in snap.alarms.iter().zip(&now) {
            if !active.contains(key) {
                tracing::warn!("{a}");
            }
        }
        active = now;
        if duration.is_some_and(|d| start.elapsed().as_secs_f64() >= d) {
            break snap;
        }
        tokio::select! {
            _ = tokio::time::sleep(period) => {}
            _ = &mut ctrl_c => break snap,
        }
    };
    let faulted = last
        .alarms
        .iter()
        .any(|a| matches!(a.kind, AlarmKind::Fault | AlarmKind::NoReply));
    if faulted {
        Err(Failure::new(
            Exit::RigFault,
            "rig monitor",
            "a device faulted or stopped answering",
        ))
    } else {
        Ok(())
    }
}

/// One line per snapshot: time, fill with its 5–95 % bounds (or the fills it cannot
/// tell apart), rate, each string's measured / expected tension, alarms.
fn write_snapshot(w: &mut dyn Write, snap: &Snapshot) -> std::io::Result<()> {
    let strings: Vec<String> = snap
        .strings
        .iter()
        .map(|s| {
            format!(
                "{} {}/{} N",
                s.string,
                s.tension_n.map_or("-".into(), |t| format!("{t:.1}")),
                s.expected_n.map_or("-".into(), |t| format!("{t:.1}"))
            )
        })
        .collect();
    let fill = if snap.ambiguous {
        let modes: Vec<String> = snap
            .modes
            .iter()
            .map(|m| format!("{:.0} % ({:.0} %)", m.fill * 100.0, m.probability * 100.0))
            .collect();
        format!("fill AMBIGUOUS: {}", modes.join(" or "))
    } else {
        format!(
            "fill {:>5.1} % ({:.0}–{:.0} %)",
            snap.fill * 100.0,
            snap.fill_low * 100.0,
            snap.fill_high * 100.0
        )
    };
    let alarms: Vec<&str> = snap.alarms.iter().map(|a| a.message.as_str()).collect();
    writeln!(
        w,
        "t={:>6.1} s  {fill}  {:+.2} %/s  {}{}",
        snap.at_s,
        snap.fill_rate_per_s * 100.0,
        strings.join("  "),
        if alarms.is_empty() {
            String::new()
        } else {
            format!("  ALARM: {}", alarms.join("; "))
        }
    )
}
