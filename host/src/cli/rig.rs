//! `formwork rig …`: lay out, apply, inspect, home, stop and monitor the support rig.

use std::io::Write;
use std::path::PathBuf;

use formwork::rig::applied::{plan_id_text, AppliedRecord};
use formwork::rig::client::{ApplyOptions, OpReport, RigClient, RigError};
use formwork::rig::description::RigDescription;
use formwork::rig::layout::{layout, layout_table, LayoutDefaults};

use formwork::rig::plan::RigPlan;
use formwork::rig::validate::{validate, Assignment};
use serde::Serialize;

mod watch;

use super::exit::{Exit, Failure};
use super::output::emit;
use super::Ctx;

/// Drive the support rig (winches and actuators on one Modbus RTU bus).
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: RigCommand,
}

/// The bus to talk to.
#[derive(Clone, Debug, clap::Args)]
struct BusArgs {
    /// Rig description (rig.toml).
    #[arg(long)]
    rig: PathBuf,
    /// Serial port of the RS-485 adapter (or hil_sim's pseudo-terminal).
    #[arg(long)]
    port: String,
}

#[derive(Clone, Debug, clap::Subcommand)]
enum RigCommand {
    /// Validate PLAN against the rig, then home, arm, move every device and verify;
    /// devices that already hold PLAN are only verified.
    Apply {
        /// The rig plan (plan.json).
        plan: PathBuf,
        #[command(flatten)]
        bus: BusArgs,
        /// Replace another plan the devices hold, or move loaded devices that are still
        /// homed to this plan (never homing them); without it such a rig is refused.
        #[arg(long)]
        replace: bool,
    },
    /// Read every device's state, length and tension.
    Status {
        #[command(flatten)]
        bus: BusArgs,
        /// Compare lengths with this plan.
        #[arg(long)]
        plan: Option<PathBuf>,
    },
    /// Home devices (all, or those given by --unit) and leave them Ready.
    Home {
        #[command(flatten)]
        bus: BusArgs,
        /// Unit id to home (repeatable; default all).
        #[arg(long)]
        unit: Vec<u8>,
    },
    /// Stop every device (broadcast), then confirm each is at rest.
    Stop {
        #[command(flatten)]
        bus: BusArgs,
    },
    /// Clear the latched fault of every faulted device whose cause is gone.
    Clear {
        #[command(flatten)]
        bus: BusArgs,
    },
    /// Watch the pour: tension per string against expected, fill progress, alarms.
    Monitor {
        #[command(flatten)]
        bus: BusArgs,
        /// The applied plan.
        #[arg(long)]
        plan: PathBuf,
        /// Stop after this many seconds (default: until Ctrl-C).
        #[arg(long)]
        duration: Option<f64>,
        /// Seconds between snapshots.
        #[arg(long, default_value_t = 0.5)]
        interval: f64,
    },
    /// Print where to mount each winch and actuator for PLAN; optionally write a
    /// starting rig description.
    Layout {
        /// The rig plan (plan.json).
        plan: PathBuf,
        /// Write a starting rig.toml here.
        #[arg(long)]
        write: Option<PathBuf>,
    },
}

/// Run `rig`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    match &args.command {
        RigCommand::Layout { plan, write } => run_layout(plan, write.as_ref(), ctx),
        RigCommand::Apply { plan, bus, replace } => {
            let plan = load_plan(plan)?;
            let rig = load_rig(bus)?;
            let assignments = validate(&plan, &rig).map_err(|violations| {
                let list: Vec<String> = violations.iter().map(|v| format!("  - {v}")).collect();
                Failure {
                    exit: Exit::RigRefused,
                    message: format!(
                        "rig apply: the rig cannot execute this plan; nothing moved:\n{}",
                        list.join("\n")
                    ),
                }
            })?;
            let record = AppliedRecord::path_for(&bus.rig);
            let expected_boots = match AppliedRecord::load(&record) {
                Ok(r) => r
                    .map(|r| r.expected_boots(plan.plan_id()))
                    .unwrap_or_default(),
                Err(e) => {
                    tracing::warn!("{e}; deciding by the plan ids the devices hold");
                    Default::default()
                }
            };
            let opts = ApplyOptions {
                replace: *replace,
                expected_boots,
            };
            block_on(run_apply(&plan, &rig, &assignments, bus, &opts, ctx))
        }
        RigCommand::Status { bus, plan } => {
            let rig = load_rig(bus)?;
            let plan = plan.as_deref().map(load_plan).transpose()?;
            block_on(watch::run_status(&rig, plan.as_ref(), &bus.port, ctx))
        }
        RigCommand::Home { bus, unit } => {
            let rig = load_rig(bus)?;
            block_on(async {
                let mut client = open(&rig, &bus.port)?;
                let report = client
                    .home(unit)
                    .await
                    .map_err(|e| rig_failure("rig home", e))?;
                finish_op("rig home", &report, ctx)
            })
        }
        RigCommand::Stop { bus } => {
            let rig = load_rig(bus)?;
            block_on(async {
                let mut client = open(&rig, &bus.port)?;
                let report = client
                    .stop_all(2.0 + rig.motion.max_velocity_m_s / rig.motion.stop_decel_m_s2)
                    .await;
                finish_op("rig stop", &report, ctx)
            })
        }
        RigCommand::Clear { bus } => {
            let rig = load_rig(bus)?;
            block_on(watch::run_clear(&rig, &bus.port, ctx))
        }
        RigCommand::Monitor {
            bus,
            plan,
            duration,
            interval,
        } => {
            let plan = load_plan(plan)?;
            let rig = load_rig(bus)?;
            let assignments = validate(&plan, &rig).map_err(|v| {
                Failure::new(
                    Exit::RigRefused,
                    "rig monitor",
                    format!("plan does not fit the rig: {}", v[0]),
                )
            })?;
            block_on(watch::run_monitor(
                &plan,
                &rig,
                &assignments,
                &bus.port,
                *duration,
                *interval,
                ctx,
            ))
        }
    }
}

fn load_plan(path: &std::path::Path) -> Result<RigPlan, Failure> {
    RigPlan::load(path).map_err(|e| Failure {
        exit: Exit::Invalid,
        message: e.to_string(),
    })
}

fn load_rig(bus: &BusArgs) -> Result<RigDescription, Failure> {
    RigDescription::load(&bus.rig).map_err(|e| Failure {
        exit: Exit::Invalid,
        message: e.to_string(),
    })
}

fn block_on<F: std::future::Future<Output = Result<(), Failure>>>(f: F) -> Result<(), Failure> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| Failure::new(Exit::Io, "starting the async runtime", e))?
        .block_on(f)
}

fn open(rig: &RigDescription, port: &str) -> Result<RigClient, Failure> {
    RigClient::open(rig, port).map_err(|e| Failure::new(Exit::RigFault, "rig", e))
}

fn rig_failure(what: &str, e: RigError) -> Failure {
    let exit = if e.is_refusal() {
        Exit::RigRefused
    } else {
        Exit::RigFault
    };
    Failure::new(exit, what, e)
}

fn mm(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{:.2}", v * 1e3))
}

fn write_report(w: &mut dyn Write, report: &OpReport) -> std::io::Result<()> {
    writeln!(
        w,
        "{:<6} {:>4} {:<7} {:>10} {:>11} {:>8} {:>9} {:<12} result",
        "device", "unit", "support", "target mm", "measured mm", "error mm", "tension N", "state"
    )?;
    for d in &report.devices {
        let s = d.status.as_ref();
        writeln!(
            w,
            "{:<6} {:>4} {:<7} {:>10} {:>11} {:>8} {:>9} {:<12} {}",
            d.device,
            d.unit,
            d.support.as_deref().unwrap_or("-"),
            mm(d.target_m),
            mm(s.map(|s| s.measured_length_m)),
            mm(d.error_m),
            s.map_or("-".into(), |s| format!("{:.2}", s.tension_n)),
            s.map_or("-", |s| s.state.as_str()),
            match (&d.failure, d.recoveries) {
                (Some(f), _) => format!("FAILED: {f}"),
                (None, _) if d.resumed => "ok (held the plan; not moved)".into(),
                (None, 0) => "ok".into(),
                (None, n) => format!("ok after {n} reboot recovery(ies)"),
            }
        )?;
    }
    writeln!(
        w,
        "{:.2} s, {} requests, {} retries ({} timeouts, {} bad replies)",
        report.elapsed_s,
        report.bus.requests,
        report.bus.attempts - report.bus.requests,
        report.bus.timeouts,
        report.bus.bad_replies
    )
}

/// Deadline for confirming a stop, s: the stop from full speed plus slack.
fn stop_deadline(rig: &RigDescription) -> f64 {
    2.0 + rig.motion.max_velocity_m_s / rig.motion.stop_decel_m_s2
}

/// Ctrl-C during an operation: stop every device before giving up the bus, so that
/// nothing keeps moving until its watchdog.
async fn interrupted(client: &mut RigClient, rig: &RigDescription, what: &str) -> Failure {
    let report = client.stop_all(stop_deadline(rig)).await;
    let moving: Vec<&str> = report
        .devices
        .iter()
        .filter(|d| d.failure.is_some())
        .map(|d| d.device.as_str())
        .collect();
    let cause = if moving.is_empty() {
        "interrupted; every device stopped".to_string()
    } else {
        format!("interrupted; stop NOT confirmed by {}", moving.join(", "))
    };
    Failure::new(Exit::RigFault, what, cause)
}

/// `Err` naming every failed device, when any failed.
fn check_op(what: &str, report: &OpReport) -> Result<(), Failure> {
    if report.ok() {
        return Ok(());
    }
    let failed: Vec<String> = report
        .devices
        .iter()
        .filter_map(|d| Some(format!("{} ({})", d.device, d.failure.as_ref()?)))
        .collect();
    Err(Failure::new(
        Exit::RigFault,
        what,
        format!("failed on {}", failed.join(", ")),
    ))
}

fn finish_op(what: &str, report: &OpReport, ctx: &Ctx) -> Result<(), Failure> {
    emit(ctx, report, |w| write_report(w, report))?;
    check_op(what, report)
}

#[derive(Serialize)]
struct ApplyOutput<'a> {
    plan_id: String,
    #[serde(flatten)]
    report: &'a OpReport,
}

async fn run_apply(
    plan: &RigPlan,
    rig: &RigDescription,
    assignments: &[Assignment],
    bus: &BusArgs,
    opts: &ApplyOptions,
    ctx: &Ctx,
) -> Result<(), Failure> {
    let mut client = open(rig, &bus.port)?;
    let result = tokio::select! {
        r = client.apply(assignments, plan.plan_id(), opts) => Some(r),
        _ = tokio::signal::ctrl_c() => None,
    };
    let report = match result {
        Some(r) => r.map_err(|e| rig_failure("rig apply", e))?,
        None => return Err(interrupted(&mut client, rig, "rig apply").await),
    };
    let record = AppliedRecord::from_report(plan.plan_id(), &report);
    if !record.devices.is_empty() {
        if let Err(e) = record.save(&AppliedRecord::path_for(&bus.rig)) {
            tracing::warn!("{e}; the next apply decides by the plan ids the devices hold");
        }
    }
    let out = ApplyOutput {
        plan_id: plan_id_text(plan.plan_id()),
        report: &report,
    };
    emit(ctx, &out, |w| {
        writeln!(w, "plan {} ({})", out.plan_id, plan.model.name)?;
        write_report(w, &report)?;
        if report.devices.iter().all(|d| d.resumed) {
            writeln!(
                w,
                "every device already held this plan: verified, nothing moved"
            )?;
        }
        Ok(())
    })?;
    check_op("rig apply", &report)
}

fn run_layout(path: &std::path::Path, write: Option<&PathBuf>, ctx: &Ctx) -> Result<(), Failure> {
    let plan = load_plan(path)?;
    if plan.strings.is_empty() && plan.planes.is_empty() {
        return Err(Failure::new(
            Exit::Invalid,
            format!("rig layout: {}", path.display()),
            "the plan has no strings and no planes: there is nothing for a rig to set \
             (cables are sewn in and passive)",
        ));
    }
    let rig = layout(&plan, &LayoutDefaults::default());
    if let Some(path) = write {
        rig.save(path)
            .map_err(|e| Failure::new(Exit::Io, "rig layout", e))?;
    }
    #[derive(Serialize)]
    struct Out<'a> {
        model: &'a str,
        devices: &'a [formwork::rig::description::Device],
        written: Option<String>,
    }
    let out = Out {
        model: &plan.model.name,
        devices: &rig.devices,
        written: write.map(|p| p.display().to_string()),
    };
    emit(ctx, &out, |w| {
        writeln!(
            w,
            "{}: {} winches, {} actuators (rig frame: z up, origin at the suspension height)",
            plan.model.name,
            plan.strings.len(),
            plan.planes.len()
        )?;
        write!(w, "{}", layout_table(&rig))?;
        if let Some(p) = write {
            writeln!(
                w,
                "wrote {} (edit spool, travel and ratings to match your hardware)",
                p.display()
            )?;
        }
        Ok(())
    })
}
