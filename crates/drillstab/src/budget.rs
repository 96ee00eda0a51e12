//! Cancellation and progress for work that can run long, and the documented limits that
//! requests are checked against before the work starts.
//!
//! A [`Budget`] is a cheap handle (an `Arc`) shared between the caller and the computation.
//! The caller may [`Budget::cancel`] it from any thread (a Ctrl-C handler, a GUI button, a
//! Python `KeyboardInterrupt`); the computation checks it between units of work and returns
//! [`Error::Cancelled`]. The computation also counts the units it plans and finishes
//! ([`Budget::progress`]), which the caller may show. The library itself never prints.
//!
//! Budgets travel inside the config structs ([`crate::spectrum::SpectrumConfig::budget`],
//! [`crate::boundary::CrossingConfig::budget`], [`crate::chart::ChartConfig::budget`]); the
//! default, [`Budget::unlimited`], never cancels and costs one branch per check.

use crate::error::{Error, Result};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Most roots that one spectrum call will count or locate: the long-delay estimate of the
/// number of roots right of the counting line must not exceed it (checked before counting).
pub const MAX_COUNTED_ROOTS: f64 = 1e5;

/// Most roots that one spectrum call lists (located and polished one by one).
pub const MAX_LISTED_ROOTS: usize = 4000;

/// Most evaluations of D(iω; p) on the first grid of one crossing search along a parameter
/// other than Ω (frequencies up to the tail bound in steps of about 0.5/delay, times 49
/// parameter columns).
pub const MAX_GRID_NODES: f64 = 5e6;

/// Most crossings on one line along Ω (each lobe crosses again as Ω falls).
pub const MAX_CROSSINGS: f64 = 2e4;

/// Most roots (long-delay estimate, summed over the counts) that the count check between
/// the crossings of one line may count; beyond it the crossings are reported unchecked.
pub const MAX_CHECK_WORK: f64 = 1e6;

/// Most work of the cell counts of one chart: cells × the long-delay work estimate per count
/// at the worst corner (about 2–4 µs per unit in a release build: about a minute at the limit on 2 cores).
pub const MAX_CHART_WORK: f64 = 3e7;

/// Most cells in one chart (memory of the cell arrays and the CSV/JSON outputs: about
/// [`BYTES_PER_CELL`] each).
pub const MAX_CHART_CELLS: usize = 4_000_000;

/// Most cells on one chart axis.
pub const MAX_AXIS_CELLS: usize = 20_000;

/// Memory per chart cell, for the estimate in the message (cell state and counts in memory,
/// one CSV row and the JSON entries).
pub const BYTES_PER_CELL: usize = 200;

/// A shared cancellation flag with progress counters. `Clone` shares the same state.
#[derive(Debug, Clone, Default)]
pub struct Budget {
    cancelled: Option<Arc<AtomicBool>>,
    progress: Option<Arc<Counters>>,
}

#[derive(Debug, Default)]
struct Counters {
    done: AtomicU64,
    total: AtomicU64,
}

impl PartialEq for Budget {
    /// Two budgets are equal when they share the same flag (or both are unlimited).
    fn eq(&self, other: &Self) -> bool {
        match (&self.cancelled, &other.cancelled) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl Budget {
    /// A budget that can be cancelled and reports progress.
    pub fn new() -> Self {
        Self {
            cancelled: Some(Arc::default()),
            progress: Some(Arc::default()),
        }
    }

    /// A budget that never cancels and records nothing (the default).
    pub fn unlimited() -> Self {
        Self::default()
    }

    /// The same cancellation flag without the progress counters: for the inner calls of a
    /// computation that reports its own, coarser progress.
    pub fn silent(&self) -> Self {
        Self {
            cancelled: self.cancelled.clone(),
            progress: None,
        }
    }

    /// Ask the computation to stop at its next check. Safe from any thread (a Ctrl-C
    /// handler's); a no-op on [`Budget::unlimited`].
    pub fn cancel(&self) {
        if let Some(c) = &self.cancelled {
            c.store(true, Ordering::Relaxed);
        }
    }

    /// Whether [`Budget::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// `Err(Error::Cancelled)` once cancelled.
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }

    /// Units of work (done, planned so far). Units are added as the computation discovers
    /// them, so the ratio is a progress fraction, not an exact schedule.
    pub fn progress(&self) -> (u64, u64) {
        self.progress.as_ref().map_or((0, 0), |p| {
            (
                p.done.load(Ordering::Relaxed),
                p.total.load(Ordering::Relaxed),
            )
        })
    }

    /// Announce `n` more units of work.
    pub fn plan(&self, n: usize) {
        if let Some(p) = &self.progress {
            p.total.fetch_add(n as u64, Ordering::Relaxed);
        }
    }

    /// Record `n` finished units, then check for cancellation.
    pub fn finish(&self, n: usize) -> Result<()> {
        if let Some(p) = &self.progress {
            p.done.fetch_add(n as u64, Ordering::Relaxed);
        }
        self.check()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag_and_the_counters() {
        let a = Budget::new();
        let b = a.clone();
        a.plan(4);
        b.finish(1).unwrap();
        assert_eq!(a.progress(), (1, 4));
        assert_eq!(a, b);
        assert_ne!(a, Budget::new());
        b.cancel();
        assert!(a.is_cancelled());
        assert_eq!(a.check(), Err(Error::Cancelled));
        assert_eq!(a.finish(1), Err(Error::Cancelled));
        assert_eq!(a.progress(), (2, 4));
        // silent: same flag, no counters
        let c = Budget::new();
        let quiet = c.silent();
        quiet.plan(3);
        quiet.finish(3).unwrap();
        assert_eq!(c.progress(), (0, 0));
        c.cancel();
        assert!(quiet.is_cancelled());
        assert_eq!(quiet, c);
    }

    #[test]
    fn unlimited_never_cancels() {
        let u = Budget::unlimited();
        u.cancel();
        assert!(!u.is_cancelled());
        assert_eq!(u.progress(), (0, 0));
        assert_eq!(u, Budget::default());
    }
}
