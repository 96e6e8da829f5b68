//! What the local optimization keeps across its legs: the objective history,
//! the orientations visited and the counts of [`super::Optimized`], and per
//! design the current iterate with the accepted iterates before it, which the
//! walk-back ([`super::robust`]) may return to.

use std::collections::VecDeque;

use nalgebra::Vector3;

use super::evaluate::Point;

/// An accepted iterate kept for the walk-back.
#[derive(Clone, Debug)]
pub(super) struct Trailed {
    pub point: Point,
    /// Index of its objective in the history.
    pub history_index: usize,
}

/// The accepted iterates of a design before its current point, oldest first.
pub(super) type Trail = VecDeque<Trailed>;

/// Keeps `item` as the newest of at most `cap` earlier iterates in `trail`.
pub(super) fn remember<T>(trail: &mut VecDeque<T>, item: T, cap: usize) {
    if cap == 0 {
        return;
    }
    trail.push_back(item);
    while trail.len() > cap {
        trail.pop_front();
    }
}

/// The current iterate of one design and the accepted iterates before it.
pub(super) struct Path {
    pub point: Point,
    pub trail: Trail,
}

/// What accumulates over the legs of one optimization (one leg per design
/// solve: the start's, each remeshed design's, a re-solved design's).
pub(super) struct Record {
    /// Objective after each accepted iteration, remeshed designs' baselines
    /// between them ([`super::Optimized::history`]).
    pub history: Vec<f64>,
    /// Orientations of the accepted iterates, the start first.
    pub visited: Vec<Vector3<f64>>,
    /// Accepted iterations.
    pub iterations: usize,
    /// Line searches that held the orientation ([`super::Optimized::orientation_holds`]).
    pub orientation_holds: usize,
}

impl Record {
    /// Index in the history of the current iterate's objective.
    pub fn last_index(&self) -> usize {
        self.history.len() - 1
    }

    /// Makes `point` the current iterate of `path`: the one it replaces joins
    /// the trail (at most `keep` kept) and the counts and history take the new
    /// one.
    pub fn accept(&mut self, path: &mut Path, point: Point, keep: usize) {
        let previous = std::mem::replace(&mut path.point, point);
        let history_index = self.last_index();
        remember(
            &mut path.trail,
            Trailed {
                point: previous,
                history_index,
            },
            keep,
        );
        self.iterations += 1;
        self.history.push(path.point.eval.value);
        self.visited.push(path.point.params.up.into_inner());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trail_keeps_the_newest_within_its_cap() {
        let mut trail = VecDeque::new();
        for k in 0..5 {
            remember(&mut trail, k, 3);
        }
        assert_eq!(trail, [2, 3, 4]);
        let mut off = VecDeque::new();
        remember(&mut off, 0, 0);
        assert!(off.is_empty());
    }
}
