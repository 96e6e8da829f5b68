//! Tracking the fill through the pour: a grid Bayes filter over the fill fraction and
//! the pour rate, fed with every string's tension at every poll.
//!
//! **State.** `x = (f, r)`: the fill fraction `f ∈ [0, 1]` on the grid
//! `f_i = i·h`, `h = 1/FILL_CELLS`, and the fill rate `r` (fraction of the volume per
//! second) on the levels `r_j = m_j·ρ`, where `ρ` is the rate the plan assumes
//! (`fill.pour_rate_m3_s / fill.volume_m3`) and `m = {0} ∪ {2^((j−5)/2) : j = 1…11}`
//! (¼ to 8 times the plan, a factor √2 apart). The belief is the probability of every
//! cell, `p(f_i, r_j)`.
//!
//! **Prior.** At the first poll `p₀(f, r) = π(r)·(w₀·δ(f) + (1 − w₀)·U(0, 1])`: the
//! monitor is usually started before the pour (fill 0, [`START_EMPTY`]) but may come in
//! mid-pour. The rate prior is `π(0) = P_PAUSE` (the pour is paused or not started)
//! and `π(m_j·ρ) ∝ exp(−(log₂ m_j)²/2)` for the others: log-normal about the planned
//! rate, a factor 2 either way being one standard deviation.
//!
//! **Transition** over `Δt` between two polls. The rate is kept with probability
//! `e^(−λΔt)` and redrawn from `π` otherwise (`λ = RATE_CHANGES_PER_POUR·ρ`: rate
//! changes per planned pour duration); then the fill moves at it and never falls:
//!
//! ```text
//! p⁻(f', r') = Σ_f [e^(−λΔt)·p(f, r') + (1 − e^(−λΔt))·π(r')·Σ_r p(f, r)] · [f' = min(1, f + r'·Δt)]
//! ```
//!
//! (`f + r'Δt` off the grid is split linearly between its two neighbouring cells.) A
//! gap between polls longer than the plan takes to pour [`STEP_VOLUME`] is crossed
//! in that many equal steps (at most [`MAX_STEPS`]), so that a rate may change — a
//! pour start — between polls, not only at one.
//! Plaster does not flow out, so no transition lowers `f`; that, with the history of
//! readings each state must have explained, tells the two fills of a non-monotone
//! tension table apart during a pour.
//!
//! **Likelihood.** A poll's readings `T_k` of strings `s_k`, read at `t_k` about the
//! poll's reference time `t̄` (the mean reading time), each seen at its own fill
//! `f_k = clamp(f + r·(t_k − t̄), 0, 1)` against the plan's table `E_k(f)`
//! ([`StringSupport::bridged_tension_n`]), with Student-t noise of `ν = NU` degrees of
//! freedom and scale `σ_k = SIGMA_FLOOR_N + SIGMA_FRACTION·E_k(f_k)` (load-cell noise
//! plus the plan's own error, which grows with the load):
//!
//! ```text
//! ℓ(f, r) = Π_k (1/σ_k)·(1 + z_k²/ν)^(−(ν+1)/2),   z_k = (T_k − E_k(f_k)) / σ_k
//! ```
//!
//! The heavy tails keep one string far off its expectation — the fault the monitor
//! is there to catch — from dragging the fill along.
//!
//! **Update.** `p(f, r) ∝ p⁻(f, r)·ℓ(f, r)`, evaluated in logs and normalized.
//!
//! **Summary.** The fill marginal `p(f) = Σ_r p(f, r)` gives the 5 % and 95 %
//! quantiles (the bounds). The cells it supports — probability at least
//! [`SUPPORT_DENSITY`] times the uniform `1/(FILL_CELLS + 1)` — form intervals, joined
//! across gaps of at most [`MODE_GAP`]; each interval holding at least [`MODE_MASS`]
//! is a mode. More than one mode means the readings cannot tell those fills apart
//! (one string, a non-monotone table, a monitor started after the pour): the belief
//! is **ambiguous**. The estimate is the median of `p(f)` within the most probable
//! mode, and the fill at another instant `t` the median of `clamp(f + r·(t − t̄))`
//! over that mode's states ([`FillTracker::fill_at`]); the rate is the posterior mean
//! of `r`, and the probabilities of a rate below [`SLOW_FACTOR`]`·ρ` and above
//! [`FAST_FACTOR`]`·ρ` feed the "stalled" and "ahead" alarms.

use serde::Serialize;

use crate::plan::StringSupport;

/// Fill cells: the grid step is `1 / FILL_CELLS` of the volume.
pub const FILL_CELLS: usize = 400;
/// Prior probability that the fill is 0 at the first poll.
pub const START_EMPTY: f64 = 0.5;
/// Prior probability of a paused pour (rate 0) among the rates.
pub const P_PAUSE: f64 = 0.2;
/// Expected rate changes per planned pour duration (`λ / ρ`).
pub const RATE_CHANGES_PER_POUR: f64 = 2.0;
/// The longest transition step, as the fraction of the volume the plan pours in it.
pub const STEP_VOLUME: f64 = 0.02;
/// The most steps one transition is split into.
pub const MAX_STEPS: usize = 200;
/// Degrees of freedom of the Student-t reading noise.
pub const NU: f64 = 4.0;
/// Noise scale of a reading at no load, N.
pub const SIGMA_FLOOR_N: f64 = 0.1;
/// Noise scale per newton of expected tension (the plan's relative error).
pub const SIGMA_FRACTION: f64 = 0.05;
/// A fill cell supports a mode when its probability is at least this fraction of the
/// uniform one, `1 / (FILL_CELLS + 1)`.
pub const SUPPORT_DENSITY: f64 = 0.1;
/// Intervals of the highest-density set closer than this (fill fraction) are one mode.
pub const MODE_GAP: f64 = 0.05;
/// The least probability of a mode.
pub const MODE_MASS: f64 = 0.05;
/// A rate below this fraction of the planned one counts as slow (stalled).
pub const SLOW_FACTOR: f64 = 0.5;
/// A rate above this multiple of the planned one counts as fast (ahead of the plan).
pub const FAST_FACTOR: f64 = 1.25;

/// Rate multiples `m_j` of the planned rate (the module's rate levels).
fn rate_multiples() -> [f64; 12] {
    let mut m = [0.0; 12];
    for (j, v) in m.iter_mut().enumerate().skip(1) {
        *v = 2f64.powf((j as f64 - 5.0) / 2.0);
    }
    m
}

/// The rate prior `π(m_j)` (the module's), summing to 1.
fn rate_prior(m: &[f64; 12]) -> [f64; 12] {
    let mut p = m.map(|m| {
        if m > 0.0 {
            (-0.5 * m.log2().powi(2)).exp()
        } else {
            0.0
        }
    });
    let moving: f64 = p.iter().sum();
    for v in &mut p {
        *v *= (1.0 - P_PAUSE) / moving;
    }
    p[0] = P_PAUSE;
    p
}

/// One string's tension read at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// The string read.
    pub string: &'a StringSupport,
    /// Measured tension, N.
    pub tension_n: f64,
    /// When it was read, s.
    pub at_s: f64,
}

/// One interval of fills the readings support.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FillMode {
    /// Median fill fraction within the interval.
    pub fill: f64,
    /// Lowest fill fraction of the interval.
    pub low: f64,
    /// Highest fill fraction of the interval.
    pub high: f64,
    /// Its probability, 0..=1.
    pub probability: f64,
}

/// What the tracker believes after a poll.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FillBelief {
    /// The poll's reference time, s.
    pub at_s: f64,
    /// Estimated fill fraction at `at_s` (median of the most probable mode), 0..=1.
    pub fill: f64,
    /// 5 % quantile of the fill fraction.
    pub low: f64,
    /// 95 % quantile of the fill fraction.
    pub high: f64,
    /// Posterior mean fill rate, fraction per s.
    pub rate_per_s: f64,
    /// Probability that the fill rises slower than [`SLOW_FACTOR`] times the plan.
    pub p_slow: f64,
    /// Probability that the fill rises faster than [`FAST_FACTOR`] times the plan.
    pub p_fast: f64,
    /// The fills the readings support, most probable first.
    pub modes: Vec<FillMode>,
    /// More than one mode: the readings cannot tell these fills apart.
    pub ambiguous: bool,
}

/// The grid filter (the module's).
#[derive(Clone, Debug)]
pub struct FillTracker {
    /// `p(f_i, r_j)` at `cells[j·(FILL_CELLS + 1) + i]`; empty before the first poll.
    cells: Vec<f64>,
    rates: [f64; 12],
    prior: [f64; 12],
    planned_per_s: f64,
    changes_per_s: f64,
    at_s: f64,
    /// The cells `lo..=hi` of the most probable mode.
    top: (usize, usize),
}

const N_FILL: usize = FILL_CELLS + 1;

impl FillTracker {
    /// A tracker for a pour the plan expects at `planned_rate_per_s` (fraction of the
    /// volume per second, > 0).
    pub fn new(planned_rate_per_s: f64) -> Self {
        let m = rate_multiples();
        Self {
            cells: Vec::new(),
            rates: m.map(|m| m * planned_rate_per_s),
            prior: rate_prior(&m),
            planned_per_s: planned_rate_per_s,
            changes_per_s: RATE_CHANGES_PER_POUR * planned_rate_per_s,
            at_s: 0.0,
            top: (0, FILL_CELLS),
        }
    }

    /// Move the belief to the poll at `at_s` (s) and update it with its readings;
    /// without readings the belief only moves on.
    pub fn update(&mut self, at_s: f64, readings: &[Observation]) -> FillBelief {
        let belief = self.step(at_s, readings);
        let h = 1.0 / FILL_CELLS as f64;
        let best = belief.modes[0];
        self.top = (
            (best.low / h).round() as usize,
            (best.high / h).round() as usize,
        );
        belief
    }

    /// The tracked fill fraction at time `t_s` (s) near the last poll: the median of
    /// `clamp(f + r·(t_s − t̄), 0, 1)` over the states of the most probable mode.
    pub fn fill_at(&self, t_s: f64) -> f64 {
        let h = 1.0 / FILL_CELLS as f64;
        let (lo, hi) = self.top;
        let mut moved = vec![0.0; N_FILL];
        for (j, row) in self.cells.chunks(N_FILL).enumerate() {
            for (i, p) in row.iter().enumerate().take(hi + 1).skip(lo) {
                let f = (i as f64 * h + self.rates[j] * (t_s - self.at_s)).clamp(0.0, 1.0);
                moved[(f / h).round() as usize] += p;
            }
        }
        quantile(&moved, 0, FILL_CELLS, 0.5) as f64 * h
    }

    fn step(&mut self, at_s: f64, readings: &[Observation]) -> FillBelief {
        if self.cells.is_empty() {
            self.start();
        } else if at_s > self.at_s {
            let dt = at_s - self.at_s;
            let steps = (dt * self.planned_per_s / STEP_VOLUME)
                .ceil()
                .clamp(1.0, MAX_STEPS as f64);
            for _ in 0..steps as usize {
                self.predict(dt / steps);
            }
        }
        self.at_s = self.at_s.max(at_s);
        if !readings.is_empty() {
            self.measure(readings);
        }
        self.belief()
    }

    fn start(&mut self) {
        self.cells = vec![0.0; N_FILL * self.rates.len()];
        let spread = (1.0 - START_EMPTY) / FILL_CELLS as f64;
        for (j, row) in self.cells.chunks_mut(N_FILL).enumerate() {
            row[0] = self.prior[j] * START_EMPTY;
            for v in &mut row[1..] {
                *v = self.prior[j] * spread;
            }
        }
    }

    fn predict(&mut self, dt: f64) {
        let keep = (-self.changes_per_s * dt).exp();
        let marginal = self.marginal();
        let h = 1.0 / FILL_CELLS as f64;
        let mut next = vec![0.0; self.cells.len()];
        for (j, (row, out)) in self
            .cells
            .chunks(N_FILL)
            .zip(next.chunks_mut(N_FILL))
            .enumerate()
        {
            let shift = self.rates[j] * dt / h;
            for (i, (&p, &pf)) in row.iter().zip(&marginal).enumerate() {
                let mass = keep * p + (1.0 - keep) * self.prior[j] * pf;
                let x = i as f64 + shift;
                let k = x.floor() as usize;
                if k >= FILL_CELLS {
                    out[FILL_CELLS] += mass;
                } else {
                    let w = x - k as f64;
                    out[k] += (1.0 - w) * mass;
                    out[k + 1] += w * mass;
                }
            }
        }
        self.cells = next;
    }

    fn measure(&mut self, readings: &[Observation]) {
        let h = 1.0 / FILL_CELLS as f64;
        let mut log = vec![f64::NEG_INFINITY; self.cells.len()];
        for (j, (row, out)) in self
            .cells
            .chunks(N_FILL)
            .zip(log.chunks_mut(N_FILL))
            .enumerate()
        {
            for (i, (&p, l)) in row.iter().zip(out.iter_mut()).enumerate() {
                if p > 0.0 {
                    let f = i as f64 * h;
                    *l = p.ln()
                        + readings
                            .iter()
                            .map(|o| log_likelihood(o, f + self.rates[j] * (o.at_s - self.at_s)))
                            .sum::<f64>();
                }
            }
        }
        let max = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !max.is_finite() {
            return;
        }
        for (p, l) in self.cells.iter_mut().zip(&log) {
            *p = (l - max).exp();
        }
        let total: f64 = self.cells.iter().sum();
        for p in &mut self.cells {
            *p /= total;
        }
    }

    /// `p(f_i)`.
    fn marginal(&self) -> Vec<f64> {
        let mut m = vec![0.0; N_FILL];
        for row in self.cells.chunks(N_FILL) {
            for (s, p) in m.iter_mut().zip(row) {
                *s += p;
            }
        }
        m
    }

    fn belief(&self) -> FillBelief {
        let h = 1.0 / FILL_CELLS as f64;
        let marginal = self.marginal();
        let total: f64 = marginal.iter().sum();
        let p: Vec<f64> = marginal.iter().map(|m| m / total).collect();
        let modes = modes(&p);
        let mut rate = 0.0;
        let (mut slow, mut fast) = (0.0, 0.0);
        let planned = self.planned_per_s;
        for (j, row) in self.cells.chunks(N_FILL).enumerate() {
            let mass = row.iter().sum::<f64>() / total;
            rate += mass * self.rates[j];
            if self.rates[j] < SLOW_FACTOR * planned {
                slow += mass;
            }
            if self.rates[j] > FAST_FACTOR * planned {
                fast += mass;
            }
        }
        FillBelief {
            at_s: self.at_s,
            fill: modes[0].fill,
            low: quantile(&p, 0, N_FILL - 1, 0.05) as f64 * h,
            high: quantile(&p, 0, N_FILL - 1, 0.95) as f64 * h,
            rate_per_s: rate,
            p_slow: slow,
            p_fast: fast,
            ambiguous: modes.len() > 1,
            modes,
        }
    }
}

/// `ln ℓ` of one reading at fill `f` (the module's likelihood).
fn log_likelihood(o: &Observation, f: f64) -> f64 {
    let e = o.string.bridged_tension_n(f.clamp(0.0, 1.0));
    let sigma = SIGMA_FLOOR_N + SIGMA_FRACTION * e;
    let z = (o.tension_n - e) / sigma;
    -0.5 * (NU + 1.0) * (z * z / NU).ln_1p() - sigma.ln()
}

/// The first cell in `lo..=hi` at which the cumulative probability (within that span)
/// reaches `q` of the span's mass.
fn quantile(p: &[f64], lo: usize, hi: usize, q: f64) -> usize {
    let mass: f64 = p[lo..=hi].iter().sum();
    let mut acc = 0.0;
    for (i, v) in p.iter().enumerate().take(hi + 1).skip(lo) {
        acc += v;
        if acc >= q * mass {
            return i;
        }
    }
    hi
}

/// The modes of the normalized fill marginal `p` (the module's summary), most
/// probable first; never empty.
fn modes(p: &[f64]) -> Vec<FillMode> {
    let h = 1.0 / FILL_CELLS as f64;
    let floor = SUPPORT_DENSITY / p.len() as f64;
    let gap = (MODE_GAP / h).round() as usize;
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for i in (0..p.len()).filter(|&i| p[i] >= floor) {
        match spans.last_mut() {
            Some((_, hi)) if i - *hi <= gap => *hi = i,
            _ => spans.push((i, i)),
        }
    }
    let mut modes: Vec<FillMode> = spans
        .into_iter()
        .map(|(lo, hi)| FillMode {
            fill: quantile(p, lo, hi, 0.5) as f64 * h,
            low: lo as f64 * h,
            high: hi as f64 * h,
            probability: p[lo..=hi].iter().sum(),
        })
        .collect();
    modes.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    let best = modes[0];
    modes.retain(|m| m.probability >= MODE_MASS);
    if modes.is_empty() {
        modes.push(best);
    }
    modes
}

#[cfg(test)]
mod tests;
