//! The sampling loop over hanging orientations (paper §6.3).
//!
//! 1. Start at d_s = argmax Φ̂ (the prior).
//! 2. Run a local search from d_s (the gradient-based optimization of Eq. 9 in the full
//!    design; any [`LocalSearch`]).
//! 3. Fit a 2-D normal distribution to the orientations D_p it visited. Orientations
//!    live on the sphere, so the fit is done in the tangent plane at their mean
//!    direction m (logarithmic map: a tangent vector whose length is the angle from
//!    m), which has no pole or azimuth wrap-around, unlike raw spherical angles.
//!    Its covariance is Σ = cov(D_p) + σ_min² I: σ_min (default: two lattice spacings)
//!    keeps a single visited orientation or a straight path from giving a singular Σ.
//! 4. Damp the prior: Φ̂(d) ← (1 − pdf(d)) Φ̂(d) with pdf(d) = exp(−½ vᵀ Σ⁻¹ v),
//!    v = log_m(d): the normal density scaled to peak 1, because a density's own value
//!    depends on the angle unit and 1 − pdf must stay in [0, 1].
//! 5. Repeat while max Φ̂ ≥ τ (default 0.3).
//! 6. Rank all runs by their objective, best (smallest) first.
//!
//! Parallelism: runs are launched in batches of `batch` starts (default: the rayon
//! thread count) run concurrently. Within a batch, each next start is the argmax after
//! a provisional isotropic damping (σ = the map's peak radius) around the starts
//! already chosen; after the batch, the prior is damped with the fitted normals of the
//! runs themselves. With `batch` = 1 this is exactly the paper's sequential loop; the
//! result depends on `batch` but not on scheduling, so it is deterministic for given
//! options and thread count. A sample that has started a run is never started again
//! (the run would repeat), and `max_runs` bounds the loop. The runs of a batch
//! each get a thread of their own and a lane in the batch's [`Race`]
//! ([`super::race`]): with [`SamplingParams::race`] on, a run far behind the best
//! of its batch, or of the earlier batches' acceptable runs, at the race's
//! checkpoint stops there.
//!
//! **Twins.** A search may know that the run from one start is the run from
//! another mapped by a symmetry of the problem ([`LocalSearch::twin`]: a
//! letter H hung from its left or its right side). With
//! [`SamplingParams::skip_twins`] such a start is not run when a distinct one
//! nearly as stable is left ([`SamplingParams::twin_ratio`] of its
//! provisional Φ̂, and at τ): the twin counts as visited, the provisional
//! prior is damped around it like a chosen start's, and once its origin has
//! run the prior is damped with the normal fitted to the origin's path mapped
//! by the symmetry, as if the twin had run itself. The batch's place goes to
//! the distinct start. When only much less stable ones are left, the twin
//! runs after all: the symmetry is the target's, and the panels (cut before
//! the search) need not share it, so a twin is a second try at nearly the
//! same problem — the star's twins end 2 % apart, and its next distinct start
//! (Φ̂ 0.45 against 0.99) 30 % behind. Skipped twins are reported
//! ([`Sampled::twins`]), never ranked.
//!
//! **Rescue runs.** A run's outcome may be unacceptable to its search
//! ([`LocalSearch::acceptable`]: in the design search, a design near a
//! snap-through). While no finished run is acceptable, the loop may go on past
//! `max_runs` by up to `rescue_runs` more, still by the prior and still only
//! while its maximum is at least τ. The letter H at 0.5 m showed why while its
//! twins ran: its two most stable orientations (Φ̂ 1.0 and 0.99) hang it on
//! either side, one leg a fluid-filled cantilever that folds when the pour
//! stops 1 % short, and the next two (Φ̂ 0.99 and 0.98, upright) pass the check
//! and deviate less (2.83 % of the diagonal at most against 4.05 %).

use super::race::{Lane, Race, RaceParams};
use super::sphere::SphericalNormal;
use super::stability_map::StabilityMap;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::collections::VecDeque;
pub use twins::Twin;
use twins::{distinct_alternative, twin_of};

mod twins;

/// One local search from a starting orientation.
pub trait LocalSearch: Sync {
    /// What a run produces besides its objective and path (a design, for example).
    type Outcome: Send;
    /// Runs from the unit vector `start` and reports what it visited; a search
    /// that can stop early asks `lane` at its checkpoint whether it is outpaced
    /// ([`Lane::outpaced`]), and may ignore it.
    fn run(&self, start: &Vector3<f64>, lane: &Lane<'_>) -> LocalRun<Self::Outcome>;

    /// Whether `outcome` is good enough to end the loop at `max_runs`; while no
    /// run's is, [`SamplingParams::rescue_runs`] more may run. Every outcome is,
    /// unless the search says otherwise.
    fn acceptable(&self, _outcome: &Self::Outcome) -> bool {
        true
    }

    /// An orthogonal map Q of directions carrying `a` near `b` (unit vectors,
    /// lattice samples) under which the run from `b` is the run from `a`
    /// mapped by Q, if the search knows one; `None` (the default) treats every
    /// start as distinct.
    fn twin(&self, _a: &Vector3<f64>, _b: &Vector3<f64>) -> Option<Matrix3<f64>> {
        None
    }
}

/// The result of one local search.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalRun<T> {
    /// Orientations visited (unit vectors), the start included.
    pub visited: Vec<Vector3<f64>>,
    /// Final objective, smaller is better.
    pub objective: f64,
    /// The run's product.
    pub outcome: T,
}

/// Parameters of the sampling loop.
#[derive(Clone, Debug, PartialEq)]
pub struct SamplingParams {
    /// Stop when the damped prior's maximum falls below τ. Default 0.3 (the paper's).
    pub tau: f64,
    /// Starts run concurrently per batch. Default: rayon's current thread count.
    pub batch: usize,
    /// Upper bound on the number of runs while one is acceptable
    /// ([`LocalSearch::acceptable`]). Default 16.
    pub max_runs: usize,
    /// Runs allowed past `max_runs` while none is acceptable. Default 0.
    pub rescue_runs: usize,
    /// Floor σ_min of the fitted normal's standard deviation, rad; `None`: two lattice
    /// spacings of the map.
    pub sigma_min: Option<f64>,
    /// The race among a batch's runs ([`super::race`]). Default: off.
    pub race: RaceParams,
    /// Whether a start the search calls a twin of an earlier one
    /// ([`LocalSearch::twin`]) is skipped (module doc). Default: true.
    pub skip_twins: bool,
    /// A twin is skipped only for a distinct start whose provisional Φ̂ is at
    /// least this share of the twin's. Default 0.8.
    pub twin_ratio: f64,
}

impl Default for SamplingParams {
    fn default() -> Self {
        Self {
            tau: 0.3,
            batch: rayon::current_num_threads().max(1),
            max_runs: 16,
            rescue_runs: 0,
            sigma_min: None,
            race: RaceParams::default(),
            skip_twins: true,
            twin_ratio: 0.8,
        }
    }
}

/// A finished run of the loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate<T> {
    /// Order in which the run was started (0 = the map's peak).
    pub order: usize,
    /// Lattice index of the start.
    pub start_index: usize,
    /// Φ̂ of the start in the prior as damped when it was chosen.
    pub prior: f64,
    /// The run.
    pub run: LocalRun<T>,
}

/// What the sampling loop did.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled<T> {
    /// Every run, best first (smallest objective; ties by start order).
    pub runs: Vec<Candidate<T>>,
    /// The starts skipped as twins, in the order they came up.
    pub twins: Vec<Twin>,
}

/// Multiplies `prior[i]` by 1 − `normal`'s weight at direction i.
pub(super) fn damp(normal: &SphericalNormal, map: &StabilityMap, prior: &mut [f64]) {
    prior
        .par_iter_mut()
        .zip(map.samples().par_iter())
        .for_each(|(p, s)| *p *= 1.0 - normal.weight(&s.direction));
}

/// Runs `local` from each of `starts` (lattice index, prior) on a thread of its
/// own, each with its lane of `race`, and returns the runs in order. Threads,
/// not pool tasks: a run waiting at the race's checkpoint holds its thread, and
/// a pool could have queued the run it waits for behind it. A panicking run
/// panics the search, as it would in a pool.
fn run_batch<L: LocalSearch>(
    local: &L,
    map: &StabilityMap,
    starts: &[(usize, f64)],
    race: &Race,
) -> Vec<LocalRun<L::Outcome>> {
    std::thread::scope(|s| {
        let handles: Vec<_> = starts
            .iter()
            .enumerate()
            .map(|(slot, &(i, _))| {
                let direction = map.samples()[i].direction;
                s.spawn(move || {
                    let lane = race.lane(slot);
                    let run = local.run(&direction, &lane);
                    lane.finish(run.objective);
                    run
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

/// The index of the largest value, the lowest on a tie.
pub(super) fn argmax(values: &[f64]) -> usize {
    (0..values.len())
        .max_by(|&a, &b| values[a].total_cmp(&values[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

/// Runs the sampling loop on `map` with `local` and returns every run, best first
/// (smallest objective; ties by start order).
pub fn sample_orientations<L: LocalSearch>(
    map: &StabilityMap,
    local: &L,
    params: &SamplingParams,
) -> Vec<Candidate<L::Outcome>> {
    sample(map, local, params).runs
}

/// The normal the prior is damped with after a run from sample `start` that
/// visited `visited`, each direction mapped by `q`.
fn path_normal(
    map: &StabilityMap,
    start: usize,
    visited: &[Vector3<f64>],
    q: &Matrix3<f64>,
    sigma_min: f64,
) -> SphericalNormal {
    let mut path: Vec<Vector3<f64>> = visited.iter().map(|v| q * v).collect();
    let start = q * map.samples()[start].direction;
    path.push(start);
    SphericalNormal::fit(&path, sigma_min)
        .unwrap_or_else(|| SphericalNormal::isotropic(&start, sigma_min))
}

/// The sampling loop of the module doc: every run, and the twins it skipped.
pub fn sample<L: LocalSearch>(
    map: &StabilityMap,
    local: &L,
    params: &SamplingParams,
) -> Sampled<L::Outcome> {
    let sigma_min = params.sigma_min.unwrap_or(2.0 * map.sphere().spacing());
    let batch = params.batch.max(1);
    let mut prior = map.phi_hat();
    let mut started = vec![false; prior.len()];
    let mut candidates: Vec<Candidate<L::Outcome>> = Vec::new();
    let mut twins: Vec<Twin> = Vec::new();
    // Every start run or chosen so far: (its order, lattice index).
    let mut origins: Vec<(usize, usize)> = Vec::new();
    let mut damped_twins = 0;
    // The smallest race post of an acceptable run so far.
    let mut baseline = f64::INFINITY;
    let limit = |candidates: &[Candidate<L::Outcome>]| {
        if candidates.iter().any(|c| local.acceptable(&c.run.outcome)) {
            params.max_runs
        } else {
            params.max_runs + params.rescue_runs
        }
    };
    while candidates.len() < limit(&candidates) {
        let runs_allowed = limit(&candidates);
        let mut provisional = prior.clone();
        let mut starts = Vec::new();
        while starts.len() < batch && candidates.len() + starts.len() < runs_allowed {
            let i = argmax(&provisional);
            if provisional[i] < params.tau {
                break;
            }
            let d = map.samples()[i].direction;
            let twin = if params.skip_twins {
                twin_of(local, map, &origins, i)
                    .filter(|_| distinct_alternative(local, map, &origins, &provisional, i, params))
            } else {
                None
            };
            match twin {
                Some(t) => twins.push(t),
                None => {
                    origins.push((candidates.len() + starts.len(), i));
                    starts.push((i, prior[i]));
                }
            }
            started[i] = true;
            provisional[i] = 0.0;
            damp(
                &SphericalNormal::isotropic(&d, map.params().peak_radius),
                map,
                &mut provisional,
            );
        }
        if starts.is_empty() {
            break;
        }
        let race = Race::new(starts.len(), baseline, params.race);
        let runs = run_batch(local, map, &starts, &race);
        let posts = race.posts();
        for (((i, p), run), post) in starts.into_iter().zip(runs).zip(posts) {
            if local.acceptable(&run.outcome) {
                baseline = baseline.min(post.unwrap_or(f64::INFINITY));
            }
            let normal = path_normal(map, i, &run.visited, &Matrix3::identity(), sigma_min);
            damp(&normal, map, &mut prior);
            candidates.push(Candidate {
                order: candidates.len(),
                start_index: i,
                prior: p,
                run,
            });
        }
        // Every twin's run has finished now: an origin is an earlier run or one
        // of this batch's.
        for t in &twins[damped_twins..] {
            let source = &candidates[t.of];
            let normal = path_normal(
                map,
                source.start_index,
                &source.run.visited,
                &t.map,
                sigma_min,
            );
            damp(&normal, map, &mut prior);
        }
        damped_twins = twins.len();
        for (p, s) in prior.iter_mut().zip(&started) {
            if *s {
                *p = 0.0;
            }
        }
    }
    candidates.sort_by(|a, b| {
        a.run
            .objective
            .total_cmp(&b.run.objective)
            .then(a.order.cmp(&b.order))
    });
    Sampled {
        runs: candidates,
        twins,
    }
}

/// The prior-only local search, used where no forward simulation is available (the
/// `orient` command): a run "visits" the basin of its start on the map — the samples
/// reached from it by steps to a neighbour of smaller or equal Φ̂ that stay at or above
/// half the start's Φ̂ — and its objective is −Φ(start), so the most stable starts rank
/// first. Its outcome is the stability of the start.
#[derive(Clone, Copy, Debug)]
pub struct MapBasin<'a> {
    map: &'a StabilityMap,
}

impl<'a> MapBasin<'a> {
    /// The basin search on `map`.
    pub fn new(map: &'a StabilityMap) -> Self {
        Self { map }
    }
}

impl LocalSearch for MapBasin<'_> {
    type Outcome = f64;

    fn run(&self, start: &Vector3<f64>, _lane: &Lane<'_>) -> LocalRun<f64> {
        let samples = self.map.samples();
        let s0 = self.map.sphere().nearest(start);
        let floor = 0.5 * samples[s0].phi_hat;
        let mut seen = vec![false; samples.len()];
        let mut queue = VecDeque::from([s0]);
        seen[s0] = true;
        let mut visited = Vec::new();
        while let Some(i) = queue.pop_front() {
            visited.push(samples[i].direction);
            for &j in self.map.neighbours(i) {
                if !seen[j]
                    && samples[j].phi_hat <= samples[i].phi_hat
                    && samples[j].phi_hat >= floor
                {
                    seen[j] = true;
                    queue.push_back(j);
                }
            }
        }
        LocalRun {
            visited,
            objective: -samples[s0].stability.phi,
            outcome: samples[s0].stability.phi,
        }
    }
}
