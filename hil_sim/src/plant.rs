//! The simulated hardware under one controller: stepper, drum and cord, encoder, home
//! end stop, load cell with noise, e-stop input, persistent storage and the UART.
//!
//! Mechanics: the drum's absolute position is `wound_steps` microsteps of cord wound
//! (0 = all cord paid out); the paid-out length follows from the shared spool model,
//! so the firmware's kinematics and the plant's are the same formula. The stepper
//! follows each `move_to` at once (its step generator keeps up with the profile)
//! unless it is stalled, the e-stop cuts its power, or the cord reaches a hard end
//! (nothing paid out, or all of it): then the drum stays and the encoder shows it.
//!
//! Load: a string holds the fabric, whose stiffness grows with the fill. With fill
//! fraction f, the plan's expected tension T(f) at the planned unloaded length Lₚ and
//! a load stiffness k·f (N/m), the cord tension at paid-out length L is
//!
//! ```text
//! T = max(0, T(f) + k·f·(Lₚ − L)) + noise + spike
//! ```
//!
//! so an empty bag pulls nothing, and a string reeled in shorter than planned pulls
//! harder; a cut cord pulls nothing. Noise is Gaussian with standard deviation σ (N).

use std::collections::VecDeque;
use std::convert::Infallible;

use formwork_firmware::hal::{self, RECORD_LEN, RECORD_SLOTS};
use formwork_shared::spool::Drive;

/// A small, seeded generator (xorshift64*), so that runs repeat exactly.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed (any value; 0 is remapped).
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && self.uniform() < p
    }
}

/// The UART as the controller sees it: bytes the bus delivered, bytes it sends.
#[derive(Debug, Default)]
pub struct SimUart {
    /// Received, not yet read by the controller.
    pub rx: VecDeque<u8>,
    /// Written by the controller, not yet put on the wire.
    pub tx: Vec<u8>,
}

impl embedded_io::ErrorType for SimUart {
    type Error = Infallible;
}

impl embedded_io::Read for SimUart {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        let n = buf.len().min(self.rx.len());
        for (slot, b) in buf.iter_mut().zip(self.rx.drain(..n)) {
            *slot = b;
        }
        Ok(n)
    }
}

impl embedded_io::ReadReady for SimUart {
    fn read_ready(&mut self) -> Result<bool, Infallible> {
        Ok(!self.rx.is_empty())
    }
}

impl embedded_io::Write for SimUart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        self.tx.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

impl embedded_io::WriteReady for SimUart {
    fn write_ready(&mut self) -> Result<bool, Infallible> {
        Ok(true)
    }
}

/// What the load on a device follows.
#[derive(Clone, Debug)]
pub struct LoadModel {
    /// Expected tension at fill fractions 0.1 … 1.0 (N); zeros when no plan.
    pub tension_by_fill_n: [f64; 10],
    /// Planned unloaded length, m.
    pub planned_length_m: f64,
    /// Load stiffness at full fill, N/m.
    pub stiffness_n_m: f64,
}

impl LoadModel {
    /// Expected tension at fill `f` (piecewise linear from 0 at empty), N.
    fn expected(&self, f: f64) -> f64 {
        let f = f.clamp(0.0, 1.0);
        let k = (f * 10.0).floor() as usize;
        let at = |i: usize| {
            if i == 0 {
                0.0
            } else {
                self.tension_by_fill_n[i - 1]
            }
        };
        if k >= 10 {
            return at(10);
        }
        let w = f * 10.0 - k as f64;
        at(k) + (at(k + 1) - at(k)) * w
    }

    /// Tension at fill `f` and paid-out length `l`, N (noise-free).
    pub fn tension(&self, f: f64, l: f64) -> f64 {
        (self.expected(f) + self.stiffness_n_m * f * (self.planned_length_m - l)).max(0.0)
    }
}

/// The simulated board of one device.
pub struct SimHal {
    /// Bus UART.
    pub uart: SimUart,
    /// Simulation time, µs (set by the simulator before each poll).
    pub now_us: u64,
    /// Fill fraction of the pour now (set by the simulator).
    pub fill: f64,
    /// E-stop chain open (set by the simulator).
    pub estop: bool,
    /// Motor stalled: the drum does not follow.
    pub stalled: bool,
    /// Extra tension now (a spike), N.
    pub spike_n: f64,
    /// The cord is cut: it carries nothing from then on.
    pub cut: bool,
    drive: Drive,
    encoder_per_step: f64,
    home_length_m: f64,
    wound_steps: i64,
    max_wound_steps: i64,
    step_origin: i64,
    enc_origin: i64,
    enabled: bool,
    load: LoadModel,
    noise_n: f64,
    rng: Rng,
    persist: [Option<[u8; RECORD_LEN]>; RECORD_SLOTS],
}

impl SimHal {
    /// A board whose drum starts with `initial_length_m` paid out.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        drive: Drive,
        encoder_counts_per_rev: u32,
        home_length_m: f64,
        initial_length_m: f64,
        load: LoadModel,
        noise_n: f64,
        seed: u64,
    ) -> Self {
        let cord = drive.spool.cord_length();
        let wound = |l: f64| drive.length_to_steps(l.clamp(0.0, cord)).unwrap_or(0);
        let wound_steps = wound(initial_length_m);
        Self {
            uart: SimUart::default(),
            now_us: 0,
            fill: 0.0,
            estop: false,
            stalled: false,
            spike_n: 0.0,
            cut: false,
            drive,
            encoder_per_step: f64::from(encoder_counts_per_rev) / drive.microsteps_per_rev,
            home_length_m,
            wound_steps,
            max_wound_steps: wound(0.0),
            step_origin: wound_steps,
            enc_origin: wound_steps,
            enabled: false,
            load,
            noise_n,
            rng: Rng::new(seed),
            persist: [None; RECORD_SLOTS],
        }
    }

    /// Power-up: the step counter and encoder restart from zero where the drum is.
    pub fn power_cycle(&mut self) {
        self.step_origin = self.wound_steps;
        self.enc_origin = self.wound_steps;
        self.enabled = false;
        self.uart = SimUart::default();
    }

    /// Paid-out length now, m.
    pub fn length_m(&self) -> f64 {
        self.drive.steps_to_length(self.wound_steps)
    }

    /// Noise-free tension now, N (0 once the cord is cut).
    pub fn true_tension_n(&self) -> f64 {
        if self.cut {
            0.0
        } else {
            self.load.tension(self.fill, self.length_m()) + self.spike_n
        }
    }
}

impl hal::Clock for SimHal {
    fn now_us(&mut self) -> u64 {
        self.now_us
    }
}

impl hal::Stepper for SimHal {
    fn set_enabled(&mut self, enabled: bool) {
        self.enabled = enabled;
    }

    fn move_to(&mut self, microsteps: i64) {
        if !self.enabled || self.stalled || self.estop {
            return;
        }
        self.wound_steps = self
            .step_origin
            .saturating_add(microsteps)
            .clamp(0, self.max_wound_steps);
    }
}

impl hal::Encoder for SimHal {
    fn count(&mut self) -> i64 {
        ((self.wound_steps - self.enc_origin) as f64 * self.encoder_per_step).round() as i64
    }
}

impl hal::EndStop for SimHal {
    fn home_closed(&mut self) -> bool {
        self.length_m() <= self.home_length_m
    }
}

impl hal::LoadCell for SimHal {
    fn tension_n(&mut self) -> f64 {
        self.true_tension_n() + self.noise_n * self.rng.normal()
    }
}

impl hal::EStop for SimHal {
    fn estop_active(&mut self) -> bool {
        self.estop
    }
}

impl hal::Persist for SimHal {
    fn load(&mut self, slot: usize, record: &mut [u8; RECORD_LEN]) -> bool {
        match self.persist[slot] {
            Some(r) => {
                *record = r;
                true
            }
            None => false,
        }
    }

    fn store(&mut self, slot: usize, record: &[u8; RECORD_LEN]) {
        self.persist[slot] = Some(*record);
    }
}

impl formwork_firmware::Hal for SimHal {
    type Uart = SimUart;

    fn uart(&mut self) -> &mut SimUart {
        &mut self.uart
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_follows_the_plan_and_the_length() {
        let m = LoadModel {
            tension_by_fill_n: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0],
            planned_length_m: 0.5,
            stiffness_n_m: 1000.0,
        };
        assert_eq!(m.tension(0.0, 0.2), 0.0, "an empty bag pulls nothing");
        assert!((m.tension(0.55, 0.5) - 5.5).abs() < 1e-12);
        assert!(
            (m.tension(1.0, 0.499) - 11.0).abs() < 1e-9,
            "1 mm short at k = 1000 N/m"
        );
        assert_eq!(m.tension(1.0, 0.6), 0.0, "slack cord");
    }

    #[test]
    fn noise_is_seeded_and_roughly_standard() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let xs: Vec<f64> = (0..20_000).map(|_| a.normal()).collect();
        assert!(xs
            .iter()
            .zip((0..).map(|_| b.normal()))
            .all(|(x, y)| *x == y));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }
}
