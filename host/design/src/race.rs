//! A race between the starts of one batch of the orientation search: a start
//! whose objective at a checkpoint is far behind the best of its batch stops
//! there instead of spending the rest of its budget.
//!
//! **Why.** The sampling loop ([`super::sampling`]) runs the starts of a batch
//! concurrently and keeps the best. A start at a poor orientation is not only
//! worse but slower: its fabric hangs far from the target, so each warm solve
//! takes many times the Newton iterations of the winner's, and one such start
//! can run alone for most of a batch's time. The objective ratio after two
//! iterations separates the starts whose final order is still open (a ratio
//! near 1) from those that end far behind (a ratio of several); the measured
//! ratios are in `docs/benchmarks.md` ("The orientation race").
//!
//! **Rule.** Each run posts its objective once: at its checkpoint (after
//! [`RaceParams::after`] accepted iterations) or, if it ends before that, at its
//! end. At its checkpoint a run waits until every run of its batch has posted,
//! and is *outpaced* when its objective exceeds [`RaceParams::ratio`] times the
//! smallest posted objective (its own included) and the baseline (the earlier
//! batches' acceptable runs' posts). The verdict depends on posted values only,
//! never on which run got there first, so the search stays deterministic for
//! given options and thread count. A run waits only for runs that have not
//! posted and are still running, which post at their checkpoint or end without
//! waiting for it: the wait always ends. Runs of a batch therefore run on
//! their own threads ([`super::sampling`]), never as tasks of one pool that a
//! waiting run could be holding.

use std::sync::{Condvar, Mutex, PoisonError};

/// When the race compares runs and how far behind one may be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaceParams {
    /// Accepted iterations before the checkpoint. Default 2.
    pub after: usize,
    /// A run whose objective at the checkpoint exceeds this many times the best
    /// posted stops there; infinite (the default) or NaN: no run is stopped.
    pub ratio: f64,
}

impl Default for RaceParams {
    fn default() -> Self {
        Self {
            after: 2,
            ratio: f64::INFINITY,
        }
    }
}

impl RaceParams {
    /// Whether this race can stop a run at all.
    pub fn active(&self) -> bool {
        self.ratio.is_finite()
    }
}

/// The posts of one batch's runs.
#[derive(Debug)]
pub struct Race {
    params: RaceParams,
    baseline: f64,
    posts: Mutex<Vec<Option<f64>>>,
    posted: Condvar,
}

impl Race {
    /// A race among `runs` runs, none posted yet; `baseline` is the smallest
    /// objective they are measured against besides their own posts (infinite:
    /// none).
    pub fn new(runs: usize, baseline: f64, params: RaceParams) -> Self {
        Self {
            params,
            baseline,
            posts: Mutex::new(vec![None; runs]),
            posted: Condvar::new(),
        }
    }

    /// The lane of run `slot` (0-based, below the number of runs).
    pub fn lane(&self, slot: usize) -> Lane<'_> {
        Lane {
            race: self,
            slot,
            verdict: std::cell::OnceCell::new(),
        }
    }

    /// Every run's post, in slot order (None: not posted).
    pub fn posts(&self) -> Vec<Option<f64>> {
        self.lock().clone()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Option<f64>>> {
        // A run that panicked has posted through its lane's Drop; its post is
        // still a number, so the others may go on reading.
        self.posts.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn post(&self, slot: usize, objective: f64) {
        let mut posts = self.lock();
        if posts[slot].is_none() {
            posts[slot] = Some(objective);
            self.posted.notify_all();
        }
    }
}

/// One run's place in its [`Race`]: it posts once and is told its verdict.
#[derive(Debug)]
pub struct Lane<'a> {
    race: &'a Race,
    slot: usize,
    verdict: std::cell::OnceCell<bool>,
}

impl Lane<'_> {
    /// Accepted iterations before the checkpoint; None when the race cannot stop
    /// a run (then [`Lane::outpaced`] need not be asked).
    pub fn checkpoint(&self) -> Option<usize> {
        self.race.params.active().then_some(self.race.params.after)
    }

    /// Posts `objective` (dimensionless, the run's objective at its checkpoint)
    /// on the first call, waits for every other run of the batch to post, and
    /// says whether this run is outpaced (module doc); later calls return the
    /// first verdict.
    pub fn outpaced(&self, objective: f64) -> bool {
        *self.verdict.get_or_init(|| {
            self.race.post(self.slot, objective);
            let posts = self
                .race
                .posted
                .wait_while(self.race.lock(), |p| p.iter().any(Option::is_none))
                .unwrap_or_else(PoisonError::into_inner);
            let best = posts
                .iter()
                .flatten()
                .copied()
                .fold(self.race.baseline, f64::min);
            objective > self.race.params.ratio * best
        })
    }

    /// Posts the run's final objective unless it posted at its checkpoint.
    pub fn finish(&self, objective: f64) {
        self.race.post(self.slot, objective);
    }
}

impl Drop for Lane<'_> {
    /// A run that ends without posting (it panicked) posts an infinite
    /// objective, so no other run waits for it forever.
    fn drop(&mut self) {
        self.race.post(self.slot, f64::INFINITY);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(ratio: f64) -> RaceParams {
        RaceParams { after: 2, ratio }
    }

    #[test]
    fn a_run_far_behind_the_best_post_is_outpaced_and_one_close_is_not() {
        let race = Race::new(3, f64::INFINITY, params(3.0));
        let verdicts: Vec<bool> = std::thread::scope(|s| {
            let race = &race;
            let handles: Vec<_> = [0.1, 0.25, 0.4]
                .iter()
                .enumerate()
                .map(|(slot, &o)| s.spawn(move || race.lane(slot).outpaced(o)))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(verdicts, [false, false, true]);
        assert_eq!(race.posts(), [Some(0.1), Some(0.25), Some(0.4)]);
    }

    #[test]
    fn a_run_that_ends_early_posts_its_end_and_the_baseline_counts() {
        let race = Race::new(2, 0.05, params(3.0));
        std::thread::scope(|s| {
            let race = &race;
            let early = s.spawn(move || race.lane(0).finish(0.5));
            let behind = s.spawn(move || race.lane(1).outpaced(0.2));
            early.join().unwrap();
            assert!(
                behind.join().unwrap(),
                "0.2 > 3 × 0.05, the earlier batches' best"
            );
        });
        let lone = Race::new(1, f64::INFINITY, params(3.0));
        assert!(!lone.lane(0).outpaced(7.0), "a run is never behind itself");
    }

    #[test]
    fn a_run_that_dies_does_not_keep_the_others_waiting() {
        let race = Race::new(2, f64::INFINITY, params(3.0));
        std::thread::scope(|s| {
            let race = &race;
            let dead = s.spawn(move || {
                let _lane = race.lane(0);
                panic!("a run that panics before its checkpoint");
            });
            let alive = s.spawn(move || race.lane(1).outpaced(1.0));
            assert!(dead.join().is_err());
            assert!(!alive.join().unwrap());
        });
        assert_eq!(race.posts(), [Some(f64::INFINITY), Some(1.0)]);
    }

    #[test]
    fn an_infinite_ratio_stops_no_run() {
        let off = RaceParams::default();
        assert!(!off.active());
        let race = Race::new(1, f64::INFINITY, off);
        assert_eq!(race.lane(0).checkpoint(), None);
        let on = Race::new(1, f64::INFINITY, params(3.0));
        assert_eq!(on.lane(0).checkpoint(), Some(2));
    }
}
