//! The periodic control tick of the simulation: the scheduled faults (reboots,
//! stalls, cut cords, e-stop, tension spikes) injected when they fall due, the pour's
//! fill level, started once every planned device holds and held still during an
//! injected pause (with a hold time, emptied after it, the next pour starting once
//! every planned device was set again), and a `clock` event every simulated second,
//! which tests wait on instead of the wall clock.

use formwork_firmware::Controller;
use formwork_shared::state::State;

use super::Sim;
use crate::faults::UnitFault;
use crate::plant::SimHal;

/// Sets (or undoes) a fault injected on a device's board.
type Latch = fn(&mut SimHal);

impl Sim {
    /// The node of unit fault `f` (in `slot` of the applied list) when it falls
    /// due at `t` and has not been applied yet; it counts as applied from then on.
    fn take_due(&mut self, f: &UnitFault, slot: usize, t: u64) -> Option<usize> {
        let i = self.node_index(f.unit)?;
        let due = !self.applied[slot]
            && f.when
                .resolve(self.nodes[i].first_move_us, self.fill_start_us)
                .is_some_and(|at| at <= t);
        self.applied[slot] |= due;
        due.then_some(i)
    }

    /// Fill fraction at `t`: the initial fill f₀, then during the pour
    /// f₀ + (1 − f₀)·min(1, poured / duration), where the time poured is the time
    /// since the pour started less any injected pause.
    fn fill(&self, t: u64, any_move: Option<u64>) -> f64 {
        if self.pour_over() {
            return 0.0;
        }
        let f0 = self.opts.initial_fill;
        let progress = match (self.opts.fill_seconds, self.fill_start_us) {
            (Some(secs), Some(start)) if secs > 0.0 => {
                let stood = self.opts.faults.pour_stall.map_or(0, |p| {
                    p.stood_us(p.when.resolve(any_move, self.fill_start_us), t)
                });
                ((t.saturating_sub(start).saturating_sub(stood)) as f64 * 1e-6 / secs).min(1.0)
            }
            (Some(_), Some(_)) => 1.0,
            _ => 0.0,
        };
        f0 + (1.0 - f0) * progress
    }

    /// Whether the last pour was emptied (and no new one started since).
    fn pour_over(&self) -> bool {
        self.pour_end_us
            .is_some_and(|e| self.fill_start_us.is_some_and(|s| e >= s))
    }

    /// Whether every planned device holds and was set since the last pour ended.
    fn ready_to_pour(&self) -> bool {
        let since = self.pour_end_us;
        self.nodes.iter().any(|n| n.in_plan)
            && self
                .nodes
                .iter()
                .filter(|n| n.in_plan)
                .all(|n| n.state == State::Holding && n.held_since_us > since)
    }

    /// Faults and the pour, at the control tick.
    pub(super) fn tick(&mut self, t: u64) {
        if t >= self.next_clock_us {
            self.events.log(t, None, "clock", &[]);
            self.next_clock_us = t - t % 1_000_000 + 1_000_000;
        }
        let any_move = self.nodes.iter().filter_map(|n| n.first_move_us).min();
        let faults = self.opts.faults.clone();
        let mut slot = 0;
        for f in &faults.reboots {
            if let Some(i) = self.take_due(f, slot, t) {
                self.power_cycle(i, t);
            }
            slot += 1;
        }
        // Faults on a board: a stalled motor (for its value in s, if given, then freed)
        // and a cut cord (for good).
        let injected: [(&[UnitFault], &str, Latch, Option<Latch>); 2] = [
            (
                &faults.stalls,
                "stall",
                |h| h.stalled = true,
                Some(|h| h.stalled = false),
            ),
            (&faults.cuts, "cut", |h| h.cut = true, None),
        ];
        for (list, name, set, undo) in injected {
            for f in list {
                if let Some(i) = self.take_due(f, slot, t) {
                    let event = format!("{name}_injected");
                    self.events.log(t, Some(&self.nodes[i]), &event, &[]);
                    self.hal(i, set);
                    if let (Some(undo), Some(s)) = (undo, f.value) {
                        let end = t + (s.max(0.0) * 1e6) as u64;
                        self.fault_ends.push((end, i, name, undo));
                    }
                }
                slot += 1;
            }
        }
        let (ended, running): (Vec<_>, Vec<_>) = std::mem::take(&mut self.fault_ends)
            .into_iter()
            .partition(|(at, ..)| *at <= t);
        self.fault_ends = running;
        for (_, i, name, undo) in ended {
            let event = format!("{name}_cleared");
            self.events.log(t, Some(&self.nodes[i]), &event, &[]);
            self.hal(i, undo);
        }
        if let Some(w) = faults.estop {
            if !self.applied[slot]
                && w.resolve(any_move, self.fill_start_us)
                    .is_some_and(|at| at <= t)
            {
                self.applied[slot] = true;
                self.events.log(t, None, "estop_injected", &[]);
                for i in 0..self.nodes.len() {
                    self.hal(i, |h| h.estop = true);
                }
            }
        }
        for i in 0..self.nodes.len() {
            let rating = self.nodes[i].rating_n;
            let first_move = self.nodes[i].first_move_us;
            let unit = self.nodes[i].config.unit_id;
            let spike: f64 = faults
                .spikes
                .iter()
                .filter(|f| f.unit == unit)
                .filter_map(|f| {
                    let at = f.when.resolve(first_move, self.fill_start_us)?;
                    (at <= t && t < at + f.duration_us).then(|| f.value.unwrap_or(2.0 * rating))
                })
                .sum();
            self.hal(i, |h| h.spike_n = spike);
        }
        if (self.fill_start_us.is_none() || self.pour_over())
            && self.opts.fill_seconds.is_some()
            && self.ready_to_pour()
        {
            self.fill_start_us = Some(t);
            self.events.log(t, None, "pour_started", &[]);
        }
        if let (Some(start), Some(fill_s), Some(hold_s)) = (
            self.fill_start_us,
            self.opts.fill_seconds,
            self.opts.pour_hold_s,
        ) {
            let end = start + ((fill_s + hold_s) * 1e6) as u64;
            if !self.pour_over() && t >= end {
                self.pour_end_us = Some(t);
                self.events.log(t, None, "pour_ended", &[]);
            }
        }
        let fill = self.fill(t, any_move);
        for i in 0..self.nodes.len() {
            self.hal(i, |h| h.fill = fill);
        }
    }

    fn node_index(&self, unit: u8) -> Option<usize> {
        self.nodes.iter().position(|n| n.config.unit_id == unit)
    }

    fn hal(&mut self, i: usize, f: impl FnOnce(&mut SimHal)) {
        if let Some(ctl) = self.nodes[i].ctl.as_mut() {
            f(ctl.hal_mut());
        }
    }

    /// Power off and on: the drum stays where it is, the controller boots afresh.
    fn power_cycle(&mut self, i: usize, t: u64) {
        let node = &mut self.nodes[i];
        if let Some(ctl) = node.ctl.take() {
            let mut hal = ctl.into_hal();
            hal.power_cycle();
            hal.now_us = t;
            node.ctl = Controller::new(hal, node.config).ok();
            node.state = State::Boot;
        }
        self.events
            .log(t, Some(&self.nodes[i]), "reboot_injected", &[]);
    }
}
