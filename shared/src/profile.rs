//! Trapezoidal motion profile along one axis (the paid-out length, m): accelerate at
//! `a`, cruise at `v_max`, decelerate at `a` to rest at the target — or a triangle when
//! the distance is too short to reach `v_max`.
//!
//! The profile may start in motion (`v₀ ≠ 0`), which is how a controlled stop or a new
//! target during a move is planned: if the target lies behind the stopping point
//! `x₀ + sign(v₀)·v₀²/(2a)`, the profile first stops there and then moves back from rest.
//! From rest (or heading toward the target with room to stop) the peak speed is
//!
//! ```text
//! v_p = min(v_max, √(a·D + v₀²/2)),   D = |x₁ − x₀|
//! ```
//!
//! with phases `v₀ → v_p` (distance |v_p² − v₀²|/2a), cruise, and `v_p → 0` (v_p²/2a).
//! Times in s, positions in m, velocities in m/s, accelerations in m/s².

/// One constant-acceleration piece.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// Start time (s from the profile's start).
    t0: f64,
    /// Duration (s).
    dt: f64,
    /// Position (m) and velocity (m/s) at `t0`.
    x0: f64,
    v0: f64,
    /// Acceleration (m/s²).
    a: f64,
}

impl Segment {
    fn at(&self, tau: f64) -> (f64, f64) {
        (
            self.x0 + self.v0 * tau + 0.5 * self.a * tau * tau,
            self.v0 + self.a * tau,
        )
    }
}

/// Why a profile cannot be planned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileError {
    /// A position or velocity is not finite.
    NotFinite,
    /// `v_max` or `a` is not finite and positive.
    BadLimit,
}

/// A planned motion: sample it with [`Trapezoid::sample`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trapezoid {
    segments: [Segment; 4],
    count: usize,
    target: f64,
    duration: f64,
}

impl Trapezoid {
    /// Plan from position `x0` (m) and velocity `v0` (m/s) to rest at `x1` (m) with speed
    /// limit `v_max` (m/s) and acceleration `a` (m/s²).
    pub fn plan(x0: f64, v0: f64, x1: f64, v_max: f64, a: f64) -> Result<Trapezoid, ProfileError> {
        if !(x0.is_finite() && v0.is_finite() && x1.is_finite()) {
            return Err(ProfileError::NotFinite);
        }
        if !(v_max.is_finite() && v_max > 0.0 && a.is_finite() && a > 0.0) {
            return Err(ProfileError::BadLimit);
        }
        let mut p = Trapezoid {
            segments: [Segment {
                t0: 0.0,
                dt: 0.0,
                x0,
                v0,
                a: 0.0,
            }; 4],
            count: 0,
            target: x1,
            duration: 0.0,
        };
        let (mut x, mut v) = (x0, v0);
        if v != 0.0 {
            let s = v.signum();
            let stop_at = x + s * v * v / (2.0 * a);
            if (x1 - stop_at) * s < 0.0 {
                p.push(x, v, -s * a, v.abs() / a);
                x = stop_at;
                v = 0.0;
            }
        }
        let d = x1 - x;
        if d != 0.0 {
            let s = d.signum();
            let (dist, u) = (d.abs(), v.abs());
            let vp = v_max.min(libm::sqrt(a * dist + 0.5 * u * u));
            let d1 = (vp * vp - u * u).abs() / (2.0 * a);
            let d3 = vp * vp / (2.0 * a);
            let d2 = (dist - d1 - d3).max(0.0);
            let a1 = if vp >= u { s * a } else { -s * a };
            p.push(x, v, a1, (vp - u).abs() / a);
            let x = x + s * d1;
            p.push(x, s * vp, 0.0, d2 / vp);
            p.push(x + s * d2, s * vp, -s * a, vp / a);
        }
        Ok(p)
    }

    /// A controlled stop from `x0` (m) moving at `v0` (m/s) with deceleration `a` (m/s²):
    /// at rest after `|v0|/a`, `v0²/(2a)` further on.
    pub fn stop(x0: f64, v0: f64, a: f64) -> Result<Trapezoid, ProfileError> {
        if !(a.is_finite() && a > 0.0) {
            return Err(ProfileError::BadLimit);
        }
        if !(x0.is_finite() && v0.is_finite()) {
            return Err(ProfileError::NotFinite);
        }
        let target = x0 + v0.signum() * v0 * v0 / (2.0 * a);
        let mut p = Trapezoid {
            segments: [Segment {
                t0: 0.0,
                dt: 0.0,
                x0,
                v0,
                a: 0.0,
            }; 4],
            count: 0,
            target,
            duration: 0.0,
        };
        if v0 != 0.0 {
            p.push(x0, v0, -v0.signum() * a, v0.abs() / a);
        }
        Ok(p)
    }

    /// A profile that stays at rest at `x` (m).
    pub fn rest(x: f64) -> Trapezoid {
        Trapezoid {
            segments: [Segment {
                t0: 0.0,
                dt: 0.0,
                x0: x,
                v0: 0.0,
                a: 0.0,
            }; 4],
            count: 0,
            target: x,
            duration: 0.0,
        }
    }

    fn push(&mut self, x0: f64, v0: f64, a: f64, dt: f64) {
        if dt > 0.0 && self.count < self.segments.len() {
            self.segments[self.count] = Segment {
                t0: self.duration,
                dt,
                x0,
                v0,
                a,
            };
            self.count += 1;
            self.duration += dt;
        }
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Final position (m).
    pub fn target(&self) -> f64 {
        self.target
    }

    /// Position (m) and velocity (m/s) at time `t` (s) after the start; before 0 the
    /// start, after the end exactly the target at rest.
    pub fn sample(&self, t: f64) -> (f64, f64) {
        if t >= self.duration || t.is_nan() {
            return (self.target, 0.0);
        }
        let t = t.max(0.0);
        self.segments[..self.count]
            .iter()
            .find(|s| t < s.t0 + s.dt)
            .map_or((self.target, 0.0), |s| s.at(t - s.t0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn long_move_is_a_trapezoid_with_the_closed_form_duration() {
        // 1 m at 0.1 m/s, 0.5 m/s²: ramps of 0.2 s / 0.01 m each, cruise 0.98 m / 9.8 s.
        let p = Trapezoid::plan(0.0, 0.0, 1.0, 0.1, 0.5).unwrap();
        assert!((p.duration() - 10.2).abs() < 1e-12);
        let (x, v) = p.sample(0.2);
        assert!((x - 0.01).abs() < 1e-12 && (v - 0.1).abs() < 1e-12);
        let (x, v) = p.sample(5.1);
        assert!((x - 0.5).abs() < 1e-12 && (v - 0.1).abs() < 1e-12);
        assert_eq!(p.sample(11.0), (1.0, 0.0));
    }

    #[test]
    fn short_move_is_a_triangle() {
        // 0.01 m at 0.5 m/s²: peak √(a·D) = √0.005, duration 2·√(D/a).
        let p = Trapezoid::plan(0.2, 0.0, 0.19, 1.0, 0.5).unwrap();
        assert!((p.duration() - 2.0 * (0.01f64 / 0.5).sqrt()).abs() < 1e-12);
        let (x, v) = p.sample(p.duration() / 2.0);
        assert!((x - 0.195).abs() < 1e-12);
        assert!((v + 0.005f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn target_behind_the_stopping_point_stops_first_then_returns() {
        // Moving +0.1 m/s with 0.5 m/s²: stops 0.01 m on, then returns to 0.
        let p = Trapezoid::plan(0.0, 0.1, 0.0, 0.1, 0.5).unwrap();
        let (x, v) = p.sample(0.2);
        assert!((x - 0.01).abs() < 1e-12 && v.abs() < 1e-12);
        assert_eq!(p.sample(p.duration()), (0.0, 0.0));
    }

    #[test]
    fn stop_takes_v_over_a() {
        let p = Trapezoid::stop(1.0, -0.2, 0.4).unwrap();
        assert!((p.duration() - 0.5).abs() < 1e-15);
        assert_eq!(p.target(), 1.0 - 0.05);
        assert_eq!(Trapezoid::stop(1.0, 0.0, 0.4).unwrap().duration(), 0.0);
    }

    #[test]
    fn rejects_non_finite_input() {
        assert_eq!(
            Trapezoid::plan(f64::NAN, 0.0, 1.0, 1.0, 1.0),
            Err(ProfileError::NotFinite)
        );
        assert_eq!(
            Trapezoid::plan(0.0, 0.0, 1.0, 0.0, 1.0),
            Err(ProfileError::BadLimit)
        );
        assert_eq!(
            Trapezoid::plan(0.0, 0.0, 1.0, 1.0, f64::INFINITY),
            Err(ProfileError::BadLimit)
        );
        assert_eq!(Trapezoid::stop(0.0, 1.0, -1.0), Err(ProfileError::BadLimit));
    }

    proptest! {
        /// Any plan respects its limits, is continuous, and ends at rest on the target.
        #[test]
        fn plans_respect_limits_and_arrive(
            x0 in -2.0f64..2.0, v0 in -0.3f64..0.3, x1 in -2.0f64..2.0,
            vmax in 0.01f64..0.5, a in 0.05f64..2.0,
        ) {
            let p = Trapezoid::plan(x0, v0, x1, vmax, a).unwrap();
            let n = 2000;
            let dt = p.duration() / f64::from(n);
            let (mut px, mut pv) = p.sample(0.0);
            prop_assert!((px - x0).abs() < 1e-9 && (pv - v0).abs() < 1e-9);
            for i in 1..=n {
                let (x, v) = p.sample(f64::from(i) * dt);
                prop_assert!(v.abs() <= vmax.max(v0.abs()) + 1e-9);
                prop_assert!((v - pv).abs() <= a * dt + 1e-9);
                prop_assert!((x - px).abs() <= vmax.max(v0.abs()) * dt + 1e-9);
                px = x;
                pv = v;
            }
            prop_assert!((px - x1).abs() < 1e-9 && pv.abs() < 1e-9);
            prop_assert_eq!(p.sample(p.duration()), (x1, 0.0));
        }
    }
}
