//! Fault injection: what goes wrong, where and when.
//!
//! A time is `T` (seconds since the simulator started) or `move+T` (seconds after the
//! device — for the e-stop: any device — first entered Moving), so that "mid-move"
//! stays mid-move however long homing took.

use std::str::FromStr;

/// When a fault strikes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum When {
    /// Seconds since start.
    Since(f64),
    /// Seconds after the first Moving.
    AfterMove(f64),
}

impl FromStr for When {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (after_move, num) = match s.strip_prefix("move+") {
            Some(rest) => (true, rest),
            None => (false, s),
        };
        let t: f64 = num
            .parse()
            .map_err(|_| format!("{s:?} is not a time (seconds, or move+seconds)"))?;
        if !(t.is_finite() && t >= 0.0) {
            return Err(format!("{s:?}: a time must be finite and not negative"));
        }
        Ok(if after_move {
            When::AfterMove(t)
        } else {
            When::Since(t)
        })
    }
}

impl When {
    /// The simulation time (µs) it names, once known: `move_us` is when the reference
    /// device first entered Moving.
    pub fn resolve(self, move_us: Option<u64>) -> Option<u64> {
        match self {
            When::Since(t) => Some((t * 1e6) as u64),
            When::AfterMove(t) => move_us.map(|m| m + (t * 1e6) as u64),
        }
    }
}

/// A fault on one unit: `UNIT@WHEN`, for the tension spike `UNIT@WHEN[:NEWTONS]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitFault {
    /// Modbus unit id.
    pub unit: u8,
    /// When.
    pub when: When,
    /// Magnitude (spike newtons), if given.
    pub value: Option<f64>,
}

impl FromStr for UnitFault {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (unit, rest) = s
            .split_once('@')
            .ok_or_else(|| format!("{s:?}: expected UNIT@TIME"))?;
        let unit: u8 = unit
            .parse()
            .map_err(|_| format!("{s:?}: {unit:?} is not a unit id"))?;
        let (when, value) = match rest.split_once(':') {
            Some((w, v)) => {
                let v: f64 = v
                    .parse()
                    .map_err(|_| format!("{s:?}: {v:?} is not a number"))?;
                (w, Some(v))
            }
            None => (rest, None),
        };
        Ok(Self {
            unit,
            when: when.parse()?,
            value,
        })
    }
}

/// Parse a probability in [0, 1].
pub fn probability(s: &str) -> Result<f64, String> {
    let p: f64 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(format!("{p} is not a probability in 0..=1"))
    }
}

/// Everything to inject in one run.
#[derive(Clone, Debug, Default)]
pub struct FaultPlan {
    /// Probability that a byte on the wire has a bit flipped.
    pub corrupt_rate: f64,
    /// Probability that a reply frame is lost.
    pub drop_rate: f64,
    /// Probability that a reply frame is delayed by `delay_us`.
    pub delay_rate: f64,
    /// The delay of a delayed reply, µs.
    pub delay_us: u64,
    /// Power cycles.
    pub reboots: Vec<UnitFault>,
    /// Stalled motors (from then on).
    pub stalls: Vec<UnitFault>,
    /// Tension spikes (for `SPIKE_US`).
    pub spikes: Vec<UnitFault>,
    /// E-stop (all devices, from then on).
    pub estop: Option<When>,
}

/// How long a tension spike lasts, µs.
pub const SPIKE_US: u64 = 200_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse() {
        assert_eq!("2.5".parse::<When>(), Ok(When::Since(2.5)));
        assert_eq!("move+0.3".parse::<When>(), Ok(When::AfterMove(0.3)));
        assert!("-1".parse::<When>().is_err());
        assert!("soon".parse::<When>().is_err());
        let f: UnitFault = "3@move+0.5:250".parse().unwrap();
        assert_eq!(
            f,
            UnitFault {
                unit: 3,
                when: When::AfterMove(0.5),
                value: Some(250.0)
            }
        );
        assert!("x@1".parse::<UnitFault>().is_err());
        assert!("1".parse::<UnitFault>().is_err());
        assert_eq!(probability("0.01"), Ok(0.01));
        assert!(probability("1.5").is_err());
        assert_eq!(When::AfterMove(1.0).resolve(None), None);
        assert_eq!(When::AfterMove(1.0).resolve(Some(5)), Some(1_000_005));
    }
}
