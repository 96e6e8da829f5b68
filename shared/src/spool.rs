//! Spool kinematics: paid-out cord length ↔ drum turns ↔ motor microsteps, with the
//! radius growing by one cord diameter per layer (layer build-up).
//!
//! The cord is fixed to a drum of radius `r₀` and width `w` and wound in layers of
//! `n = ⌊w / d⌋` turns for a cord of diameter `d`. Layer `k` (0-based) winds at the cord
//! centre-line radius `r_k = r₀ + (k + ½)·d`, so after `T = k·n + f` turns (`0 ≤ f < n`)
//!
//! ```text
//! wound(T) = 2π·n·Σ_{j<k} r_j + 2π·f·r_k = 2π·n·(k·r₀ + d·k²/2) + 2π·f·r_k
//! ```
//!
//! which is continuous and piecewise linear in `T`, so its inverse is exact. The paid-out
//! length is `L = cord_length − wound(T)`. Motor microsteps count turns **wound**
//! (positive = reeling in = shorter paid-out length). All lengths in m.

use core::f64::consts::PI;

/// Why a spool or drive description is rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpoolError {
    /// A dimension is not finite and positive.
    NotPositive(&'static str),
    /// The drum is narrower than one cord diameter.
    DrumTooNarrow,
    /// A length outside `0..=cord_length` (or a step count beyond the cord) was asked for.
    OutOfRange,
}

/// Drum and cord geometry (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spool {
    drum_radius: f64,
    cord_diameter: f64,
    cord_length: f64,
    turns_per_layer: f64,
}

fn positive(v: f64, what: &'static str) -> Result<f64, SpoolError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SpoolError::NotPositive(what))
    }
}

impl Spool {
    /// A spool with drum radius, drum width, cord diameter and total cord length, all in m.
    pub fn new(
        drum_radius: f64,
        drum_width: f64,
        cord_diameter: f64,
        cord_length: f64,
    ) -> Result<Spool, SpoolError> {
        let drum_radius = positive(drum_radius, "drum radius")?;
        let drum_width = positive(drum_width, "drum width")?;
        let cord_diameter = positive(cord_diameter, "cord diameter")?;
        let cord_length = positive(cord_length, "cord length")?;
        let turns_per_layer = libm::floor(drum_width / cord_diameter);
        if turns_per_layer < 1.0 {
            return Err(SpoolError::DrumTooNarrow);
        }
        Ok(Spool {
            drum_radius,
            cord_diameter,
            cord_length,
            turns_per_layer,
        })
    }

    /// Total cord length (m).
    pub fn cord_length(&self) -> f64 {
        self.cord_length
    }

    /// Turns per layer `n` (count).
    pub fn turns_per_layer(&self) -> f64 {
        self.turns_per_layer
    }

    /// Cord length wound on the drum for the first `k` complete layers (m).
    fn full_layers_length(&self, k: f64) -> f64 {
        2.0 * PI * self.turns_per_layer * (k * self.drum_radius + 0.5 * self.cord_diameter * k * k)
    }

    /// Centre-line radius of layer `k` (m).
    fn layer_radius(&self, k: f64) -> f64 {
        self.drum_radius + (k + 0.5) * self.cord_diameter
    }

    /// Cord length wound after `turns` ≥ 0 turns from the empty drum (m); negative turns
    /// count as 0.
    pub fn wound_length(&self, turns: f64) -> f64 {
        let t = turns.max(0.0);
        let k = libm::floor(t / self.turns_per_layer);
        let f = t - k * self.turns_per_layer;
        self.full_layers_length(k) + 2.0 * PI * f * self.layer_radius(k)
    }

    /// Radius (m) at which the cord leaves the drum after `turns` wound turns; the
    /// conversion factor between motor torque and cord tension.
    pub fn radius_at(&self, turns: f64) -> f64 {
        self.layer_radius(libm::floor(turns.max(0.0) / self.turns_per_layer))
    }

    /// Inverse of [`Spool::wound_length`]: turns for a wound length ≥ 0 (m).
    ///
    /// The layer index solves `π·n·d·k² + 2π·n·r₀·k = L` for the largest integer `k`
    /// with `full_layers_length(k) ≤ L`; rounding is corrected by one step either way.
    pub fn turns_for_wound(&self, wound: f64) -> f64 {
        let l = wound.max(0.0);
        let (r0, d, n) = (self.drum_radius, self.cord_diameter, self.turns_per_layer);
        let disc = r0 * r0 + l * d / (PI * n);
        let mut k = libm::floor((libm::sqrt(disc) - r0) / d).max(0.0);
        if self.full_layers_length(k) > l && k > 0.0 {
            k -= 1.0;
        }
        if self.full_layers_length(k + 1.0) <= l {
            k += 1.0;
        }
        k * n + (l - self.full_layers_length(k)) / (2.0 * PI * self.layer_radius(k))
    }

    /// Paid-out length (m) after `turns` wound turns.
    pub fn paid_out(&self, turns: f64) -> f64 {
        self.cord_length - self.wound_length(turns)
    }

    /// Wound turns for a paid-out length in `0..=cord_length` (m).
    pub fn turns_for_paid_out(&self, length: f64) -> Result<f64, SpoolError> {
        if !(0.0..=self.cord_length).contains(&length) {
            return Err(SpoolError::OutOfRange);
        }
        Ok(self.turns_for_wound(self.cord_length - length))
    }
}

/// A spool on a stepper: converts paid-out length (m) to absolute microsteps and back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The spool.
    pub spool: Spool,
    /// Microsteps per drum revolution (motor steps × microstepping × gear ratio).
    pub microsteps_per_rev: f64,
}

impl Drive {
    /// A drive with a spool and microsteps per drum revolution.
    pub fn new(spool: Spool, microsteps_per_rev: u32) -> Result<Drive, SpoolError> {
        positive(f64::from(microsteps_per_rev), "microsteps per revolution")?;
        Ok(Drive {
            spool,
            microsteps_per_rev: f64::from(microsteps_per_rev),
        })
    }

    /// Absolute microstep position (wound turns × microsteps/rev, rounded) for a
    /// paid-out length (m).
    pub fn length_to_steps(&self, length: f64) -> Result<i64, SpoolError> {
        let turns = self.spool.turns_for_paid_out(length)?;
        // Bounded: turns ≤ cord length / (2π r₀), far below i64 range for any real spool.
        Ok(libm::round(turns * self.microsteps_per_rev) as i64)
    }

    /// Paid-out length (m) at an absolute microstep position.
    pub fn steps_to_length(&self, steps: i64) -> f64 {
        self.spool.paid_out(steps as f64 / self.microsteps_per_rev)
    }

    /// Paid-out length change (m) per microstep at a paid-out length: the local
    /// resolution, `2π·r / microsteps_per_rev`.
    pub fn metres_per_step(&self, length: f64) -> f64 {
        let turns = self
            .spool
            .turns_for_paid_out(length.clamp(0.0, self.spool.cord_length))
            .unwrap_or(0.0);
        2.0 * PI * self.spool.radius_at(turns) / self.microsteps_per_rev
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn spool() -> Spool {
        // 20 mm drum radius, 30 mm wide, 2 mm cord (15 turns per layer), 10 m of cord.
        Spool::new(0.02, 0.03, 0.002, 10.0).unwrap()
    }

    #[test]
    fn first_layer_is_a_cylinder_at_the_cord_centre_line() {
        let s = spool();
        assert_eq!(s.turns_per_layer(), 15.0);
        let r = 0.02 + 0.001;
        assert!((s.wound_length(1.0) - 2.0 * PI * r).abs() < 1e-15);
        assert!((s.wound_length(15.0) - 15.0 * 2.0 * PI * r).abs() < 1e-12);
    }

    #[test]
    fn second_layer_winds_one_cord_diameter_further_out() {
        let s = spool();
        let per_turn = s.wound_length(16.0) - s.wound_length(15.0);
        assert!((per_turn - 2.0 * PI * (0.02 + 0.003)).abs() < 1e-12);
        assert!((s.radius_at(15.5) - 0.023).abs() < 1e-15);
        // Three full layers: 15 turns each at r₀ + 0.5d, 1.5d, 2.5d.
        let three = 15.0 * 2.0 * PI * (3.0 * 0.02 + 4.5 * 0.002);
        assert!((s.wound_length(45.0) - three).abs() < 1e-12);
    }

    #[test]
    fn build_up_matters_against_a_bare_drum() {
        // Ignoring build-up would misplace the cord end by centimetres over 5 m: the
        // correction must be visible at the scale the plan cares about (µm).
        let s = spool();
        let turns = s.turns_for_paid_out(5.0).unwrap();
        let bare = turns * 2.0 * PI * 0.021;
        assert!((5.0 - bare).abs() > 0.1);
    }

    #[test]
    fn rejects_bad_geometry_and_out_of_range_lengths() {
        assert_eq!(
            Spool::new(0.0, 0.03, 0.002, 1.0),
            Err(SpoolError::NotPositive("drum radius"))
        );
        assert_eq!(
            Spool::new(0.02, f64::NAN, 0.002, 1.0),
            Err(SpoolError::NotPositive("drum width"))
        );
        assert_eq!(
            Spool::new(0.02, 0.001, 0.002, 1.0),
            Err(SpoolError::DrumTooNarrow)
        );
        let s = spool();
        assert_eq!(s.turns_for_paid_out(-1e-9), Err(SpoolError::OutOfRange));
        assert_eq!(s.turns_for_paid_out(10.5), Err(SpoolError::OutOfRange));
        assert_eq!(s.turns_for_paid_out(f64::NAN), Err(SpoolError::OutOfRange));
        assert!(Drive::new(s, 0).is_err());
    }

    #[test]
    fn steps_resolution_follows_the_layer_radius() {
        let d = Drive::new(spool(), 3200).unwrap();
        let full = d.metres_per_step(10.0);
        assert!((full - 2.0 * PI * 0.021 / 3200.0).abs() < 1e-15);
        assert!(d.metres_per_step(0.0) > full);
    }

    proptest! {
        /// wound ∘ turns_for_wound is the identity (to rounding) across layer boundaries.
        #[test]
        fn turns_and_length_are_inverse(l in 0.0f64..10.0) {
            let s = spool();
            let t = s.turns_for_wound(l);
            prop_assert!((s.wound_length(t) - l).abs() < 1e-12);
        }

        /// Wound length is strictly increasing in turns and continuous at layer changes.
        #[test]
        fn wound_length_is_monotone_and_continuous(t in 0.0f64..200.0) {
            let s = spool();
            prop_assert!(s.wound_length(t + 1e-6) > s.wound_length(t));
            let k = libm::floor(t / 15.0) * 15.0;
            prop_assert!((s.wound_length(k - 1e-12) - s.wound_length(k)).abs() < 1e-9);
        }

        /// Length → steps → length is within half a step's length.
        #[test]
        fn steps_round_trip_within_half_a_step(l in 0.0f64..10.0) {
            let d = Drive::new(spool(), 3200).unwrap();
            let steps = d.length_to_steps(l).unwrap();
            prop_assert!((d.steps_to_length(steps) - l).abs() <= 0.5 * d.metres_per_step(l) + 1e-12);
        }
    }
}
