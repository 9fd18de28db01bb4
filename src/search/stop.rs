//! Stopping rules shared by every search: a deadline and an interrupt flag (Ctrl-C).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A cheap, cloneable stop condition.
#[derive(Clone, Debug, Default)]
pub struct Stop {
    flag: Arc<AtomicBool>,
    deadline: Option<Instant>,
}

impl Stop {
    /// A stop that never fires until [`Stop::interrupt`] is called.
    pub fn new() -> Stop {
        Stop::default()
    }
    /// The same flag with a deadline `secs` from now.
    pub fn with_deadline(&self, secs: f64) -> Stop {
        Stop { flag: self.flag.clone(), deadline: Some(Instant::now() + Duration::from_secs_f64(secs)) }
    }
    /// The same flag with a deadline after `share` of the time left to this one's deadline
    /// (no deadline if this one has none): the budget of one phase of a search.
    pub fn share(&self, share: f64) -> Stop {
        match self.deadline {
            Some(d) => self.with_deadline(share * d.saturating_duration_since(Instant::now()).as_secs_f64()),
            None => self.clone(),
        }
    }
    /// The deadline, if any.
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }
    /// Asks every holder to stop.
    pub fn interrupt(&self) {
        self.flag.store(true, Ordering::Relaxed);
    }
    /// The shared interrupt flag (for a signal handler).
    pub fn flag(&self) -> Arc<AtomicBool> {
        self.flag.clone()
    }
    /// True once interrupted or past the deadline.
    #[inline]
    pub fn done(&self) -> bool {
        self.flag.load(Ordering::Relaxed) || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
    /// True once interrupted (not counting the deadline).
    pub fn interrupted(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }
}

/// A progress bar when `show`, else a hidden one.
pub fn progress(show: bool, len: u64, what: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}
