//! The first item of an ordered list that decides, with the items evaluated on
//! as many threads as rayon's pool has: the walk-back's candidate checks
//! ([`super`]) are independent of each other, and a flagged start's
//! walk-back runs up to its cap of them, which on one core would leave the
//! other idle.
//!
//! **How.** Items are handed out in their order, one at a time, from a shared
//! counter, to the calling thread and to helper threads (one fewer than the
//! pool's), each taking the next in a loop. An item is taken only while no
//! earlier item has decided, so every item before the deciding one is
//! evaluated, and an item after it may be evaluated too, by a helper; its result
//! is dropped, so what is returned depends neither on the thread count nor on
//! the scheduling. The cost of that is at most one evaluation per helper, which
//! the caller waits for.
//!
//! **Why threads of its own.** The starts of a batch run on threads of their
//! own, and their forward solves' parallel loops (the deviation term) are
//! rayon jobs: a pool thread busy with a check cannot take them, and a rayon
//! scope over the checks would hold both pool threads until the walk-back is
//! over, stalling the other start's descent. Threads of its own
//! share the cores with the other start instead, which the operating system
//! divides between them.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

/// What the evaluating threads share.
struct Shared<'a, I, R, E, D> {
    items: &'a [I],
    eval: E,
    decides: D,
    /// The next item to hand out.
    next: AtomicUsize,
    /// The smallest index whose result decided (usize::MAX: none yet).
    decided: AtomicUsize,
    results: Vec<Mutex<Option<R>>>,
}

impl<I, R, E, D> Shared<'_, I, R, E, D>
where
    I: Sync,
    R: Send,
    E: Fn(&I) -> R + Sync,
    D: Fn(&R) -> bool + Sync,
{
    /// Evaluates the next item, unless none is left or an earlier one decided;
    /// whether it did.
    fn take_one(&self) -> bool {
        let i = self.next.fetch_add(1, Ordering::SeqCst);
        if i >= self.items.len() || i > self.decided.load(Ordering::SeqCst) {
            return false;
        }
        let r = (self.eval)(&self.items[i]);
        if (self.decides)(&r) {
            self.decided.fetch_min(i, Ordering::SeqCst);
        }
        *self.results[i]
            .lock()
            .unwrap_or_else(PoisonError::into_inner) = Some(r);
        true
    }
}

/// Evaluates `items` in order with `eval` until a result `decides` (module
/// doc): the results of the items up to and including the deciding one (of
/// all, when none decides) and its index.
pub(super) fn first_deciding<I, R>(
    items: &[I],
    eval: impl Fn(&I) -> R + Sync,
    decides: impl Fn(&R) -> bool + Sync,
) -> (Vec<R>, Option<usize>)
where
    I: Sync,
    R: Send,
{
    let shared = Shared {
        items,
        eval,
        decides,
        next: AtomicUsize::new(0),
        decided: AtomicUsize::new(usize::MAX),
        results: items.iter().map(|_| Mutex::new(None)).collect(),
    };
    let helpers = rayon::current_num_threads()
        .min(items.len())
        .saturating_sub(1);
    std::thread::scope(|s| {
        for _ in 0..helpers {
            s.spawn(|| while shared.take_one() {});
        }
        while shared.take_one() {}
    });
    let decided = shared.decided.into_inner();
    let found = (decided < items.len()).then_some(decided);
    let end = found.map_or(items.len(), |d| d + 1);
    let results = (shared.results.into_iter().take(end))
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(PoisonError::into_inner)
                .expect("every item before the deciding one is evaluated")
        })
        .collect();
    (results, found)
}

#[cfg(test)]
mod tests {
    use super::first_deciding;
    use std::sync::Mutex;

    /// Items whose results are their squares; `slow` of them sleep, so that
    /// on more than one thread later items finish first.
    fn run(items: &[u64], decides: impl Fn(&u64) -> bool + Sync) -> (Vec<u64>, Option<usize>) {
        first_deciding(
            items,
            |&k| {
                if k % 3 == 0 {
                    std::thread::sleep(std::time::Duration::from_millis(20));
                }
                k * k
            },
            decides,
        )
    }

    #[test]
    fn the_first_deciding_item_wins_and_nothing_after_it_is_returned() {
        let items: Vec<u64> = (0..12).collect();
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            // 36 (item 6, a slow one) and 49 (item 7) both decide: 6 wins.
            let (results, found) = pool.install(|| run(&items, |&r| r >= 36));
            assert_eq!(found, Some(6), "{threads} threads");
            assert_eq!(results, [0, 1, 4, 9, 16, 25, 36], "{threads} threads");
            let (results, found) = pool.install(|| run(&items, |_| false));
            assert_eq!(found, None);
            assert_eq!(results.len(), 12);
            let (results, found) = pool.install(|| run(&[], |_| true));
            assert_eq!((results, found), (vec![], None));
        }
    }

    #[test]
    fn one_thread_evaluates_nothing_after_the_deciding_item() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let seen = Mutex::new(Vec::new());
        let items: Vec<u64> = (0..8).collect();
        let (_, found) = pool.install(|| {
            first_deciding(
                &items,
                |&k| {
                    seen.lock().unwrap().push(k);
                    k
                },
                |&r| r == 3,
            )
        });
        assert_eq!(found, Some(3));
        assert_eq!(*seen.lock().unwrap(), [0, 1, 2, 3]);
    }

    #[test]
    fn two_threads_share_the_items() {
        // An item waits (up to a second) until another is in flight at the
        // same time: on two threads the first two overlap, and the rest go
        // through at once. Taken one after the other, none would.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let in_flight = std::sync::atomic::AtomicUsize::new(0);
        let overlapped = std::sync::atomic::AtomicBool::new(false);
        let items: Vec<u64> = (0..6).collect();
        pool.install(|| {
            first_deciding(
                &items,
                |_| {
                    use std::sync::atomic::Ordering::SeqCst;
                    in_flight.fetch_add(1, SeqCst);
                    for _ in 0..200 {
                        if overlapped.load(SeqCst) || in_flight.load(SeqCst) > 1 {
                            overlapped.store(true, SeqCst);
                            break;
                        }
                        std::thread::sleep(std::time::Duration::from_millis(5));
                    }
                    in_flight.fetch_sub(1, SeqCst);
                },
                |_| false,
            )
        });
        assert!(overlapped.into_inner());
    }
}
