//! Parallel batches that report progress and can be interrupted: the impact and flight
//! batches (`--deliveries`, `--launches`) and the face map run their items on rayon's pool
//! through [`par_map`], which ticks after every item and, once the caller's interrupt flag
//! is raised (the command line's Ctrl-C handler), starts no further item. A batch that was
//! interrupted returns [`Interrupted`] with its count, never a partial result, so that a
//! caller cannot write half a table by mistake. The experiments' maps
//! ([`crate::experiments::par_map`]) are the same map without a flag.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

/// How a batch reports progress and learns that it should stop.
#[derive(Clone, Copy)]
pub struct BatchControl<'a> {
    /// Called after every finished item (from the worker threads).
    pub tick: &'a (dyn Fn() + Sync),
    /// Raised by the caller to stop: items not yet started are skipped.
    pub interrupt: Option<&'a AtomicBool>,
}

impl<'a> BatchControl<'a> {
    /// A batch that ticks and is never interrupted.
    pub fn ticking(tick: &'a (dyn Fn() + Sync)) -> Self {
        Self {
            tick,
            interrupt: None,
        }
    }

    /// A batch that neither reports nor stops (tests, benchmarks).
    pub fn silent() -> BatchControl<'static> {
        BatchControl {
            tick: &|| {},
            interrupt: None,
        }
    }

    fn stopped(&self) -> bool {
        self.interrupt.is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

/// A batch whose interrupt flag was raised before it returned (some items may not have run;
/// all may have, if the flag came after the last one started).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("interrupted after {done} of {total} items")]
pub struct Interrupted {
    /// Items finished.
    pub done: usize,
    /// Items in the batch.
    pub total: usize,
}

/// `f` over `items` (a `Vec`, a slice, a range: anything rayon indexes) in parallel, in the
/// items' order; [`Interrupted`] if the flag was raised at any time before the batch
/// returned, even after its last item had started (the caller was told that nothing will be
/// written: a batch the user stopped is a stopped batch, whole or not).
pub fn par_map<I, R, F>(items: I, control: BatchControl<'_>, f: F) -> Result<Vec<R>, Interrupted>
where
    I: IntoParallelIterator,
    I::Iter: IndexedParallelIterator,
    R: Send,
    F: Fn(I::Item) -> R + Sync,
{
    let items = items.into_par_iter();
    let total = items.len();
    let out: Vec<Option<R>> = items
        .map(|item| {
            if control.stopped() {
                return None;
            }
            let r = f(item);
            (control.tick)();
            Some(r)
        })
        .collect();
    if control.stopped() {
        let done = out.iter().filter(|r| r.is_some()).count();
        return Err(Interrupted { done, total });
    }
    Ok(out.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn an_uninterrupted_batch_maps_every_item_in_order_and_ticks_once_each() {
        let ticks = AtomicUsize::new(0);
        let tick = || {
            ticks.fetch_add(1, Ordering::Relaxed);
        };
        let out = par_map(
            (0..1000).collect::<Vec<u64>>(),
            BatchControl::ticking(&tick),
            |x: u64| x * x,
        )
        .expect("not interrupted");
        assert_eq!(out, (0..1000).map(|x| x * x).collect::<Vec<u64>>());
        assert_eq!(ticks.load(Ordering::Relaxed), 1000);
    }

    #[test]
    fn a_flag_raised_before_the_start_runs_nothing() {
        let flag = AtomicBool::new(true);
        let ran = AtomicUsize::new(0);
        let control = BatchControl {
            tick: &|| {},
            interrupt: Some(&flag),
        };
        let r = par_map((0..100).collect::<Vec<u32>>(), control, |x: u32| {
            ran.fetch_add(1, Ordering::Relaxed);
            x
        });
        assert_eq!(
            r,
            Err(Interrupted {
                done: 0,
                total: 100
            })
        );
        assert_eq!(ran.load(Ordering::Relaxed), 0);
    }

    #[test]
    fn a_flag_raised_by_the_last_item_still_interrupts_the_whole_batch() {
        let flag = AtomicBool::new(false);
        let ticks = AtomicUsize::new(0);
        let tick = || {
            if ticks.fetch_add(1, Ordering::Relaxed) + 1 == 50 {
                flag.store(true, Ordering::Relaxed);
            }
        };
        let control = BatchControl {
            tick: &tick,
            interrupt: Some(&flag),
        };
        // Slices map by reference too.
        let items: Vec<u32> = (0..50).collect();
        let r = par_map(&items[..], control, |x: &u32| *x);
        assert_eq!(
            r,
            Err(Interrupted {
                done: 50,
                total: 50
            })
        );
    }

    #[test]
    fn a_flag_raised_mid_batch_stops_it_and_counts_the_finished_items() {
        let flag = AtomicBool::new(false);
        let ticks = AtomicUsize::new(0);
        // The tenth finished item raises the flag; the items already started finish.
        let tick = || {
            if ticks.fetch_add(1, Ordering::Relaxed) + 1 == 10 {
                flag.store(true, Ordering::Relaxed);
            }
        };
        let control = BatchControl {
            tick: &tick,
            interrupt: Some(&flag),
        };
        let err = par_map((0..100_000).collect::<Vec<u32>>(), control, |x: u32| {
            std::thread::sleep(std::time::Duration::from_micros(20));
            x
        })
        .expect_err("interrupted");
        assert_eq!(err.total, 100_000);
        assert!(
            err.done >= 10 && err.done < 1_000,
            "finished {} items after the flag at the tenth (at most the items in flight should \
             follow it)",
            err.done
        );
        assert_eq!(err.done, ticks.load(Ordering::Relaxed));
    }
}
