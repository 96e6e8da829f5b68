//! `hil_sim`: the rig's real firmware — one `Controller` per device of a rig
//! description — on simulated motors, spools, cords and load cells, sharing one
//! simulated RS-485 line behind a pseudo-terminal.
//!
//! It prints the pseudo-terminal's path on stdout (one line) and can symlink it
//! (`--link`); open that path with any Modbus RTU master. Logs and events go to stderr
//! (`RUST_LOG`), events also to `--events FILE` as JSON lines. SIGINT or SIGTERM end it
//! cleanly (exit 0).

#![forbid(unsafe_code)]

mod events;
mod faults;
mod plant;
mod sim;
mod wire;

use std::io::Read;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use formwork_firmware::{Config, Controller};
use formwork_rig::description::RigDescription;
use formwork_rig::plan::RigPlan;

use faults::{probability, unit_at, FaultPlan, PourStall, UnitFault, When};
use plant::{LoadModel, SimHal};
use sim::{Node, Sim, SimOptions};

#[derive(Parser, Debug)]
#[command(
    name = "hil_sim",
    version,
    about = "Simulated rig: the firmware on simulated hardware behind a pseudo-terminal"
)]
struct Args {
    /// Rig description (rig.toml).
    #[arg(long)]
    rig: PathBuf,
    /// Rig plan whose expected tensions the loads follow during the pour.
    #[arg(long)]
    plan: Option<PathBuf>,
    /// Also make PATH a symlink to the pseudo-terminal (removed on exit).
    #[arg(long, value_name = "PATH")]
    link: Option<PathBuf>,
    /// Pour duration, s, starting when every planned device first holds (0: full at
    /// once); without it there is no pour.
    #[arg(long, value_name = "T")]
    fill_seconds: Option<f64>,
    /// Seconds a full cast stays before it is emptied (default: it stays); the next
    /// pour starts once every planned device was set again.
    #[arg(long, value_name = "S")]
    pour_hold: Option<f64>,
    /// Fill fraction of the cast at start, 0..=1 (a host restarted mid-pour); the pour
    /// of --fill-seconds goes on from it to full.
    #[arg(long, value_parser = probability, default_value_t = 0.0)]
    initial_fill: f64,
    /// Load stiffness at full fill, N/m.
    #[arg(long, default_value_t = 2000.0)]
    load_stiffness: f64,
    /// Load-cell noise, standard deviation in N.
    #[arg(long, default_value_t = 0.02)]
    noise_n: f64,
    /// Paid-out length of every drum at start, m (default: each device's min_length_m).
    #[arg(long)]
    initial_length: Option<f64>,
    /// Control tick, µs (the firmware is also polled at every byte and frame end).
    #[arg(long, default_value_t = 500)]
    tick_us: u64,
    /// Seed of noise and fault injection.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Probability that a byte on the wire has a bit flipped.
    #[arg(long, value_parser = probability, default_value_t = 0.0)]
    corrupt_rate: f64,
    /// Probability that a reply is lost.
    #[arg(long, value_parser = probability, default_value_t = 0.0)]
    drop_rate: f64,
    /// Lose the reply to the first write of command V (1 Home, 2 Stop, 3
    /// ClearFault, 4 Disarm) to the COMMAND register; the command still takes
    /// effect.
    #[arg(long, value_name = "V")]
    drop_command_reply: Option<u16>,
    /// Probability that a reply is delayed by --delay-ms.
    #[arg(long, value_parser = probability, default_value_t = 0.0)]
    delay_rate: f64,
    /// Delay of a delayed reply, ms.
    #[arg(long, default_value_t = 200)]
    delay_ms: u64,
    /// Power-cycle a device: UNIT@T, UNIT@move+T or UNIT@pour+T (repeatable).
    #[arg(long, value_name = "UNIT@TIME")]
    reboot: Vec<UnitFault>,
    /// Stall a device's motor: UNIT@T, UNIT@move+T or UNIT@pour+T, from then on or,
    /// with :SECONDS, for that long (repeatable).
    #[arg(long, value_name = "UNIT@TIME")]
    stall: Vec<UnitFault>,
    /// Tension added for SECONDS (default 0.2): UNIT@TIME[:NEWTONS[:SECONDS]], NEWTONS
    /// negative for a drop, default twice the rating (repeatable).
    // clap prints this doc verbatim as the option's help: its brackets mark the optional
    // parts (as in the parser's errors), and escaping them would print the backslashes.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, value_name = "UNIT@TIME[:N[:S]]")]
    tension_spike: Vec<UnitFault>,
    /// Cut a device's cord from then on (its tension drops to 0): UNIT@T, UNIT@move+T
    /// or UNIT@pour+T (repeatable).
    #[arg(long, value_name = "UNIT@TIME", value_parser = unit_at)]
    cut: Vec<UnitFault>,
    /// Pause the pour at T, move+T or pour+T for S seconds (default: for ever).
    #[arg(long, value_name = "TIME[:S]")]
    stall_pour: Option<PourStall>,
    /// Open the e-stop chain of every device at T, move+T or pour+T.
    #[arg(long, value_name = "TIME")]
    estop: Option<When>,
    /// Write events as JSON lines to FILE.
    #[arg(long, value_name = "FILE")]
    events: Option<PathBuf>,
}

fn main() {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .init();
    let args = Args::parse();
    if let Err(e) = run(args) {
        eprintln!("hil_sim: {e}");
        std::process::exit(1);
    }
}

fn nodes(args: &Args, rig: &RigDescription, plan: Option<&RigPlan>) -> Result<Vec<Node>, String> {
    let mut nodes = Vec::new();
    for (i, d) in rig.devices.iter().enumerate() {
        let drive = d
            .drive()
            .map_err(|e| format!("device {}: spool rejected: {e:?}", d.id))?;
        let serves = d.serves.as_deref();
        let string = plan.zip(serves).and_then(|(p, id)| p.string(id));
        let plane = plan.zip(serves).and_then(|(p, id)| p.plane(id));
        let load = match (string, plane) {
            (Some(s), _) => LoadModel {
                // A level the plan did not compute follows the bridge across it.
                tension_by_fill_n: formwork_rig::plan::FILL_FRACTIONS
                    .map(|f| s.bridged_tension_n(f)),
                planned_length_m: s.unloaded_length_m,
                stiffness_n_m: args.load_stiffness,
            },
            (None, Some(p)) => LoadModel {
                tension_by_fill_n: formwork_rig::plan::FILL_FRACTIONS.map(|f| f * p.load_full_n),
                planned_length_m: p.height_above_base_m,
                stiffness_n_m: args.load_stiffness,
            },
            (None, None) => LoadModel {
                tension_by_fill_n: [0.0; 10],
                planned_length_m: 0.0,
                stiffness_n_m: 0.0,
            },
        };
        let hal = SimHal::new(
            drive,
            d.counts_per_rev(),
            d.home_length_m,
            args.initial_length.unwrap_or(d.min_length_m),
            load,
            args.noise_n,
            args.seed.wrapping_add(i as u64 * 7919),
        );
        let config = Config {
            unit_id: d.unit,
            baud: rig.bus.baud,
            drive,
            encoder_counts_per_rev: d.counts_per_rev(),
        };
        let ctl = Controller::new(hal, config)
            .map_err(|e| format!("device {}: firmware refused its configuration: {e:?}", d.id))?;
        nodes.push(Node::new(
            d.id.clone(),
            ctl,
            string.is_some() || plane.is_some(),
            d.tension_rating_n,
            (d.home_length_m, d.travel_m),
        ));
    }
    Ok(nodes)
}

fn run(args: Args) -> Result<(), String> {
    let rig = RigDescription::load(&args.rig).map_err(|e| e.to_string())?;
    let plan = match &args.plan {
        Some(p) => Some(RigPlan::load(p).map_err(|e| e.to_string())?),
        None => None,
    };
    let nodes = nodes(&args, &rig, plan.as_ref())?;

    let (master, slave) =
        serialport::TTYPort::pair().map_err(|e| format!("cannot open a pseudo-terminal: {e}"))?;
    let path = serialport::SerialPort::name(&slave).ok_or("the pseudo-terminal has no path")?;
    let mut reader = master
        .try_clone_native()
        .map_err(|e| format!("pseudo-terminal: {e}"))?;
    let mut writer = master;
    if let Some(link) = &args.link {
        let _ = std::fs::remove_file(link);
        std::os::unix::fs::symlink(&path, link)
            .map_err(|e| format!("cannot link {}: {e}", link.display()))?;
    }

    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| format!("cannot handle signals: {e}"))?;
    }

    let start = Instant::now();
    let (tx, rx) = std::sync::mpsc::channel();
    let reader_stop = Arc::clone(&stop);
    serialport::SerialPort::set_timeout(&mut reader, std::time::Duration::from_millis(20))
        .map_err(|e| format!("pseudo-terminal: {e}"))?;
    std::thread::spawn(move || {
        let mut buf = [0u8; 512];
        while !reader_stop.load(std::sync::atomic::Ordering::Relaxed) {
            match reader.read(&mut buf) {
                Ok(0) => {}
                Ok(n) => {
                    let t = start.elapsed().as_micros() as u64;
                    if tx.send((t, buf[..n].to_vec())).is_err() {
                        break;
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    tracing::error!("pseudo-terminal read failed: {e}");
                    break;
                }
            }
        }
    });

    let events = events::EventLog::new(args.events.as_deref())
        .map_err(|e| format!("cannot write events: {e}"))?;
    let opts = SimOptions {
        char_s: rig.bus.char_time_s(),
        t35_us: (rig.bus.t35_s() * 1e6).ceil() as u64,
        tick_us: args.tick_us.max(50),
        fill_seconds: args.fill_seconds.filter(|t| t.is_finite() && *t >= 0.0),
        initial_fill: args.initial_fill,
        pour_hold_s: args.pour_hold.filter(|t| t.is_finite() && *t >= 0.0),
        faults: FaultPlan {
            corrupt_rate: args.corrupt_rate,
            drop_rate: args.drop_rate,
            drop_command_reply: args.drop_command_reply,
            delay_rate: args.delay_rate,
            delay_us: args.delay_ms * 1000,
            reboots: args.reboot.clone(),
            stalls: args.stall.clone(),
            spikes: args.tension_spike.clone(),
            cuts: args.cut.clone(),
            pour_stall: args.stall_pour,
            estop: args.estop,
        },
        seed: args.seed,
    };
    let mut sim = Sim::new(nodes, opts, events);
    println!("{path}");
    let result = sim.run(start, &rx, &mut writer, &stop);
    sim.log_summary();
    drop(slave);
    if let Some(link) = &args.link {
        let _ = std::fs::remove_file(link);
    }
    for (id, unit, state) in sim.summary() {
        tracing::info!("device {id} (unit {unit}) ends in {state}");
    }
    result.map_err(|e| format!("pseudo-terminal write failed: {e}"))
}
