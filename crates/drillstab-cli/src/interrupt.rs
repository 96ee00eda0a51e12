//! Ctrl-C (SIGINT): long work stops cleanly and leaves no partial output file.
//!
//! A command whose library calls take a [`Budget`] asks for [`cooperative`]: the first Ctrl-C
//! then cancels that budget, the library returns `Error::Cancelled` at its next check, and
//! `main` exits with code 130 before anything is written. Commands that do not (and a second
//! Ctrl-C in any command) exit at once with code 130, after removing the temporary files of
//! writes in progress ([`crate::report::with_temp`] registers them here). Outputs are renamed
//! into place only when complete, so an interrupted run never leaves a partial file.

use drillstab::Budget;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

/// Exit code after an interrupt (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

static BUDGET: OnceLock<Budget> = OnceLock::new();
static COOPERATIVE: AtomicBool = AtomicBool::new(false);
static PRESSES: AtomicUsize = AtomicUsize::new(0);
static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The process's budget (one per run).
fn budget() -> &'static Budget {
    BUDGET.get_or_init(Budget::new)
}

/// Install the handler (once, from `main`). A failure to install leaves the default
/// behaviour (the process dies on Ctrl-C; temporary files may then remain).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        let presses = PRESSES.fetch_add(1, Ordering::SeqCst);
        if presses == 0 && COOPERATIVE.load(Ordering::SeqCst) {
            budget().cancel();
            return;
        }
        remove_temps();
        eprintln!("\nerror: interrupted");
        std::process::exit(i32::from(EXIT_INTERRUPTED));
    });
}

/// The budget to pass to the library; from now on the first Ctrl-C cancels it instead of
/// ending the process.
pub fn cooperative() -> Budget {
    COOPERATIVE.store(true, Ordering::SeqCst);
    budget().clone()
}

/// Whether Ctrl-C was pressed.
pub fn interrupted() -> bool {
    budget().is_cancelled()
}

/// Note a temporary file being written (removed if the process is interrupted).
pub fn register_temp(path: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.push(path.to_path_buf());
    }
}

/// The temporary file is renamed or removed: forget it.
pub fn forget_temp(path: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.retain(|p| p != path);
    }
}

fn remove_temps() {
    // try_lock: the handler must not wait on a thread that holds the lock
    if let Ok(t) = TEMPS.try_lock() {
        for p in t.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}
