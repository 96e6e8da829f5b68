//! Which design the optimization returns, apart from the checks that decide
//! it: first which leg end ([`returned_leg`]), then which iterate of it the
//! walk-back of [`super::robust`] returns, and with which seams ([`select`]).
//!
//! **Leg ends** ([`super::driver`], which design is returned): the end of
//! every leg that handed over to a remesh, then the last leg's. The one with
//! the smallest largest deviation from the starting design's target is
//! returned: among the handed-over ends the latest on a tie, and the last
//! leg's unless one of them deviates strictly less.
//!
//! **Walk-back.** Candidates come newest first (index 0 the leg's last point). A candidate is
//! checked as `formwork plan` writes it: with its seams equalized and solved
//! again ([`Seams::Equalized`]) when the options equalize, as optimized
//! ([`Seams::AsOptimized`]) otherwise. The equalization moves sew-line vertices
//! by up to about a millimetre, and next to a fold that is enough to tip a
//! passing iterate over. The order:
//!
//! 1. the last point, then at most `cap` earlier iterates, newest first, each
//!    in its written form; the first that passes is returned;
//! 2. when none passes, the last point was flagged and the written form is the
//!    equalized one: the same candidates again, newest first, with their seams
//!    as optimized; the first that passes is returned, to be written with its
//!    seams as optimized (a seam mismatch of a few tenths of a millimetre,
//!    which the sewer eases in, against a cast that snaps);
//! 3. otherwise the last point, flagged (or unchecked, when its check could not
//!    run).
//!
//! Equal seams first across every candidate, because an earlier iterate costs
//! a few tenths of a percent of deviation, and equal seams sew without easing.

use serde::Serialize;

mod ordered;

use ordered::first_deciding;

/// How a candidate's seams are when it is checked, and when it is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Seams {
    /// Equalized ([`crate::panels::equalize`]) and the design solved again.
    Equalized,
    /// As the optimizer left them.
    AsOptimized,
}

/// A candidate's check, as the selection sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Verdict {
    /// Not near a snap-through.
    Passes,
    /// Near a snap-through.
    Flagged,
    /// The check could not run.
    Unknown,
}

/// One check made.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Check<R> {
    /// The candidate's index (0: the last point).
    pub candidate: usize,
    /// Its seams in that check.
    pub seams: Seams,
    /// What the check said.
    pub result: R,
}

/// What [`select`] chose.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Selection<R> {
    /// The candidate returned.
    pub index: usize,
    /// Its seams as checked, and as it is to be written.
    pub seams: Seams,
    /// Whether it passes (false: flagged or unchecked).
    pub passes: bool,
    /// Every check made, in order.
    pub checks: Vec<Check<R>>,
}

impl<R> Selection<R> {
    /// The check of `candidate` with `seams`, if it was made.
    pub fn check_of(&self, candidate: usize, seams: Seams) -> Option<&R> {
        self.checks
            .iter()
            .find(|c| c.candidate == candidate && c.seams == seams)
            .map(|c| &c.result)
    }
}

/// The leg end to return (module doc) among `max_deviations` (m, the largest
/// deviation of each leg end in order, the last leg's last); 0 for none.
pub(super) fn returned_leg(max_deviations: &[f64]) -> usize {
    let Some((&last, handed_over)) = max_deviations.split_last() else {
        return 0;
    };
    let best = (0..handed_over.len()).reduce(|best, i| {
        if handed_over[i] <= handed_over[best] {
            i
        } else {
            best
        }
    });
    match best {
        Some(b) if handed_over[b] < last => b,
        _ => handed_over.len(),
    }
}

/// Picks the candidate to return as the module doc says; `equalize` says
/// whether the written form is [`Seams::Equalized`]. The last point is checked
/// alone; when it is flagged, the checks after it are independent of each
/// other and made in their order on every free thread
/// ([`first_deciding`]), the first that passes deciding: the same checks are
/// returned, and the same candidate chosen, as by a loop over them.
pub(super) fn select<T, R>(
    candidates: &[T],
    cap: usize,
    equalize: bool,
    check: impl Fn(&T, Seams) -> R + Sync,
    verdict: impl Fn(&R) -> Verdict + Sync,
) -> Selection<R>
where
    T: Sync,
    R: Send,
{
    let written = if equalize {
        Seams::Equalized
    } else {
        Seams::AsOptimized
    };
    let chosen = |index, seams, passes, checks| Selection {
        index,
        seams,
        passes,
        checks,
    };
    let Some(last) = candidates.first() else {
        return chosen(0, written, false, Vec::new());
    };
    let result = check(last, written);
    let first = verdict(&result);
    let mut checks = vec![Check {
        candidate: 0,
        seams: written,
        result,
    }];
    if first != Verdict::Flagged {
        return chosen(0, written, first == Verdict::Passes, checks);
    }
    // Step 1's earlier iterates, then step 2's round.
    let n = candidates.len().min(cap.saturating_add(1));
    let mut order: Vec<(usize, Seams)> = (1..n).map(|i| (i, written)).collect();
    if equalize {
        order.extend((0..n).map(|i| (i, Seams::AsOptimized)));
    }
    let (results, found) = first_deciding(
        &order,
        |&(i, seams)| check(&candidates[i], seams),
        |r| verdict(r) == Verdict::Passes,
    );
    checks.extend(
        order
            .iter()
            .zip(results)
            .map(|(&(candidate, seams), result)| Check {
                candidate,
                seams,
                result,
            }),
    );
    match found {
        Some(k) => chosen(order[k].0, order[k].1, true, checks),
        None => chosen(0, written, false, checks),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verdict(f: &Option<bool>) -> Verdict {
        match f {
            Some(true) => Verdict::Flagged,
            Some(false) => Verdict::Passes,
            None => Verdict::Unknown,
        }
    }

    /// Candidates newest first, flagged or not (None: the check cannot run),
    /// checked in one round (no equalization); returns the chosen index and
    /// the candidates checked, in order.
    fn pick(flags: &[Option<bool>], cap: usize) -> (usize, Vec<usize>) {
        let idx: Vec<usize> = (0..flags.len()).collect();
        let s = select(&idx, cap, false, |&k, _| flags[k], verdict);
        assert!(s.checks.iter().all(|c| c.seams == Seams::AsOptimized));
        (s.index, s.checks.iter().map(|c| c.candidate).collect())
    }

    #[test]
    fn the_leg_end_deviating_least_is_returned_the_latest_on_a_tie() {
        assert_eq!(returned_leg(&[]), 0);
        assert_eq!(returned_leg(&[0.02]), 0);
        assert_eq!(returned_leg(&[0.01, 0.02]), 0);
        assert_eq!(returned_leg(&[0.03, 0.01, 0.02]), 1);
        // Ties go to the later end, the last leg's included.
        assert_eq!(returned_leg(&[0.01, 0.01, 0.02]), 1);
        assert_eq!(returned_leg(&[0.01, 0.02, 0.01]), 2);
        assert_eq!(returned_leg(&[0.03, 0.02, 0.01]), 2);
    }

    #[test]
    fn a_passing_last_point_is_kept_and_nothing_else_checked() {
        assert_eq!(
            pick(&[Some(false), Some(true), Some(false)], 8),
            (0, vec![0])
        );
    }

    #[test]
    fn the_newest_passing_iterate_wins_over_older_ones() {
        let flags = [Some(true), Some(true), Some(false), Some(false), Some(true)];
        assert_eq!(pick(&flags, 8), (2, vec![0, 1, 2]));
    }

    #[test]
    fn flags_need_not_be_monotone() {
        // Older than a passing one may be flagged again, and a flagged one may
        // sit between two passing ones.
        let flags = [Some(true), Some(false), Some(true), Some(false)];
        assert_eq!(pick(&flags, 8), (1, vec![0, 1]));
        let flags = [Some(true), Some(true), Some(false), Some(true), Some(false)];
        assert_eq!(pick(&flags, 8), (2, vec![0, 1, 2]));
    }

    #[test]
    fn the_cap_bounds_the_earlier_iterates_checked() {
        let flags = [Some(true), Some(true), Some(true), Some(false)];
        assert_eq!(pick(&flags, 2), (0, vec![0, 1, 2]));
        assert_eq!(pick(&flags, 3), (3, vec![0, 1, 2, 3]));
        // 0 checks the last point alone.
        assert_eq!(pick(&flags, 0), (0, vec![0]));
    }

    #[test]
    fn none_passing_falls_back_to_the_last_point() {
        assert_eq!(
            pick(&[Some(true), Some(true), Some(true)], 8),
            (0, vec![0, 1, 2])
        );
        assert_eq!(pick(&[Some(true)], 8), (0, vec![0]));
        assert_eq!(pick(&[], 8), (0, vec![]));
    }

    #[test]
    fn unknown_checks_stop_at_the_last_point_and_are_skipped_before_it() {
        assert_eq!(pick(&[None, Some(false)], 8), (0, vec![0]));
        assert_eq!(
            pick(&[Some(true), None, Some(false)], 8),
            (2, vec![0, 1, 2])
        );
    }

    /// A mock check: each candidate flagged or not with its seams equalized and
    /// as optimized (None: the check cannot run). Returns the selection with
    /// the checks' (candidate, seams) in order.
    fn choose(
        flags: &[(Option<bool>, Option<bool>)],
        cap: usize,
        equalize: bool,
    ) -> (usize, Seams, bool, Vec<(usize, Seams)>) {
        let idx: Vec<usize> = (0..flags.len()).collect();
        let s = select(
            &idx,
            cap,
            equalize,
            |&k, seams| match seams {
                Seams::Equalized => flags[k].0,
                Seams::AsOptimized => flags[k].1,
            },
            verdict,
        );
        let order = s.checks.iter().map(|c| (c.candidate, c.seams)).collect();
        for c in &s.checks {
            assert_eq!(s.check_of(c.candidate, c.seams), Some(&c.result));
        }
        (s.index, s.seams, s.passes, order)
    }

    const F: Option<bool> = Some(true);
    const P: Option<bool> = Some(false);
    use Seams::{AsOptimized as A, Equalized as E};

    #[test]
    fn an_equalized_pass_anywhere_wins_over_unequalized_ones() {
        // The last point passes as optimized but not equalized; the iterate
        // before it passes equalized: that one is returned, equalized, and no
        // unequalized check is made.
        let flags = [(F, P), (P, P), (P, P)];
        assert_eq!(choose(&flags, 8, true), (1, E, true, vec![(0, E), (1, E)]));
        // Further back too.
        let flags = [(F, P), (F, P), (F, P), (P, F)];
        assert_eq!(
            choose(&flags, 8, true),
            (3, E, true, vec![(0, E), (1, E), (2, E), (3, E)])
        );
    }

    #[test]
    fn with_no_equalized_pass_the_newest_unequalized_pass_is_written_as_optimized() {
        // Blobby's case: the walk-back's iterate passes as optimized, not
        // equalized, and nothing equalized passes.
        let flags = [(F, F), (F, P), (F, P)];
        assert_eq!(
            choose(&flags, 8, true),
            (1, A, true, vec![(0, E), (1, E), (2, E), (0, A), (1, A)])
        );
        // The last point itself, as optimized.
        let flags = [(F, P), (F, F)];
        assert_eq!(
            choose(&flags, 8, true),
            (0, A, true, vec![(0, E), (1, E), (0, A)])
        );
        // An equalized check that cannot run is skipped; the second round
        // still checks that candidate as optimized.
        let flags = [(F, F), (None, P)];
        assert_eq!(
            choose(&flags, 8, true),
            (1, A, true, vec![(0, E), (1, E), (0, A), (1, A)])
        );
    }

    #[test]
    fn the_cap_bounds_both_rounds() {
        let flags = [(F, F), (F, F), (F, P)];
        assert_eq!(
            choose(&flags, 1, true),
            (0, E, false, vec![(0, E), (1, E), (0, A), (1, A)])
        );
        assert_eq!(choose(&flags, 0, true), (0, E, false, vec![(0, E), (0, A)]));
    }

    #[test]
    fn nothing_passing_returns_the_last_point_flagged_in_its_written_form() {
        let flags = [(F, F), (F, F)];
        assert_eq!(
            choose(&flags, 8, true),
            (0, E, false, vec![(0, E), (1, E), (0, A), (1, A)])
        );
        assert_eq!(choose(&[], 8, true), (0, E, false, vec![]));
    }

    #[test]
    fn an_unchecked_last_point_is_returned_unchecked_without_a_second_round() {
        let flags = [(None, P), (P, P)];
        assert_eq!(choose(&flags, 8, true), (0, E, false, vec![(0, E)]));
    }

    #[test]
    fn without_equalization_the_seams_stay_and_there_is_one_round() {
        let flags = [(P, F), (P, P)];
        assert_eq!(choose(&flags, 8, false), (1, A, true, vec![(0, A), (1, A)]));
        let flags = [(P, F), (P, F)];
        assert_eq!(
            choose(&flags, 8, false),
            (0, A, false, vec![(0, A), (1, A)])
        );
        let flags = [(F, P)];
        assert_eq!(choose(&flags, 8, false), (0, A, true, vec![(0, A)]));
    }
}
