//! Fault injection: what goes wrong, where and when.
//!
//! A time is `T` (seconds since the simulator started), `move+T` (seconds after the
//! device — for the e-stop: any device — first entered Moving), so that "mid-move"
//! stays mid-move however long homing took, or `pour+T` (seconds after the pour
//! started), so that "mid-pour" stays mid-pour however long the apply took.

use std::str::FromStr;

/// When a fault strikes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum When {
    /// Seconds since start.
    Since(f64),
    /// Seconds after the first Moving.
    AfterMove(f64),
    /// Seconds after the pour started.
    AfterPour(f64),
}

impl FromStr for When {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (make, num): (fn(f64) -> When, &str) = if let Some(rest) = s.strip_prefix("move+") {
            (When::AfterMove, rest)
        } else if let Some(rest) = s.strip_prefix("pour+") {
            (When::AfterPour, rest)
        } else {
            (When::Since, s)
        };
        let t: f64 = num
            .parse()
            .map_err(|_| format!("{s:?} is not a time (seconds, move+seconds or pour+seconds)"))?;
        if !(t.is_finite() && t >= 0.0) {
            return Err(format!("{s:?}: a time must be finite and not negative"));
        }
        Ok(make(t))
    }
}

impl When {
    /// The simulation time (µs) it names, once known: `move_us` is when the reference
    /// device first entered Moving, `pour_us` when the pour started.
    pub fn resolve(self, move_us: Option<u64>, pour_us: Option<u64>) -> Option<u64> {
        match self {
            When::Since(t) => Some((t * 1e6) as u64),
            When::AfterMove(t) => move_us.map(|m| m + (t * 1e6) as u64),
            When::AfterPour(t) => pour_us.map(|p| p + (t * 1e6) as u64),
        }
    }
}

/// A fault on one unit: `UNIT@WHEN`, for the tension spike
/// `UNIT@WHEN[:NEWTONS[:SECONDS]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitFault {
    /// Modbus unit id.
    pub unit: u8,
    /// When.
    pub when: When,
    /// Magnitude (spike newtons, negative: a drop), if given.
    pub value: Option<f64>,
    /// How long it lasts, µs (spikes; default [`SPIKE_US`]).
    pub duration_us: u64,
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
        let mut parts = rest.split(':');
        let when = parts.next().unwrap_or_default().parse()?;
        let mut number = || -> Result<Option<f64>, String> {
            parts
                .next()
                .map(|v| {
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("{s:?}: {v:?} is not a number"))
                })
                .transpose()
        };
        let value = number()?;
        let duration_us = match number()? {
            Some(d) if d > 0.0 => (d * 1e6) as u64,
            Some(d) => return Err(format!("{s:?}: a duration of {d} s is not positive")),
            None => SPIKE_US,
        };
        if parts.next().is_some() {
            return Err(format!("{s:?}: expected UNIT@TIME[:NEWTONS[:SECONDS]]"));
        }
        Ok(Self {
            unit,
            when,
            value,
            duration_us,
        })
    }
}

/// A fault on one unit with nothing but a time: `UNIT@WHEN`.
pub fn unit_at(s: &str) -> Result<UnitFault, String> {
    let f: UnitFault = s.parse()?;
    if s.contains(':') {
        return Err(format!("{s:?}: expected UNIT@TIME"));
    }
    Ok(f)
}

/// A pause of the pour: `WHEN[:SECONDS]` (without SECONDS it never resumes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PourStall {
    /// When the fill stops rising.
    pub when: When,
    /// How long it stays, µs (`None`: for ever).
    pub duration_us: Option<u64>,
}

impl FromStr for PourStall {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (when, duration) = match s.split_once(':') {
            Some((w, d)) => (w, Some(d)),
            None => (s, None),
        };
        let duration_us = duration
            .map(|d| match d.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok((v * 1e6) as u64),
                _ => Err(format!(
                    "{s:?}: {d:?} is not a positive duration in seconds"
                )),
            })
            .transpose()?;
        Ok(Self {
            when: when.parse()?,
            duration_us,
        })
    }
}

impl PourStall {
    /// How long the pour has stood still by `t` (µs), once `start` (µs, when it
    /// stopped) is known.
    pub fn stood_us(&self, start: Option<u64>, t: u64) -> u64 {
        let Some(start) = start else {
            return 0;
        };
        let end = self
            .duration_us
            .map_or(u64::MAX, |d| start.saturating_add(d));
        t.min(end).saturating_sub(start)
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
    /// The reply to the first write of this value to the COMMAND register is
    /// lost: the command takes effect and the host never hears so.
    pub drop_command_reply: Option<u16>,
    /// Power cycles.
    pub reboots: Vec<UnitFault>,
    /// Stalled motors (from then on).
    pub stalls: Vec<UnitFault>,
    /// Tension spikes.
    pub spikes: Vec<UnitFault>,
    /// Cut cords (from then on).
    pub cuts: Vec<UnitFault>,
    /// A pause of the pour.
    pub pour_stall: Option<PourStall>,
    /// E-stop (all devices, from then on).
    pub estop: Option<When>,
}

/// How long a tension spike lasts unless its spec says, µs.
pub const SPIKE_US: u64 = 200_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse() {
        assert_eq!("2.5".parse::<When>(), Ok(When::Since(2.5)));
        assert_eq!("move+0.3".parse::<When>(), Ok(When::AfterMove(0.3)));
        assert_eq!("pour+0.5".parse::<When>(), Ok(When::AfterPour(0.5)));
        assert!("-1".parse::<When>().is_err());
        assert!("soon".parse::<When>().is_err());
        let f: UnitFault = "3@move+0.5:250".parse().unwrap();
        assert_eq!(
            f,
            UnitFault {
                unit: 3,
                when: When::AfterMove(0.5),
                value: Some(250.0),
                duration_us: SPIKE_US,
            }
        );
        let f: UnitFault = "2@pour+0.4:-10:0.5".parse().unwrap();
        assert_eq!(
            (f.when, f.value, f.duration_us),
            (When::AfterPour(0.4), Some(-10.0), 500_000)
        );
        assert!("2@1:5:0".parse::<UnitFault>().is_err());
        assert!("2@1:5:1:1".parse::<UnitFault>().is_err());
        assert!("2@1:x".parse::<UnitFault>().is_err());
        assert!("x@1".parse::<UnitFault>().is_err());
        assert!("1".parse::<UnitFault>().is_err());
        assert_eq!(probability("0.01"), Ok(0.01));
        assert!(probability("1.5").is_err());
        assert_eq!(When::AfterMove(1.0).resolve(None, Some(9)), None);
        assert_eq!(When::AfterMove(1.0).resolve(Some(5), None), Some(1_000_005));
        assert_eq!(When::AfterPour(1.0).resolve(Some(5), None), None);
        assert_eq!(When::AfterPour(1.0).resolve(None, Some(7)), Some(1_000_007));
        assert_eq!(unit_at("2@pour+3").unwrap().when, When::AfterPour(3.0));
        assert!(unit_at("2@pour+3:5").is_err());
        let p: PourStall = "pour+5:2.5".parse().unwrap();
        assert_eq!(
            p,
            PourStall {
                when: When::AfterPour(5.0),
                duration_us: Some(2_500_000)
            }
        );
        assert_eq!(p.stood_us(None, 9), 0);
        assert_eq!(p.stood_us(Some(10), 1_000_010), 1_000_000);
        assert_eq!(p.stood_us(Some(10), 9_000_000), 2_500_000);
        let forever: PourStall = "pour+5".parse().unwrap();
        assert_eq!(forever.stood_us(Some(10), 9_000_010), 9_000_000);
        assert!("pour+5:0".parse::<PourStall>().is_err());
        assert!("pour+5:x".parse::<PourStall>().is_err());
    }
}
