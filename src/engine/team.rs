//! A team of threads that runs one job at a time, the calling thread taking part: what the
//! threaded step needs three times a step (the kicks and drift, the pairs, the second kick), and
//! once a rebuild for the cell search, at a cost of a few hundred nanoseconds instead of the
//! tens of microseconds a thread pool's sleep and wake-up cost on a virtual machine.
//!
//! [`Team::run`] publishes the job; each member claims its own share first (member k share k;
//! the caller's is claimed before the job is published), so that the columns a member works on
//! stay in its core's cache from job to job, then any share still unclaimed, until none is left;
//! the caller then waits until every share a helper claimed is done. Share k is `job(k)`
//! whichever thread runs it, so the result does not depend on who ran what; a helper slow to
//! answer (woken from sleep, or its core taken by the host for a while) costs the step its
//! share's time, run by the caller or by another member that is free, instead of its lateness.
//! A helper waits for the next job spinning (1024 turns), then yielding its core until `SPIN`
//! (50 µs) has passed without one, then asleep until woken: the gaps between the jobs of a step
//! are shorter, so while a run steps a helper answers at once, and through a serial phase (a
//! rebuild, a row, the files) it burns no core. When the teams alive have more members than the
//! machine has cores (a sweep's runs side by side, each on several threads), no member spins: a
//! helper sleeps at once, a waiting caller yields. Jobs borrow the caller's data: `run` does not
//! return, nor unwind, before every share is claimed and every share a helper claimed is done,
//! and a helper reads the job only once it holds a share: that is what makes lending the
//! borrowed closure to the helpers sound (the `unsafe` below); callers on two threads take
//! turns.
//! The team keeps the wall time of its jobs ([`Team::seconds_in_jobs`]): the part of a step the
//! threads share, which `dem2d bench` reports beside the serial rest.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a helper spins for the next job before it yields, then sleeps: longer than the gaps
/// between the jobs of a step, shorter than a rebuild or a row (with 2 ms, a two-thread run of
/// `paper-steel` used 8.7 s of CPU against 7.9 s, in the same wall time).
const SPIN: Duration = Duration::from_micros(50);
/// How long a sleeping helper sleeps before it looks again, unless woken.
const NAP: Duration = Duration::from_millis(50);

/// Members of the teams alive in the process, callers included: one [`Seat`] each.
static MEMBERS: AtomicUsize = AtomicUsize::new(0);

/// A member's place in [`MEMBERS`], given back when the seat is dropped: a team counts exactly
/// the members it has, whether or not all of its helpers started.
struct Seat;

impl Seat {
    fn take() -> Self {
        MEMBERS.fetch_add(1, Ordering::Relaxed);
        Seat
    }
}

impl Drop for Seat {
    fn drop(&mut self) {
        MEMBERS.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Whether the teams alive have more members than the machine has cores (runs of a sweep
/// side by side, each on several threads; more threads than cores). A thread that spins then
/// holds a core another member needs: a helper waiting for a job sleeps at once, and a caller
/// waiting for its helpers yields its core at once.
fn crowded() -> bool {
    static CORES: OnceLock<usize> = OnceLock::new();
    let cores = *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    MEMBERS.load(Ordering::Relaxed) > cores
}

/// A job: share k is `job(k)`, one per member.
type Job = dyn Fn(usize) + Sync;

/// The job as the helpers see it, its lifetime erased; valid while a share of it is claimed
/// and not yet finished.
#[derive(Clone, Copy)]
struct Lent(*const Job);

// SAFETY: the pointer is only dereferenced by helpers while `Team::run`, which owns the borrow,
// waits for them; the job itself is `Sync`.
unsafe impl Send for Lent {}

struct Shared {
    /// Raised once per job.
    epoch: AtomicU64,
    /// The current job.
    job: Mutex<Option<Lent>>,
    /// For each share, the epoch of the last job in which it was claimed: share k of the job of
    /// epoch e is free while its entry is below e, and its claimer's once raised to e. Every
    /// entry reaches e before `run` returns or unwinds (its `Waiter` claims what is left), and
    /// epochs only grow, so a helper that comes late with an earlier epoch claims nothing.
    claims: Vec<Claim>,
    /// Shares of the current job that helpers have finished.
    finished: AtomicUsize,
    /// A helper's share panicked.
    panicked: AtomicBool,
    /// Helpers asleep, to be woken.
    sleeping: AtomicUsize,
    /// The team is being dropped.
    stop: AtomicBool,
}

/// The epoch in which a share was last claimed, on a cache line of its own: the members claim
/// their own shares side by side.
#[repr(align(64))]
struct Claim(AtomicU64);

/// The shares of the job of one epoch, in the order one member tries them: its own first, then
/// the next ones round, each tried once.
struct Claims<'a> {
    shared: &'a Shared,
    epoch: u64,
    own: usize,
    tried: usize,
}

impl<'a> Claims<'a> {
    fn new(shared: &'a Shared, epoch: u64, own: usize) -> Self {
        Claims {
            shared,
            epoch,
            own,
            tried: 0,
        }
    }
}

impl Iterator for Claims<'_> {
    type Item = usize;

    /// The next share in this member's order that nobody has claimed, now claimed by it; `None`
    /// once every share has been tried (when the caller's run out, every share is claimed).
    fn next(&mut self) -> Option<usize> {
        let size = self.shared.claims.len();
        while self.tried < size {
            let k = (self.own + self.tried) % size;
            self.tried += 1;
            let claim = &self.shared.claims[k].0;
            let last = claim.load(Ordering::Acquire);
            if last < self.epoch
                && claim
                    .compare_exchange(last, self.epoch, Ordering::AcqRel, Ordering::Acquire)
                    .is_ok()
            {
                return Some(k);
            }
        }
        None
    }
}

/// The calling thread and `size − 1` helpers.
pub struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
    /// Held through a job: two callers on two threads take turns instead of sharing the slot.
    turn: Mutex<()>,
    /// Nanoseconds of wall time in jobs since the clock was last cleared: from a job's
    /// publication to its last member's end.
    clock: AtomicU64,
    /// The caller's seat and each helper's, given back once the helpers are joined.
    seats: Vec<Seat>,
}

impl Team {
    /// A team of `size` members (at least 1): the caller and `size − 1` helper threads.
    pub fn new(size: usize) -> Self {
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            job: Mutex::new(None),
            claims: (0..size.max(1)).map(|_| Claim(AtomicU64::new(0))).collect(),
            finished: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            sleeping: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
        });
        let mut team = Team {
            shared,
            helpers: Vec::with_capacity(size.saturating_sub(1)),
            turn: Mutex::new(()),
            clock: AtomicU64::new(0),
            seats: vec![Seat::take()],
        };
        for member in 1..size.max(1) {
            let shared = Arc::clone(&team.shared);
            let started = std::thread::Builder::new()
                .name(format!("dem2d-team-{member}"))
                .spawn(move || help(&shared, member));
            match started {
                Ok(helper) => {
                    team.helpers.push(helper);
                    team.seats.push(Seat::take());
                }
                // Dropping the team stops and joins the helpers already started.
                Err(e) => panic!("cannot start thread {member} of {size} of the force pass: {e}"),
            }
        }
        team
    }

    /// Members, the caller included.
    pub fn size(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Seconds of wall time in jobs since the clock was last cleared (0 for a team of one).
    pub fn seconds_in_jobs(&self) -> f64 {
        self.clock.load(Ordering::Relaxed) as f64 * 1e-9
    }

    /// Starts [`Team::seconds_in_jobs`] again from 0.
    pub fn clear_clock(&self) {
        self.clock.store(0, Ordering::Relaxed);
    }

    /// Runs `job(k)` for every member k, each member claiming its own share first, then any
    /// left (the caller runs share 0, then claims what is left before it waits); returns when
    /// all are done. A panic in any share is raised here.
    pub fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        if self.helpers.is_empty() {
            job(0);
            return;
        }
        let _turn = self
            .turn
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let started = Instant::now();
        let shared = &self.shared;
        debug_assert_eq!(shared.claims.len(), self.size());
        // SAFETY: the 'static is a lie the helpers never see through: `Waiter` below, made before
        // the job is published, keeps this function from returning or unwinding before every
        // share is claimed and every share a helper claimed has finished.
        let lent: *const Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), &Job>(job) };
        *shared.job.lock().expect("the job slot") = Some(Lent(lent));
        // A panic of an earlier job, raised by then or lost with the caller's own unwinding.
        shared.panicked.store(false, Ordering::Relaxed);
        shared.finished.store(0, Ordering::Relaxed);
        let epoch = shared.epoch.load(Ordering::Relaxed) + 1;
        // The caller's own share, claimed before any helper can see the job.
        shared.claims[0].0.store(epoch, Ordering::Relaxed);
        /// Claims what is left of the job (run, or, when the caller's share unwinds, left
        /// undone) and waits for the shares the helpers claimed.
        struct Waiter<'a> {
            claims: Claims<'a>,
            mine: usize,
        }
        impl Drop for Waiter<'_> {
            fn drop(&mut self) {
                self.mine += self.claims.by_ref().count();
                let shared = self.claims.shared;
                let theirs = shared.claims.len() - self.mine;
                // Spins, then yields: with more threads than cores a helper may wait for this one.
                let limit = if crowded() { 0 } else { 1 << 12 };
                let mut spins = 0u32;
                while shared.finished.load(Ordering::Acquire) < theirs {
                    if spins < limit {
                        spins += 1;
                        std::hint::spin_loop();
                    } else {
                        std::thread::yield_now();
                    }
                }
            }
        }
        let mut waiter = Waiter {
            claims: Claims::new(shared, epoch, 0),
            mine: 1,
        };
        // SeqCst here and in `help`: a helper going to sleep either sees this job or is seen
        // asleep and woken.
        shared.epoch.store(epoch, Ordering::SeqCst);
        if shared.sleeping.load(Ordering::SeqCst) > 0 {
            for helper in &self.helpers {
                helper.thread().unpark();
            }
        }
        job(0);
        for k in waiter.claims.by_ref() {
            waiter.mine += 1;
            job(k);
        }
        drop(waiter);
        let elapsed = u64::try_from(started.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.clock.fetch_add(elapsed, Ordering::Relaxed);
        if shared.panicked.swap(false, Ordering::Relaxed) {
            panic!("a thread of the force pass panicked");
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        self.shared.epoch.fetch_add(1, Ordering::Release);
        for helper in &self.helpers {
            helper.thread().unpark();
        }
        for helper in self.helpers.drain(..) {
            let _ = helper.join();
        }
    }
}

/// Member `member`'s life: wait for a job, claim its own share and then any left, run them,
/// say so.
fn help(shared: &Shared, member: usize) {
    let mut seen = 0;
    loop {
        let idle = Instant::now();
        let (mut spins, patient) = (0u32, !crowded());
        while shared.epoch.load(Ordering::Acquire) == seen {
            if patient && spins < 1 << 10 {
                spins += 1;
                std::hint::spin_loop();
            } else if patient && idle.elapsed() < SPIN {
                std::thread::yield_now();
            } else {
                shared.sleeping.fetch_add(1, Ordering::SeqCst);
                if shared.epoch.load(Ordering::SeqCst) == seen {
                    std::thread::park_timeout(NAP);
                }
                shared.sleeping.fetch_sub(1, Ordering::SeqCst);
            }
        }
        seen = shared.epoch.load(Ordering::Acquire);
        if shared.stop.load(Ordering::Acquire) {
            return;
        }
        for k in Claims::new(shared, seen, member) {
            // A claimed share holds the job: `Team::run` waits for it before it publishes
            // another, so the slot is still this epoch's.
            let Some(Lent(job)) = *shared.job.lock().expect("the job slot") else {
                unreachable!("a job is published before its shares can be claimed");
            };
            // SAFETY: `Team::run` published this job for this epoch and waits for `finished`.
            let job = unsafe { &*job };
            if catch_unwind(AssertUnwindSafe(|| job(k))).is_err() {
                shared.panicked.store(true, Ordering::Relaxed);
            }
            shared.finished.fetch_add(1, Ordering::Release);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_share_of_every_job_runs_once_for_any_team_size() {
        for size in [1, 2, 3] {
            let team = Team::new(size);
            let mut totals = Vec::new();
            for round in 0..1000usize {
                let counts: Vec<AtomicUsize> = (0..size).map(|_| AtomicUsize::new(0)).collect();
                team.run(&|k| {
                    counts[k].fetch_add(round + k, Ordering::Relaxed);
                });
                totals.push(
                    counts
                        .iter()
                        .map(|c| c.load(Ordering::Relaxed))
                        .sum::<usize>(),
                );
            }
            let expected: Vec<usize> = (0..1000)
                .map(|round| (0..size).map(|k| round + k).sum())
                .collect();
            assert_eq!(totals, expected, "size {size}");
            assert_eq!(team.seconds_in_jobs() > 0.0, size > 1, "size {size}");
            team.clear_clock();
            assert_eq!(team.seconds_in_jobs(), 0.0);
        }
    }

    #[test]
    fn each_share_runs_once_whoever_claims_it() {
        let team = Team::new(3);
        for round in 0..200u64 {
            // Every tenth round the helpers have been idle past SPIN and sleep when the job
            // comes: the caller may claim their shares before they wake.
            if round.is_multiple_of(10) {
                std::thread::sleep(SPIN * 4);
            }
            let runs: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
            let first_share_ran_on = Mutex::new(None);
            team.run(&|k| {
                runs[k].fetch_add(1, Ordering::Relaxed);
                if k == 0 {
                    *first_share_ran_on.lock().unwrap() = Some(std::thread::current().id());
                }
                if (round + k as u64).is_multiple_of(7) {
                    std::thread::sleep(Duration::from_micros(100));
                }
            });
            let counts: Vec<usize> = runs.iter().map(|r| r.load(Ordering::Relaxed)).collect();
            assert_eq!(counts, [1, 1, 1], "round {round}");
            // The caller's own share is never a helper's.
            assert_eq!(
                first_share_ran_on.into_inner().unwrap(),
                Some(std::thread::current().id())
            );
        }
    }

    #[test]
    fn a_team_of_more_members_than_cores_is_crowded() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let team = Team::new(cores + 1);
        assert!(crowded());
        let ran = AtomicUsize::new(0);
        for _ in 0..100 {
            team.run(&|_| {
                ran.fetch_add(1, Ordering::Relaxed);
            });
        }
        assert_eq!(ran.load(Ordering::Relaxed), 100 * (cores + 1));
    }

    #[test]
    fn a_panicking_share_is_raised_by_the_caller() {
        let team = Team::new(2);
        let caught = catch_unwind(AssertUnwindSafe(|| {
            team.run(&|k| assert_ne!(k, 1, "member 1 fails"));
        }));
        assert!(caught.is_err());
        let ran = AtomicUsize::new(0);
        team.run(&|_| {
            ran.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(
            ran.load(Ordering::Relaxed),
            2,
            "the team works on after a panic"
        );
    }
}
