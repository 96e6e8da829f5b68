//! The register map: the single source of truth for addresses, types, units, scaling,
//! access, ranges and defaults. The firmware serves exactly this table; the host reads and
//! writes through it, never through raw addresses.
//!
//! Conventions:
//! - One address space: FC 03 and FC 04 read every register alike (as many drives do);
//!   FC 06 and FC 16 write the read-write ones.
//! - `i32` values occupy two registers, **high word first**; they must be read and written
//!   whole (a request that splits a pair gets exception 02), and FC 06 cannot write them.
//! - A request touching an address not in the table gets exception 02.
//! - Scaling is fixed-point in the unit shown: a raw count times [`Unit::si_per_count`]
//!   is the SI value (m, m/s, m/s², N, s).
//!
#![doc = include_str!("register_table.md")]

use core::fmt;

/// Width of a register value on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// One register, unsigned 16 bit.
    U16,
    /// Two registers, signed 32 bit, high word at the lower address.
    I32,
}

impl Kind {
    /// Number of 16-bit registers the value occupies.
    pub const fn words(self) -> u16 {
        match self {
            Kind::U16 => 1,
            Kind::I32 => 2,
        }
    }
}

/// Unit of one raw register count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A count, code, enum value or bit set.
    None,
    /// Micrometre (1e-6 m).
    Micrometre,
    /// Micrometre per second (1e-6 m/s).
    MicrometrePerSecond,
    /// Micrometre per second squared (1e-6 m/s²).
    MicrometrePerSecond2,
    /// Millinewton (1e-3 N).
    Millinewton,
    /// Millisecond (1e-3 s).
    Millisecond,
    /// Second.
    Second,
}

impl Unit {
    /// SI value of one raw count (m, m/s, m/s², N or s; 1 for [`Unit::None`]).
    pub const fn si_per_count(self) -> f64 {
        match self {
            Unit::None | Unit::Second => 1.0,
            Unit::Micrometre | Unit::MicrometrePerSecond | Unit::MicrometrePerSecond2 => 1e-6,
            Unit::Millinewton | Unit::Millisecond => 1e-3,
        }
    }

    /// Symbol as printed in the register table.
    pub const fn symbol(self) -> &'static str {
        match self {
            Unit::None => "—",
            Unit::Micrometre => "µm",
            Unit::MicrometrePerSecond => "µm/s",
            Unit::MicrometrePerSecond2 => "µm/s²",
            Unit::Millinewton => "mN",
            Unit::Millisecond => "ms",
            Unit::Second => "s",
        }
    }
}

/// Who may write a register.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Measured or internal state; writes get exception 02.
    ReadOnly,
    /// Set by the host (FC 06 for `u16`, FC 16 for all).
    ReadWrite,
}

/// One entry of the register map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Register {
    /// Address of the (first, high) register, zero-based as on the wire.
    pub addr: u16,
    /// Upper-case name used in code, docs and logs.
    pub name: &'static str,
    /// Wire width.
    pub kind: Kind,
    /// Unit of one raw count.
    pub unit: Unit,
    /// Read-only or read-write.
    pub access: Access,
    /// Smallest raw value a write may carry (the firmware answers exception 03 below it).
    pub min: i32,
    /// Largest raw value a write may carry (exception 03 above it).
    pub max: i32,
    /// Raw value after boot.
    pub default: i32,
    /// Meaning, including what it means for safety.
    pub doc: &'static str,
}

impl Register {
    /// SI value (m, m/s, m/s², N, s) of a raw register value.
    pub fn to_si(&self, raw: i32) -> f64 {
        f64::from(raw) * self.unit.si_per_count()
    }

    /// Raw register value for an SI value, rounded to the nearest count; `None` when the
    /// value is not finite or falls outside `min..=max`.
    pub fn from_si(&self, si: f64) -> Option<i32> {
        let raw = libm::round(si / self.unit.si_per_count());
        if !raw.is_finite() || raw < f64::from(self.min) || raw > f64::from(self.max) {
            return None;
        }
        // In range of i32 by the check above.
        Some(raw as i32)
    }

    /// Whether a raw value is within `min..=max`.
    pub fn accepts(&self, raw: i32) -> bool {
        (self.min..=self.max).contains(&raw)
    }

    /// The last address the register occupies.
    pub const fn last_addr(&self) -> u16 {
        self.addr + self.kind.words() - 1
    }
}

/// Split an `i32` into its two registers, high word first.
pub const fn i32_to_words(v: i32) -> [u16; 2] {
    let u = v as u32;
    [(u >> 16) as u16, u as u16]
}

/// Join two registers, high word first, into an `i32`.
pub const fn words_to_i32(words: [u16; 2]) -> i32 {
    (((words[0] as u32) << 16) | words[1] as u32) as i32
}

mod map;
pub use map::*;

/// Which word of a register an address names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Word {
    /// The only word of a `u16` register.
    Single,
    /// The high (first) word of an `i32` register.
    High,
    /// The low (second) word of an `i32` register.
    Low,
}

/// The register occupying `addr` and which of its words `addr` is.
pub fn lookup(addr: u16) -> Option<(&'static Register, Word)> {
    REGISTERS.iter().find_map(|r| {
        if addr == r.addr {
            Some((
                r,
                if r.kind == Kind::I32 {
                    Word::High
                } else {
                    Word::Single
                },
            ))
        } else if r.kind == Kind::I32 && addr == r.addr + 1 {
            Some((r, Word::Low))
        } else {
            None
        }
    })
}

/// The register with this name, if any.
pub fn by_name(name: &str) -> Option<&'static Register> {
    REGISTERS.iter().find(|r| r.name == name)
}

/// Why a register range cannot be served.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeError {
    /// An address in the range is not in the map.
    Unmapped(u16),
    /// The range starts or ends in the middle of an `i32` pair.
    SplitsPair(u16),
}

/// Check that `start..start+count` covers whole registers only, all of them mapped.
pub fn check_range(start: u16, count: u16) -> Result<(), RangeError> {
    let end = u32::from(start) + u32::from(count);
    if end > 0x1_0000 {
        return Err(RangeError::Unmapped(u16::MAX));
    }
    let mut addr = u32::from(start);
    while addr < end {
        let a = addr as u16;
        match lookup(a) {
            None => return Err(RangeError::Unmapped(a)),
            Some((_, Word::Low)) => return Err(RangeError::SplitsPair(a)),
            Some((r, _)) => {
                if u32::from(r.last_addr()) >= end {
                    return Err(RangeError::SplitsPair(r.last_addr()));
                }
                addr += u32::from(r.kind.words());
            }
        }
    }
    Ok(())
}

/// Write the register map as a Markdown table (the one in docs/protocol.md and the crate docs).
pub fn write_markdown_table<W: fmt::Write>(w: &mut W) -> fmt::Result {
    writeln!(
        w,
        "| address | name | type | unit | access | range | default | meaning |"
    )?;
    writeln!(w, "|---|---|---|---|---|---|---|---|")?;
    for r in REGISTERS {
        let addr_end = if r.kind == Kind::I32 {
            (r.addr + 1) as i64
        } else {
            -1
        };
        if addr_end >= 0 {
            write!(w, "| 0x{:04X}–0x{:04X} ", r.addr, addr_end)?;
        } else {
            write!(w, "| 0x{:04X} ", r.addr)?;
        }
        let kind = match r.kind {
            Kind::U16 => "u16",
            Kind::I32 => "i32",
        };
        write!(w, "| `{}` | {} | {} ", r.name, kind, r.unit.symbol())?;
        match r.access {
            Access::ReadOnly => write!(w, "| RO | — | — ")?,
            Access::ReadWrite => write!(w, "| RW | {}..={} | {} ", r.min, r.max, r.default)?,
        }
        writeln!(w, "| {} |", r.doc)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_sorted_without_overlaps_and_names_are_unique() {
        for pair in REGISTERS.windows(2) {
            assert!(
                pair[0].last_addr() < pair[1].addr,
                "{} overlaps {}",
                pair[0].name,
                pair[1].name
            );
        }
        for (i, a) in REGISTERS.iter().enumerate() {
            for b in &REGISTERS[i + 1..] {
                assert_ne!(a.name, b.name);
            }
            assert!(
                a.accepts(a.default) || a.access == Access::ReadOnly,
                "{} default",
                a.name
            );
            assert_eq!(by_name(a.name), Some(a));
        }
    }

    #[test]
    fn i32_words_are_high_first() {
        assert_eq!(i32_to_words(0x1234_5678), [0x1234, 0x5678]);
        assert_eq!(i32_to_words(-2), [0xFFFF, 0xFFFE]);
        for v in [0, 1, -1, i32::MIN, i32::MAX, 123_456_789, -987_654] {
            assert_eq!(words_to_i32(i32_to_words(v)), v);
        }
    }

    #[test]
    fn lookup_names_words_of_pairs() {
        assert_eq!(
            lookup(TARGET_LENGTH.addr),
            Some((&TARGET_LENGTH, Word::High))
        );
        assert_eq!(
            lookup(TARGET_LENGTH.addr + 1),
            Some((&TARGET_LENGTH, Word::Low))
        );
        assert_eq!(lookup(STATE.addr), Some((&STATE, Word::Single)));
        assert_eq!(lookup(0x0019), None);
        assert_eq!(lookup(0xFFFF), None);
    }

    #[test]
    fn ranges_must_cover_whole_mapped_registers() {
        assert_eq!(check_range(0, 0x19), Ok(()));
        assert_eq!(check_range(UPTIME.addr, 2), Ok(()));
        assert_eq!(
            check_range(UPTIME.addr, 1),
            Err(RangeError::SplitsPair(UPTIME.addr + 1))
        );
        assert_eq!(
            check_range(UPTIME.addr + 1, 1),
            Err(RangeError::SplitsPair(UPTIME.addr + 1))
        );
        assert_eq!(check_range(0x0018, 2), Err(RangeError::Unmapped(0x0019)));
        assert_eq!(check_range(0xFFFF, 2), Err(RangeError::Unmapped(u16::MAX)));
        assert_eq!(check_range(PLAN_ID.addr, 0x1C), Ok(()));
    }

    #[test]
    fn scaling_round_trips_through_si() {
        assert_eq!(TARGET_LENGTH.to_si(1_500_000), 1.5);
        assert_eq!(TARGET_LENGTH.from_si(1.5), Some(1_500_000));
        assert_eq!(TENSION_LIMIT.from_si(200.0), Some(200_000));
        assert_eq!(WATCHDOG_TIMEOUT.from_si(0.25), Some(250));
        assert_eq!(WATCHDOG_TIMEOUT.from_si(0.01), None);
        assert_eq!(TARGET_LENGTH.from_si(f64::NAN), None);
        assert_eq!(TARGET_LENGTH.from_si(-1e-3), None);
        assert_eq!(TARGET_LENGTH.from_si(1e9), None);
    }
}
