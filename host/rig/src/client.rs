//! The rig client: configure, home, arm, move, verify and stop the controllers on one
//! bus, every device driven by its own small stage machine so that all of them move
//! at once while the host polls them in turn.
//!
//! Each round reads every device's status block — that also feeds the controllers'
//! comm-loss watchdogs — and then advances that device one stage. Decisions are made
//! only on a fresh status, so a lost acknowledgement (the write took effect, its reply
//! did not arrive) is recognised in the next round instead of being repeated blindly.
//! A changed boot counter means the controller rebooted and lost homing and settings:
//! it is configured, homed and moved again (a bounded number of times). A device in
//! Fault is never sent anything but status reads; the others carry on and hold.

use std::time::{Duration, Instant};

use formwork_shared::registers as reg;
use formwork_shared::state::{Command, State};
use serde::Serialize;

use super::bus::{Bus, BusError, BusStats};
use super::description::{Device, RigDescription};
use super::status::{Block, DeviceStatus, STATUS_FIRST, STATUS_LAST};
use super::validate::Assignment;

/// Why an operation could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// A bus failure before anything moved.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// A controller speaks another register map; nothing was sent to any device.
    #[error("device {device} speaks register-map revision {found}, this host speaks {expected}")]
    Protocol {
        /// The device.
        device: String,
        /// Its revision.
        found: u16,
        /// Ours.
        expected: u16,
    },
    /// A controller is in Fault before the operation; nothing was moved.
    #[error("device {device} is in Fault ({fault}); nothing moved — remove the cause, then `formwork rig clear`")]
    Faulted {
        /// The device.
        device: String,
        /// The latched fault.
        fault: String,
    },
    /// A setting the controller cannot hold.
    #[error("{0}")]
    Setting(String),
    /// Devices hold another plan or carry a load, so that the operation would replace
    /// a running cast or home under load; nothing was sent to any device.
    #[error("nothing moved:\n{}", .0.iter().map(|r| format!("  - {r}")).collect::<Vec<_>>().join("\n"))]
    Refused(Vec<String>),
}

impl RigError {
    /// Whether nothing was moved and the rig refused the request as such (exit 6)
    /// rather than failing during it (exit 7).
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            RigError::Protocol { .. } | RigError::Setting(_) | RigError::Refused(_)
        )
    }
}

/// How [`RigClient::apply`] treats a rig that is already set.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ApplyOptions {
    /// Replace what the devices hold: a device holding another plan, or loaded beyond
    /// the homing limit, is reconfigured and moved to this plan — a loaded one only if
    /// it is still homed, and without homing it. Without it such a rig is refused.
    pub replace: bool,
    /// The boot counter each unit had when this plan was last applied (from the
    /// [`AppliedRecord`](crate::applied::AppliedRecord)); a device whose counter moved on
    /// rebooted since and is not taken as still holding the plan.
    pub expected_boots: std::collections::BTreeMap<u8, u16>,
}

/// What an operation ends in for one device.
#[derive(Clone, Debug, Serialize)]
pub struct DeviceReport {
    /// Device id.
    pub device: String,
    /// Unit id.
    pub unit: u8,
    /// The support it sets, if any.
    pub support: Option<String>,
    /// The length it was to reach, m.
    pub target_m: Option<f64>,
    /// The last status read.
    pub status: Option<DeviceStatus>,
    /// Measured − target, m.
    pub error_m: Option<f64>,
    /// Times it rebooted and was recovered.
    pub recoveries: u32,
    /// It already held this plan at its target (same plan id and boot counter, length
    /// within the verify tolerance): verified, nothing written, nothing moved.
    pub resumed: bool,
    /// `None` when it succeeded, else what went wrong.
    pub failure: Option<String>,
}

/// The result of an operation over the whole bus.
#[derive(Clone, Debug, Serialize)]
pub struct OpReport {
    /// Per device, in the order asked for.
    pub devices: Vec<DeviceReport>,
    /// Wall time of the operation, s.
    pub elapsed_s: f64,
    /// Bus traffic of the operation.
    pub bus: BusStats,
}

impl OpReport {
    /// Whether every device succeeded.
    pub fn ok(&self) -> bool {
        self.devices.iter().all(|d| d.failure.is_none())
    }
}

mod stage;

use stage::{Goal, Stage, Track};

/// The host's client of one rig.
pub struct RigClient {
    bus: Bus,
    rig: RigDescription,
}

impl RigClient {
    /// Open `port` for `rig`.
    pub fn open(rig: &RigDescription, port: &str) -> Result<Self, RigError> {
        Ok(Self {
            bus: Bus::open(port, &rig.bus, &rig.client)?,
            rig: rig.clone(),
        })
    }

    /// Traffic counters so far.
    pub fn stats(&self) -> BusStats {
        self.bus.stats()
    }

    /// The rig description in use.
    pub fn rig(&self) -> &RigDescription {
        &self.rig
    }

    /// Read one device's status block.
    pub async fn status(&mut self, unit: u8) -> Result<DeviceStatus, BusError> {
        let words = self
            .bus
            .read_range(unit, &STATUS_FIRST, &STATUS_LAST)
            .await?;
        Ok(DeviceStatus::decode(&words))
    }

    /// Status of `unit` and when its registers were sampled: when the reply arrived
    /// less the reply's own wire time (the controller answers from its latest control
    /// tick as the request ends), so retries and the host's other waits do not shift it.
    pub async fn status_sampled(&mut self, unit: u8) -> (Result<DeviceStatus, BusError>, Instant) {
        let status = self.status(unit).await;
        let words = STATUS_LAST.last_addr() - STATUS_FIRST.addr + 1;
        let reply_s = (5.0 + 2.0 * f64::from(words)) * self.rig.bus.char_time_s();
        let now = Instant::now();
        let at = now
            .checked_sub(Duration::from_secs_f64(reply_s))
            .unwrap_or(now);
        (status, at)
    }

    /// The plan id a device holds.
    pub async fn plan_id(&mut self, unit: u8) -> Result<i32, BusError> {
        let words = self
            .bus
            .read_range(unit, &reg::PLAN_ID, &reg::PLAN_ID)
            .await?;
        Ok(Block::new(&reg::PLAN_ID, &words).raw(&reg::PLAN_ID))
    }

    /// Status of every device, in description order.
    pub async fn status_all(&mut self) -> Vec<(Device, Result<DeviceStatus, BusError>)> {
        let mut out = Vec::new();
        for d in self.rig.devices.clone() {
            let s = self.status(d.unit).await;
            out.push((d, s));
        }
        out
    }

    /// Check that every device answers, speaks our map and is not in Fault — the
    /// precondition of any motion.
    async fn survey(&mut self, tracks: &mut [Track]) -> Result<(), RigError> {
        for t in tracks.iter_mut() {
            let s = self.status(t.dev.unit).await?;
            if s.protocol != reg::PROTOCOL_REVISION {
                return Err(RigError::Protocol {
                    device: t.dev.id.clone(),
                    found: s.protocol,
                    expected: reg::PROTOCOL_REVISION,
                });
            }
            if s.is_faulted() {
                return Err(RigError::Faulted {
                    device: t.dev.id.clone(),
                    fault: s.fault.clone(),
                });
            }
            t.boot = Some(s.boot_count);
            t.status = Some(s);
        }
        Ok(())
    }

    fn tracks(&self, jobs: Vec<(Device, Option<String>, Option<f64>)>, plan_id: i32) -> Vec<Track> {
        jobs.into_iter()
            .map(|(dev, support, target_m)| Track {
                dev,
                support,
                target_m,
                plan_id,
                stage: Stage::Configure,
                boot: None,
                recoveries: 0,
                misses: 0,
                tries: 0,
                keep_homing: false,
                resumed: false,
                status: None,
                failure: None,
            })
            .collect()
    }

    /// Whether a status shows a cord pulling more than the homing limit (a failed load
    /// cell reads as the largest tension, so it counts as loaded).
    pub(super) fn loaded(&self, s: &DeviceStatus) -> bool {
        s.tension_n > self.rig.motion.homing_tension_limit_n
    }

    fn load_refusal(&self, t: &Track, s: &DeviceStatus) -> String {
        format!(
            "device {} is loaded: {:.2} N on its cord, above motion.homing_tension_limit_n \
             {:.2} N; homing would lift what hangs on it",
            t.dev.id, s.tension_n, self.rig.motion.homing_tension_limit_n
        )
    }

    /// Home, arm and move every assigned device to its target, then verify lengths and
    /// plan id. `assignments` come from [`validate`](super::validate::validate).
    ///
    /// A device that already holds this plan — its `PLAN_ID` is `plan_id` (which a
    /// reboot resets to 0), its boot counter is the one `opts` expects (if known), it is
    /// homed and at rest within the verify tolerance of its target — is only verified:
    /// nothing is written to it and it does not move. A device holding another plan,
    /// loaded beyond the homing limit, or restarted since this plan was applied (its
    /// boot counter is not the one `opts` expects: it lost its plan and its homing, and
    /// the crew must look before it is homed again) makes the whole apply refuse
    /// ([`RigError::Refused`], nothing sent) unless `opts.replace`; even then a loaded
    /// device is never homed (one that lost its homing is refused).
    pub async fn apply(
        &mut self,
        assignments: &[Assignment],
        plan_id: u32,
        opts: &ApplyOptions,
    ) -> Result<OpReport, RigError> {
        let jobs = assignments
            .iter()
            .map(|a| (a.device.clone(), Some(a.support.clone()), Some(a.target_m)))
            .collect();
        // The register holds the id's bits as a signed 32-bit value.
        let mut tracks = self.tracks(jobs, plan_id as i32);
        self.check_settings(&tracks)?;
        let start = Instant::now();
        let before = self.bus.stats();
        self.survey(&mut tracks).await?;
        let mut refusals = Vec::new();
        for t in tracks.iter_mut() {
            let Some(s) = t.status.clone() else { continue };
            let held = self.plan_id(t.dev.unit).await?;
            let at_target = t.target_m.is_some_and(|target| {
                (s.measured_length_m - target).abs() <= self.rig.motion.verify_tolerance_m
            });
            let same_boot = opts
                .expected_boots
                .get(&t.dev.unit)
                .is_none_or(|b| *b == s.boot_count);
            let at_rest = matches!(
                s.state(),
                Some(State::Holding | State::Ready | State::Armed)
            ) && !s.in_motion();
            if held == t.plan_id && same_boot && s.homed() && at_rest && at_target {
                tracing::info!(device = %t.dev.id, "already holds this plan; verified, not moved");
                t.resumed = true;
                t.stage = Stage::Done;
                continue;
            }
            let loaded = self.loaded(&s);
            if let Some(expected) = opts.expected_boots.get(&t.dev.unit) {
                if *expected != s.boot_count && !opts.replace {
                    refusals.push(format!(
                        "device {} restarted since this plan was applied (boot {} → {}): it \
                         lost its plan and its homing; check its cord, then `--replace` homes \
                         it (unloaded only) and applies the plan again",
                        t.dev.id, expected, s.boot_count
                    ));
                }
            }
            if held != 0 && held != t.plan_id && !opts.replace {
                refusals.push(format!(
                    "device {} holds plan {:#010x}, not this plan {:#010x}; \
                     `--replace` replaces it",
                    t.dev.id, held as u32, t.plan_id as u32
                ));
            }
            if loaded && !opts.replace {
                refusals.push(format!(
                    "{}; unload it, or `--replace` to move it to this plan without homing",
                    self.load_refusal(t, &s)
                ));
            } else if loaded && !s.homed() {
                refusals.push(format!(
                    "{}, and it is not homed: it cannot be moved until unloaded",
                    self.load_refusal(t, &s)
                ));
            } else if loaded {
                t.keep_homing = true;
            }
        }
        if !refusals.is_empty() {
            return Err(RigError::Refused(refusals));
        }
        Ok(self.run(&mut tracks, Goal::Apply, start, before).await)
    }

    /// Home `devices` (all when empty) and leave them Ready; keeps each device's plan id.
    /// A loaded device is refused ([`RigError::Refused`], nothing sent).
    pub async fn home(&mut self, units: &[u8]) -> Result<OpReport, RigError> {
        let mut jobs = Vec::new();
        for d in self.rig.devices.clone() {
            if units.is_empty() || units.contains(&d.unit) {
                jobs.push((d, None, None));
            }
        }
        let mut tracks = self.tracks(jobs, 0);
        for t in &mut tracks {
            t.plan_id = self.plan_id(t.dev.unit).await?;
        }
        self.check_settings(&tracks)?;
        let start = Instant::now();
        let before = self.bus.stats();
        self.survey(&mut tracks).await?;
        let refusals: Vec<String> = tracks
            .iter()
            .filter_map(|t| {
                let s = t.status.as_ref()?;
                self.loaded(s).then(|| self.load_refusal(t, s))
            })
            .collect();
        if !refusals.is_empty() {
            return Err(RigError::Refused(refusals));
        }
        Ok(self.run(&mut tracks, Goal::Home, start, before).await)
    }

    fn check_settings(&self, tracks: &[Track]) -> Result<(), RigError> {
        for t in tracks {
            self.rig
                .config_words(&t.dev, t.plan_id)
                .map_err(RigError::Setting)?;
            if let Some(target) = t.target_m {
                if reg::TARGET_LENGTH.from_si(target).is_none() {
                    return Err(RigError::Setting(format!(
                        "device {}: target {target} m cannot be written",
                        t.dev.id
                    )));
                }
            }
        }
        Ok(())
    }

    /// Drive surveyed `tracks` to `goal`; `start` and `before` are when the operation
    /// began and the bus counters then.
    async fn run(
        &mut self,
        tracks: &mut [Track],
        goal: Goal,
        start: Instant,
        before: BusStats,
    ) -> OpReport {
        let deadline = start + Duration::from_secs_f64(self.rig.client.operation_timeout_s);
        while tracks
            .iter()
            .any(|t| !matches!(t.stage, Stage::Done | Stage::Failed))
        {
            if Instant::now() > deadline {
                for t in tracks.iter_mut().filter(|t| t.stage != Stage::Done) {
                    if t.stage != Stage::Failed {
                        let stage = t.stage;
                        t.fail(format!("timed out in stage {stage:?}"));
                    }
                }
                break;
            }
            for t in tracks.iter_mut() {
                self.advance(t, goal).await;
            }
        }
        if goal == Goal::Apply {
            for t in tracks.iter_mut().filter(|t| t.stage == Stage::Done) {
                match self.plan_id(t.dev.unit).await {
                    Ok(id) if id == t.plan_id => {}
                    Ok(id) => t.fail(format!("holds plan id {id:#x}, expected {:#x}", t.plan_id)),
                    Err(e) => t.fail(format!("plan id not confirmed: {e}")),
                }
            }
        }
        let after = self.bus.stats();
        OpReport {
            devices: tracks.iter().map(Track::report).collect(),
            elapsed_s: start.elapsed().as_secs_f64(),
            bus: BusStats {
                requests: after.requests - before.requests,
                attempts: after.attempts - before.attempts,
                timeouts: after.timeouts - before.timeouts,
                bad_replies: after.bad_replies - before.bad_replies,
                exceptions: after.exceptions - before.exceptions,
            },
        }
    }

    /// Stop every device: a broadcast Stop, then each device confirmed at rest (a
    /// unicast Stop is repeated to any still moving) within `deadline_s`.
    pub async fn stop_all(&mut self, deadline_s: f64) -> OpReport {
        let start = Instant::now();
        let before = self.bus.stats();
        self.bus
            .broadcast(&reg::COMMAND, Command::Stop.as_u16())
            .await;
        let mut tracks = self.tracks(
            self.rig
                .devices
                .iter()
                .map(|d| (d.clone(), None, None))
                .collect(),
            0,
        );
        let deadline = start + Duration::from_secs_f64(deadline_s);
        loop {
            let mut pending = false;
            for t in tracks.iter_mut().filter(|t| t.stage != Stage::Done) {
                match self.status(t.dev.unit).await {
                    Ok(s) if !s.in_motion() => {
                        t.status = Some(s);
                        t.failure = None;
                        t.stage = Stage::Done;
                    }
                    Ok(s) => {
                        t.status = Some(s);
                        t.failure = Some("still moving".into());
                        self.command(t.dev.unit, Command::Stop).await;
                        pending = true;
                    }
                    Err(e) => {
                        t.failure = Some(format!("not confirmed: {e}"));
                        pending = true;
                    }
                }
            }
            if !pending || Instant::now() > deadline {
                break;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        let after = self.bus.stats();
        OpReport {
            devices: tracks.iter().map(Track::report).collect(),
            elapsed_s: start.elapsed().as_secs_f64(),
            bus: BusStats {
                requests: after.requests - before.requests,
                attempts: after.attempts - before.attempts,
                timeouts: after.timeouts - before.timeouts,
                bad_replies: after.bad_replies - before.bad_replies,
                exceptions: after.exceptions - before.exceptions,
            },
        }
    }

    /// Clear the latched fault of every device in Fault (the cause must be gone; the
    /// controller refuses otherwise). Returns per device what happened.
    pub async fn clear_faults(&mut self) -> Vec<(String, Result<String, BusError>)> {
        let mut out = Vec::new();
        for d in self.rig.devices.clone() {
            let r = match self.status(d.unit).await {
                Ok(s) if s.is_faulted() => {
                    match self
                        .bus
                        .write(
                            d.unit,
                            &reg::COMMAND,
                            i32::from(Command::ClearFault.as_u16()),
                        )
                        .await
                    {
                        Ok(()) => self
                            .status(d.unit)
                            .await
                            .map(|n| format!("{} cleared → {}", s.fault, n.state)),
                        Err(e) => Err(e),
                    }
                }
                Ok(s) => Ok(format!("no fault ({})", s.state)),
                Err(e) => Err(e),
            };
            out.push((d.id.clone(), r));
        }
        out
    }
}
