//! Stopping rules shared by every search: a deadline, an interrupt flag (Ctrl-C), and a goal
//! flag that a search raises once it has what it came for (ILS at its target cost).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A cheap, cloneable stop condition.
#[derive(Clone, Debug, Default)]
pub struct Stop {
    flag: Arc<AtomicBool>,
    goal: Option<Arc<AtomicBool>>,
    deadline: Option<Instant>,
}

impl Stop {
    /// A stop that never fires until [`Stop::interrupt`] is called.
    pub fn new() -> Stop {
        Stop::default()
    }
    /// The same flag with a deadline `secs` from now.
    pub fn with_deadline(&self, secs: f64) -> Stop {
        Stop { deadline: Some(Instant::now() + Duration::from_secs_f64(secs)), ..self.clone() }
    }
    /// The same flag with a deadline after `share` of the time left to this one's deadline
    /// (no deadline if this one has none): the budget of one phase of a search.
    pub fn share(&self, share: f64) -> Stop {
        match self.deadline {
            Some(d) => self.with_deadline(share * d.saturating_duration_since(Instant::now()).as_secs_f64()),
            None => self.clone(),
        }
    }
    /// The same stop with a fresh goal flag of its own, shared by every clone made from it
    /// (and by its shares), raised by [`Stop::reach_goal`]: one search's runs stop together.
    pub fn with_goal(&self) -> Stop {
        Stop { goal: Some(Arc::new(AtomicBool::new(false))), ..self.clone() }
    }
    /// Raises the goal flag (nothing without one): every holder is done.
    pub fn reach_goal(&self) {
        if let Some(g) = &self.goal {
            g.store(true, Ordering::Relaxed);
        }
    }
    /// True once the goal flag is raised.
    #[inline]
    pub fn goal_reached(&self) -> bool {
        self.goal.as_ref().is_some_and(|g| g.load(Ordering::Relaxed))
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
    /// True once interrupted, past the deadline, or the goal reached.
    #[inline]
    pub fn done(&self) -> bool {
        self.flag.load(Ordering::Relaxed) || self.goal_reached() || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
    /// A stop with this one's interrupt flag and neither its deadline nor its goal: for a
    /// new piece of work (the next method of a comparison) that Ctrl-C must still stop.
    pub fn fresh(&self) -> Stop {
        Stop { flag: self.flag.clone(), goal: None, deadline: None }
    }
    /// True once interrupted (not counting the deadline or the goal).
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

/// A spinner when `show`, else a hidden one, for work bounded by a deadline `secs` away: its
/// elapsed time redraws by itself (a bar over runs or chunks would stand still until the
/// deadline, or, for sampling's open-ended chunk count, show no progress at all).
pub fn progress_until(show: bool, secs: f64, what: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new_spinner();
    pb.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg} [{elapsed_precise}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    pb.set_message(format!("{what} (time limit {secs:.1} s)"));
    pb.enable_steady_tick(Duration::from_millis(200));
    pb
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The goal flag stops every clone and share made after `with_goal`, not the stop it came
    /// from nor a later `with_goal`, and does not count as an interrupt.
    #[test]
    fn goal_stops_its_own_clones_only() {
        let base = Stop::new();
        let a = base.with_goal();
        let (b, c) = (a.clone(), a.with_deadline(3600.0).share(0.5));
        assert!(!b.done() && !c.done());
        c.reach_goal();
        assert!(a.done() && b.done() && c.done() && a.goal_reached());
        assert!(!base.done() && !base.with_goal().done());
        assert!(!a.interrupted());
        base.reach_goal();
        assert!(!base.done() && !base.goal_reached());
        base.interrupt();
        assert!(a.interrupted() && base.done());
    }

    /// A fresh stop keeps the interrupt flag and drops the deadline and the goal.
    #[test]
    fn fresh_keeps_only_the_interrupt() {
        let base = Stop::new();
        let a = base.with_goal().with_deadline(0.0);
        a.reach_goal();
        assert!(a.done());
        let f = a.fresh();
        assert!(!f.done() && f.deadline().is_none() && !f.goal_reached());
        base.interrupt();
        assert!(f.done() && f.interrupted());
    }
}
