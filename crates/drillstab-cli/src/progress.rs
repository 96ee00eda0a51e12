//! Progress of long work on stderr, from the library's [`Budget`] counters.
//!
//! A background thread redraws one line (`chart: 42% (1234/2940)`) twice a second while the
//! work runs, only when stderr is a terminal; the line is cleared when the work ends.

use drillstab::Budget;
use std::io::{IsTerminal, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

/// Shows progress until dropped.
pub struct Progress {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Progress {
    /// Start showing `label` and the budget's progress (nothing if `show` is false or stderr
    /// is not a terminal).
    pub fn start(label: &str, budget: &Budget, show: bool) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        if !show || !std::io::stderr().is_terminal() {
            return Self { stop, thread: None };
        }
        let (label, budget, flag) = (label.to_string(), budget.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let started = std::time::Instant::now();
            let mut drawn = false;
            let mut ticks = 0u32;
            while !flag.load(Ordering::Relaxed) {
                // wake often (to end promptly), redraw every 0.5 s
                std::thread::sleep(Duration::from_millis(100));
                ticks += 1;
                if !ticks.is_multiple_of(5) {
                    continue;
                }
                let elapsed = started.elapsed().as_secs_f64();
                let (done, total) = budget.progress();
                let pct = if total > 0 {
                    format!(
                        "{:.0}% ({done}/{total})",
                        100.0 * done as f64 / total as f64
                    )
                } else {
                    "working".into()
                };
                let _ = write!(
                    std::io::stderr(),
                    "\r{label}: {pct}, {elapsed:.0} s (Ctrl-C stops)\x1b[K"
                );
                drawn = true;
            }
            if drawn {
                let _ = write!(std::io::stderr(), "\r\x1b[K");
            }
        });
        Self {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
