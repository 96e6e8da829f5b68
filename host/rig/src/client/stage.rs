//! Per-device progress of an operation: the stage each device is in, and the one
//! step a round takes it further, decided on a fresh status only.

use formwork_shared::registers as reg;
use formwork_shared::state::{Command, State, ARM_KEY_VALUE};

use super::{DeviceReport, RigClient};
use crate::bus::BusError;
use crate::description::Device;
use crate::status::{Block, DeviceStatus, CONFIG_FIRST, CONFIG_LAST};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stage {
    Configure,
    StartHoming,
    Homing,
    Arm,
    Target,
    Moving,
    Done,
    Failed,
}

/// Where an operation is to take a device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Goal {
    /// Homed and Ready.
    Home,
    /// Holding at its target.
    Apply,
}

pub(super) struct Track {
    pub(super) dev: Device,
    pub(super) support: Option<String>,
    pub(super) target_m: Option<f64>,
    pub(super) plan_id: i32,
    pub(super) stage: Stage,
    pub(super) boot: Option<u16>,
    pub(super) recoveries: u32,
    pub(super) misses: u32,
    pub(super) tries: u32,
    /// Loaded but homed at the start (`--replace`): configured and moved, never homed.
    pub(super) keep_homing: bool,
    /// Already held the plan: only verified.
    pub(super) resumed: bool,
    pub(super) status: Option<DeviceStatus>,
    pub(super) failure: Option<String>,
}

/// Consecutive unanswered status reads after which a device counts as lost.
pub(super) const MAX_MISSES: u32 = 3;
/// Attempts at one stage before the device is given up.
pub(super) const MAX_STAGE_TRIES: u32 = 8;

impl Track {
    pub(super) fn fail(&mut self, why: String) {
        tracing::warn!(device = %self.dev.id, "{why}");
        self.stage = Stage::Failed;
        self.failure = Some(why);
    }

    pub(super) fn enter(&mut self, stage: Stage) {
        tracing::debug!(device = %self.dev.id, ?stage, "stage");
        self.stage = stage;
        self.tries = 0;
    }

    pub(super) fn report(&self) -> DeviceReport {
        let error_m = match (&self.status, self.target_m) {
            (Some(s), Some(t)) => Some(s.measured_length_m - t),
            _ => None,
        };
        DeviceReport {
            device: self.dev.id.clone(),
            unit: self.dev.unit,
            support: self.support.clone(),
            target_m: self.target_m,
            status: self.status.clone(),
            error_m,
            recoveries: self.recoveries,
            resumed: self.resumed,
            failure: self.failure.clone(),
        }
    }
}

impl RigClient {
    /// One round for one device: read its status, then take one step toward `goal`.
    pub(super) async fn advance(&mut self, t: &mut Track, goal: Goal) {
        let st = match self.status(t.dev.unit).await {
            Ok(s) => {
                t.misses = 0;
                s
            }
            Err(e) => {
                t.misses += 1;
                if t.misses >= MAX_MISSES && t.stage != Stage::Failed {
                    t.fail(format!("lost: {e}"));
                }
                return;
            }
        };
        let state = st.state();
        let booted = t.boot.is_some_and(|b| b != st.boot_count);
        t.boot = Some(st.boot_count);
        t.status = Some(st.clone());
        if t.stage == Stage::Failed {
            return;
        }
        if state == Some(State::Fault) {
            t.fail(format!("Fault {} (state {})", st.fault, st.state));
            return;
        }
        if booted {
            if t.recoveries >= self.rig.client.reboot_recoveries {
                t.fail(format!("rebooted again after {} recoveries", t.recoveries));
                return;
            }
            t.recoveries += 1;
            tracing::warn!(device = %t.dev.id, boot = st.boot_count, "controller rebooted; re-homing and re-applying");
            // The reboot lost the homing a loaded device was to keep.
            t.keep_homing = false;
            t.enter(Stage::Configure);
        }
        t.tries += 1;
        if t.tries > MAX_STAGE_TRIES
            && !matches!(t.stage, Stage::Homing | Stage::Moving | Stage::Done)
        {
            let stage = t.stage;
            t.fail(format!(
                "stage {stage:?} did not complete (state {})",
                st.state
            ));
            return;
        }
        let unit = t.dev.unit;
        match (t.stage, state) {
            (Stage::Configure, Some(State::Armed | State::Holding)) => {
                self.command(unit, Command::Disarm).await;
            }
            (Stage::Configure, Some(State::Moving | State::Homing)) => {
                self.command(unit, Command::Stop).await;
            }
            (Stage::Configure, _) => match self.configure(t).await {
                Ok(true) if t.keep_homing && st.homed() && goal == Goal::Apply => {
                    t.enter(Stage::Arm)
                }
                Ok(true) => t.enter(Stage::StartHoming),
                Ok(false) => {}
                Err(e)
                    if e.exception()
                        == Some(formwork_shared::frame::Exception::IllegalDataValue) =>
                {
                    t.fail(format!("settings refused: {e}"));
                }
                Err(e) => tracing::debug!(device = %t.dev.id, "configure: {e}"),
            },
            (Stage::StartHoming, Some(State::Homing)) => t.enter(Stage::Homing),
            (Stage::StartHoming, _) if self.loaded(&st) => {
                t.fail(format!(
                    "loaded: {:.2} N on its cord, above the homing limit {:.2} N; not homed",
                    st.tension_n, self.rig.motion.homing_tension_limit_n
                ));
            }
            (Stage::StartHoming, _) => {
                if self.command(unit, Command::Home).await {
                    t.enter(Stage::Homing);
                }
            }
            (Stage::Homing, Some(State::Ready)) if st.homed() => match goal {
                Goal::Home => t.enter(Stage::Done),
                Goal::Apply => t.enter(Stage::Arm),
            },
            (Stage::Homing, Some(State::NeedsHoming)) => t.enter(Stage::StartHoming),
            (Stage::Homing, _) => {}
            (Stage::Arm, Some(State::Armed)) => t.enter(Stage::Target),
            (Stage::Arm, _) => {
                if self
                    .write(unit, &reg::ARM_KEY, i32::from(ARM_KEY_VALUE))
                    .await
                {
                    t.enter(Stage::Target);
                }
            }
            (Stage::Target, Some(State::Ready)) => t.enter(Stage::Arm),
            (Stage::Target, Some(State::Moving | State::Holding)) => {
                // A write whose reply was lost may already have started the move.
                let raw = self.target_raw(t);
                let read = self
                    .bus
                    .read_range(unit, &reg::TARGET_LENGTH, &reg::TARGET_LENGTH)
                    .await;
                let ours = matches!(&read, Ok(w)
                    if Block::new(&reg::TARGET_LENGTH, w).raw(&reg::TARGET_LENGTH) == raw);
                if ours
                    || (state == Some(State::Holding)
                        && self.write(unit, &reg::TARGET_LENGTH, raw).await)
                {
                    t.enter(Stage::Moving);
                }
            }
            (Stage::Target, _) => {
                let raw = self.target_raw(t);
                if self.write(unit, &reg::TARGET_LENGTH, raw).await {
                    t.enter(Stage::Moving);
                }
            }
            (Stage::Moving, Some(State::Holding | State::Ready)) => {
                let target = t.target_m.unwrap_or(st.measured_length_m);
                let err = st.measured_length_m - target;
                if err.abs() <= self.rig.motion.verify_tolerance_m {
                    t.enter(Stage::Done);
                } else if state == Some(State::Ready) {
                    t.enter(Stage::Arm);
                } else {
                    t.fail(format!(
                        "holds {:.4} m, {:.2} mm from its target",
                        st.measured_length_m,
                        err * 1e3
                    ));
                }
            }
            (Stage::Moving, Some(State::Armed)) => t.enter(Stage::Target),
            (Stage::Moving, Some(State::NeedsHoming)) => t.enter(Stage::Configure),
            (Stage::Moving | Stage::Done | Stage::Failed, _) => {}
        }
    }

    fn target_raw(&self, t: &Track) -> i32 {
        // Checked representable by `check_settings` before anything was sent.
        t.target_m
            .and_then(|m| reg::TARGET_LENGTH.from_si(m))
            .unwrap_or(reg::TARGET_LENGTH.default)
    }

    /// Write the configuration block and read it back; true when it holds our values.
    async fn configure(&mut self, t: &Track) -> Result<bool, BusError> {
        let words = self
            .rig
            .config_words(&t.dev, t.plan_id)
            .map_err(|message| BusError::NoReply {
                unit: t.dev.unit,
                what: "settings".into(),
                attempts: 0,
                last: message,
            })?;
        self.bus
            .write_words(t.dev.unit, &CONFIG_FIRST, &words)
            .await?;
        let back = self
            .bus
            .read_range(t.dev.unit, &CONFIG_FIRST, &CONFIG_LAST)
            .await?;
        Ok(back == words)
    }

    async fn write(&mut self, unit: u8, r: &reg::Register, raw: i32) -> bool {
        match self.bus.write(unit, r, raw).await {
            Ok(()) => true,
            Err(e) => {
                tracing::debug!(unit, "{e}");
                false
            }
        }
    }

    pub(super) async fn command(&mut self, unit: u8, c: Command) -> bool {
        self.write(unit, &reg::COMMAND, i32::from(c.as_u16())).await
    }
}
