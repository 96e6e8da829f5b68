//! The simulation loop: controllers, plants and the wire, advanced event by event in
//! real time.
//!
//! Time is virtual but paced by the wall clock: each event (a byte arriving, a frame's
//! t3.5 silence elapsing, the periodic control tick) is processed with its own exact
//! time stamp once the wall clock has reached it, so the firmware sees the line timing
//! of the configured baud rate even when the operating system wakes us late.

mod tick;

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use formwork_firmware::{Config, Controller};
use formwork_shared::registers as reg;
use formwork_shared::state::State;

use crate::events::EventLog;
use crate::faults::FaultPlan;
use crate::plant::{Rng, SimHal};
use crate::wire::{split_frames, Source, Wire};

/// One device on the bus.
pub struct Node {
    /// Device id from the rig description.
    pub id: String,
    /// Firmware configuration (unit id, baud, drive).
    pub config: Config,
    /// Whether the plan gives this device something to set (it counts for the pour).
    pub in_plan: bool,
    /// Tension rating, N (the default spike is twice it).
    pub rating_n: f64,
    /// The controller; `None` only while it is being power-cycled.
    ctl: Option<Controller<SimHal>>,
    state: State,
    first_move_us: Option<u64>,
    /// When it last entered Holding.
    held_since_us: Option<u64>,
    /// Travel of its rig description (home end stop, longest length), m.
    travel_m: (f64, f64),
    /// Shortest and longest paid-out length the plant reached, m.
    reached_m: (f64, f64),
    last_frame_us: u64,
    frames_seen: u16,
    fault_us: Option<u64>,
}

impl Node {
    /// A device running `ctl`, whose travel is `travel_m` (home end stop, longest
    /// length; m).
    pub fn new(
        id: String,
        ctl: Controller<SimHal>,
        in_plan: bool,
        rating_n: f64,
        travel_m: (f64, f64),
    ) -> Self {
        let l = ctl.hal().length_m();
        Self {
            id,
            config: *ctl.config(),
            in_plan,
            rating_n,
            ctl: Some(ctl),
            state: State::Boot,
            first_move_us: None,
            held_since_us: None,
            travel_m,
            reached_m: (l, l),
            last_frame_us: 0,
            frames_seen: 0,
            fault_us: None,
        }
    }
}

/// Simulator settings besides the devices.
pub struct SimOptions {
    /// Character time, s.
    pub char_s: f64,
    /// t3.5 silence, µs.
    pub t35_us: u64,
    /// Control tick, µs.
    pub tick_us: u64,
    /// Pour duration, s (`None`: no pour).
    pub fill_seconds: Option<f64>,
    /// Fill fraction before the pour starts (a cast already partly filled), 0..=1.
    pub initial_fill: f64,
    /// How long a full cast stays before it is emptied, s (`None`: it stays).
    pub pour_hold_s: Option<f64>,
    /// What to inject.
    pub faults: FaultPlan,
    /// Seed of the fault generator.
    pub seed: u64,
}

/// An injected fault that ends: when (µs), on which node, its name, what undoes it.
pub(crate) type FaultEnd = (u64, usize, &'static str, fn(&mut SimHal));

/// The running simulation.
pub struct Sim {
    nodes: Vec<Node>,
    wire: Wire,
    opts: SimOptions,
    rng: Rng,
    clock_us: u64,
    next_tick_us: u64,
    frame_end_us: Option<u64>,
    held: Vec<(u64, usize, Vec<u8>)>,
    applied: Vec<bool>,
    fill_start_us: Option<u64>,
    pour_end_us: Option<u64>,
    /// Injected faults that end.
    fault_ends: Vec<FaultEnd>,
    next_clock_us: u64,
    to_host: Vec<u8>,
    events: EventLog,
    /// Whether the reply [`FaultPlan::drop_command_reply`] names was lost.
    command_reply_dropped: bool,
}

impl Sim {
    /// A simulation of `nodes`.
    pub fn new(nodes: Vec<Node>, opts: SimOptions, events: EventLog) -> Self {
        let n_faults =
            opts.faults.reboots.len() + opts.faults.stalls.len() + opts.faults.cuts.len() + 1;
        Self {
            nodes,
            wire: Wire::new(opts.char_s),
            rng: Rng::new(opts.seed ^ 0x5EED),
            clock_us: 0,
            next_tick_us: 0,
            frame_end_us: None,
            held: Vec::new(),
            applied: vec![false; n_faults],
            fill_start_us: None,
            pour_end_us: None,
            fault_ends: Vec::new(),
            next_clock_us: 0,
            to_host: Vec::new(),
            events,
            command_reply_dropped: false,
            opts,
        }
    }

    /// Run until `stop` is set or the host side closes. `host_rx` yields (arrival µs,
    /// bytes) read from the pseudo-terminal; replies are written to `host_tx`.
    pub fn run(
        &mut self,
        start: Instant,
        host_rx: &Receiver<(u64, Vec<u8>)>,
        host_tx: &mut dyn Write,
        stop: &AtomicBool,
    ) -> std::io::Result<()> {
        while !stop.load(Ordering::Relaxed) {
            while let Ok((t, bytes)) = host_rx.try_recv() {
                self.host_sent(t, bytes);
            }
            let next = self.next_event_us();
            let wall = start.elapsed().as_micros() as u64;
            if next > wall {
                if !self.to_host.is_empty() {
                    host_tx.write_all(&self.to_host)?;
                    host_tx.flush()?;
                    self.to_host.clear();
                }
                match host_rx.recv_timeout(Duration::from_micros(next - wall)) {
                    Ok((t, bytes)) => self.host_sent(t, bytes),
                    Err(RecvTimeoutError::Timeout) => {}
                    Err(RecvTimeoutError::Disconnected) => break,
                }
                continue;
            }
            self.process(next);
        }
        Ok(())
    }

    /// Queue one read of the host's bytes: each frame in it after the first starts a
    /// t3.5 silence after the one before ([`split_frames`]).
    fn host_sent(&mut self, arrival_us: u64, bytes: Vec<u8>) {
        for (k, frame) in split_frames(&bytes).into_iter().enumerate() {
            let ready = match k {
                0 => arrival_us,
                _ => arrival_us.max(self.wire.idle_from_us() + self.opts.t35_us + 1),
            };
            let frame = self.corrupt(frame.to_vec());
            self.wire.send(Source::Host, ready, frame);
        }
    }

    fn corrupt(&mut self, mut bytes: Vec<u8>) -> Vec<u8> {
        for b in &mut bytes {
            if self.rng.chance(self.opts.faults.corrupt_rate) {
                *b ^= 1 << (self.rng.uniform() * 8.0) as u32;
            }
        }
        bytes
    }

    fn next_event_us(&self) -> u64 {
        let mut next = self.next_tick_us;
        if let Some(t) = self.wire.next_us() {
            next = next.min(t);
        }
        if let Some(t) = self.frame_end_us {
            next = next.min(t);
        }
        if let Some(t) = self.held.iter().map(|h| h.0).min() {
            next = next.min(t);
        }
        next
    }

    /// Process everything due at `t` (µs), then poll every controller at `t`.
    fn process(&mut self, t: u64) {
        let t = t.max(self.clock_us);
        self.clock_us = t;
        while let Some(b) = self.wire.pop_due(t) {
            for (i, node) in self.nodes.iter_mut().enumerate() {
                if b.from != Source::Node(i) {
                    if let Some(ctl) = node.ctl.as_mut() {
                        ctl.hal_mut().uart.rx.push_back(b.byte);
                    }
                }
            }
            if b.from != Source::Host {
                self.to_host.push(b.byte);
            }
            self.frame_end_us = Some(t + self.opts.t35_us + 1);
        }
        if self.frame_end_us.is_some_and(|f| f <= t) {
            self.frame_end_us = None;
        }
        let due: Vec<(u64, usize, Vec<u8>)> = {
            let (due, keep) = std::mem::take(&mut self.held)
                .into_iter()
                .partition(|h| h.0 <= t);
            self.held = keep;
            due
        };
        for (_, i, bytes) in due {
            let bytes = self.corrupt(bytes);
            self.wire.send(Source::Node(i), t, bytes);
        }
        if self.next_tick_us <= t {
            self.tick(t);
            self.next_tick_us = t + self.opts.tick_us;
        }
        self.poll_all(t);
    }

    fn poll_all(&mut self, t: u64) {
        for i in 0..self.nodes.len() {
            let Some(ctl) = self.nodes[i].ctl.as_mut() else {
                continue;
            };
            ctl.hal_mut().now_us = t;
            ctl.poll();
            let tx = std::mem::take(&mut ctl.hal_mut().uart.tx);
            let state = ctl.state();
            let fault = ctl.fault();
            let frames = ctl.counters().server_message;
            let velocity = ctl.register(&reg::CURRENT_VELOCITY);
            let plan_id = ctl.register(&reg::PLAN_ID);
            let target = reg::TARGET_LENGTH.to_si(ctl.register(&reg::TARGET_LENGTH));
            let length = ctl.hal().length_m();
            let tension = ctl.hal().true_tension_n();
            let node = &mut self.nodes[i];
            node.reached_m = (node.reached_m.0.min(length), node.reached_m.1.max(length));
            if frames != node.frames_seen {
                node.frames_seen = frames;
                node.last_frame_us = t;
            }
            if state != node.state {
                let from = node.state;
                node.state = state;
                if state == State::Moving && node.first_move_us.is_none() {
                    node.first_move_us = Some(t);
                }
                if state == State::Holding {
                    node.held_since_us = Some(t);
                }
                node.fault_us = (state == State::Fault).then_some(t);
                let last_frame = node.last_frame_us as f64 * 1e-6;
                self.events.log(
                    t,
                    Some(&self.nodes[i]),
                    "state",
                    &[
                        ("from", from.name().into()),
                        ("to", state.name().into()),
                        ("fault", fault.name().into()),
                        ("length_m", length.into()),
                        ("tension_n", tension.into()),
                        ("plan_id", plan_id.into()),
                        ("target_m", target.into()),
                        ("last_frame_s", last_frame.into()),
                    ],
                );
            }
            let node = &mut self.nodes[i];
            if node.fault_us.is_some() && velocity == 0 {
                node.fault_us = None;
                self.events.log(
                    t,
                    Some(&self.nodes[i]),
                    "at_rest",
                    &[("length_m", length.into())],
                );
            }
            if !tx.is_empty() {
                let command = !self.command_reply_dropped
                    && self
                        .opts
                        .faults
                        .drop_command_reply
                        .is_some_and(|v| is_command_write_reply(&tx, v));
                self.command_reply_dropped |= command;
                let drop = command || self.rng.chance(self.opts.faults.drop_rate);
                let delay = !drop && self.rng.chance(self.opts.faults.delay_rate);
                if drop {
                    self.events
                        .log(t, Some(&self.nodes[i]), "reply_dropped", &[]);
                } else if delay {
                    self.held.push((t + self.opts.faults.delay_us, i, tx));
                } else {
                    let tx = self.corrupt(tx);
                    self.wire.send(Source::Node(i), t, tx);
                }
            }
        }
    }

    /// Log one `summary` event per device at `t_us`: its travel and the shortest and
    /// longest length the plant reached.
    pub fn log_summary(&mut self) {
        let t = self.clock_us;
        for n in &self.nodes {
            self.events.log(
                t,
                Some(n),
                "summary",
                &[
                    ("state", n.state.name().into()),
                    ("home_length_m", n.travel_m.0.into()),
                    ("travel_m", n.travel_m.1.into()),
                    ("min_length_m", n.reached_m.0.into()),
                    ("max_length_m", n.reached_m.1.into()),
                ],
            );
        }
    }

    /// Devices and their last states (for the exit summary).
    pub fn summary(&self) -> Vec<(String, u8, &'static str)> {
        self.nodes
            .iter()
            .map(|n| (n.id.clone(), n.config.unit_id, n.state.name()))
            .collect()
    }
}

/// Whether `reply` answers a write of `value` to the COMMAND register
/// (function 06 echoes the address and value it wrote).
fn is_command_write_reply(reply: &[u8], value: u16) -> bool {
    reply.len() >= 6
        && reply[1] == 6
        && u16::from_be_bytes([reply[2], reply[3]]) == reg::COMMAND.addr
        && u16::from_be_bytes([reply[4], reply[5]]) == value
}
