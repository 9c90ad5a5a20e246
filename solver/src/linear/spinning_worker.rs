//! A second thread for the factorization's parallel subtree tasks that *spins* between jobs
//! (lent to the interior-point method between factorizations, see
//! [`super::LinearSolver::helper`]).
//!
//! A factorization of the jump's KKT matrix takes about a millisecond and its two subtree
//! tasks half of that each, repeated every few hundred microseconds. A thread pool that puts
//! idle threads to sleep (rayon) pays a wake-up per fork, and on this 2-vCPU virtual machine
//! a wake-up of the idle vCPU was measured at 70–400 µs — most of what the fork saves. This
//! worker instead keeps spinning for [`SpinningWorker::spawn`]'s `spin` after each job
//! (yielding to the OS now and then, so an oversubscribed machine still makes progress) and
//! only then parks, as OpenMP runtimes do with an active wait policy.
//!
//! [`SpinningWorker::join`] offers one closure to the worker, runs the other here and returns
//! only when both are done, so the closures may borrow from the caller's stack (the same
//! contract as `rayon::join` and `std::thread::scope`); the type-erased pointer that carries
//! the job across is the only `unsafe`. A job the worker has not taken by the time this
//! thread is done with its own runs here too, so a worker whose virtual CPU the host has
//! descheduled costs at most the one-thread time, not a wait for the host (the hybrid jump
//! took this path in 0 to 36 of its 942 joins per solve on one machine here). Which thread
//! runs a closure never changes what it computes.

use std::any::Any;
use std::cell::{Cell, UnsafeCell};
use std::hint::spin_loop;
use std::marker::PhantomData;
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

const IDLE: u8 = 0;
/// A job is offered; whichever thread moves `READY` on first runs it.
const READY: u8 = 1;
/// The worker took the job.
const RUNNING: u8 = 2;
const DONE: u8 = 3;
const STOP: u8 = 4;

/// Spin iterations between looks at the clock (and yields to the OS).
const SPINS_PER_CHECK: u32 = 64;

/// Workers alive in this process; at most `available_parallelism − 1` are spawned, so that
/// solves running side by side do not multiply spinning threads beyond the cores.
static LIVE_WORKERS: AtomicUsize = AtomicUsize::new(0);

/// A job borrowed from [`SpinningWorker::join`]'s stack, its lifetime erased; `join` does
/// not return (or unwind) before the worker has finished with it.
struct Job(*mut (dyn FnMut() + Send + 'static));

// SAFETY: the pointee is `Send`; the pointer is dereferenced only by the worker while the
// owning `join` call waits.
unsafe impl Send for Job {}

struct Shared {
    state: AtomicU8,
    /// Written by `join` before it publishes `READY`, taken by the worker after it reads it.
    job: UnsafeCell<Option<Job>>,
    /// A panic of the job, written by the worker before it publishes `DONE`.
    panic: UnsafeCell<Option<Box<dyn Any + Send>>>,
}

// SAFETY: `job` and `panic` are handed over through `state` with release/acquire ordering,
// so the two threads never access them at the same time.
unsafe impl Sync for Shared {}

/// The helper thread; dropping it stops and joins the thread. Not `Sync`: one job at a time,
/// so only its owner's thread may call [`SpinningWorker::join`].
pub struct SpinningWorker {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    /// Whether this worker holds one of the [`LIVE_WORKERS`] places.
    counted: bool,
    /// A `join` is in flight (a `join` from inside its `local` runs both closures here).
    busy: Cell<bool>,
    not_sync: PhantomData<Cell<()>>,
}

impl SpinningWorker {
    /// A new worker that spins for `spin` after each job before parking, or `None` when this
    /// process already runs as many workers as there are spare cores (or the thread cannot
    /// be spawned).
    pub fn spawn(spin: Duration) -> Option<SpinningWorker> {
        let spare = thread::available_parallelism().map_or(1, |n| n.get()) - 1;
        let claimed = LIVE_WORKERS.fetch_update(Ordering::AcqRel, Ordering::Acquire, |live| {
            (live < spare).then_some(live + 1)
        });
        if claimed.is_err() {
            return None;
        }
        let worker = SpinningWorker::start(spin, true);
        if worker.is_none() {
            LIVE_WORKERS.fetch_sub(1, Ordering::AcqRel);
        }
        worker
    }

    /// The worker, counted in [`LIVE_WORKERS`] if `counted` (the caller has claimed it; tests
    /// start uncounted ones so as not to depend on what other tests hold).
    pub(crate) fn start(spin: Duration, counted: bool) -> Option<SpinningWorker> {
        let shared = Arc::new(Shared {
            state: AtomicU8::new(IDLE),
            job: UnsafeCell::new(None),
            panic: UnsafeCell::new(None),
        });
        let worker_shared = Arc::clone(&shared);
        match thread::Builder::new()
            .name("spinejump-subtrees".into())
            .spawn(move || work(&worker_shared, spin))
        {
            Ok(handle) => Some(SpinningWorker {
                shared,
                thread: Some(handle),
                counted,
                busy: Cell::new(false),
                not_sync: PhantomData,
            }),
            Err(_) => None,
        }
    }

    /// Runs `local` on this thread and `remote` on the worker, or on this thread after `local`
    /// if the worker has not taken it by then; returns both results once both have finished.
    /// A panic of either is resumed here after both have finished. Called again from inside
    /// `local`, it runs both of its closures on this thread (the worker has one job at a
    /// time).
    pub fn join<RA: Send, RB>(
        &self,
        remote: impl FnOnce() -> RA + Send,
        local: impl FnOnce() -> RB,
    ) -> (RA, RB) {
        if self.busy.replace(true) {
            return (remote(), local());
        }
        let mut remote = Some(remote);
        let mut remote_result = None;
        let mut call = || {
            if let Some(f) = remote.take() {
                remote_result = Some(f());
            }
        };
        let job: *mut (dyn FnMut() + Send + '_) = &mut call;
        // SAFETY: only the lifetime is erased; the wait below outlives every use of `job`.
        let job: *mut (dyn FnMut() + Send + 'static) = unsafe { std::mem::transmute(job) };
        // SAFETY: the worker is idle (no job in flight), so nobody else touches `job`.
        unsafe { *self.shared.job.get() = Some(Job(job)) };
        self.shared.state.store(READY, Ordering::Release);
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
        let local_result = panic::catch_unwind(AssertUnwindSafe(local));
        let untaken = self
            .shared
            .state
            .compare_exchange(READY, IDLE, Ordering::AcqRel, Ordering::Acquire)
            .is_ok();
        let remote_panic = if untaken {
            // SAFETY: the worker takes the job only after moving READY to RUNNING, which can
            // no longer happen; the pointer is dropped before `call` is used here.
            unsafe { *self.shared.job.get() = None };
            panic::catch_unwind(AssertUnwindSafe(&mut call)).err()
        } else {
            let mut spins = 0u32;
            while self.shared.state.load(Ordering::Acquire) != DONE {
                spin_loop();
                spins += 1;
                if spins.is_multiple_of(SPINS_PER_CHECK) {
                    thread::yield_now();
                }
            }
            self.shared.state.store(IDLE, Ordering::Release);
            // SAFETY: the worker published DONE after its last write to `panic`.
            unsafe { (*self.shared.panic.get()).take() }
        };
        self.busy.set(false);
        if let Some(p) = remote_panic {
            panic::resume_unwind(p);
        }
        let local_result = local_result.unwrap_or_else(|p| panic::resume_unwind(p));
        match remote_result {
            Some(r) => (r, local_result),
            None => unreachable!("the remote job neither ran here nor reported DONE"),
        }
    }
}

impl Drop for SpinningWorker {
    fn drop(&mut self) {
        self.shared.state.store(STOP, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
        if self.counted {
            LIVE_WORKERS.fetch_sub(1, Ordering::AcqRel);
        }
    }
}

/// The worker's loop: run published jobs; between them spin for `spin`, then park.
fn work(shared: &Shared, spin: Duration) {
    let mut idle_since = Instant::now();
    let mut spins = 0u32;
    loop {
        match shared.state.load(Ordering::Acquire) {
            READY => {
                if shared
                    .state
                    .compare_exchange(READY, RUNNING, Ordering::AcqRel, Ordering::Acquire)
                    .is_err()
                {
                    continue; // `join` ran the job itself
                }
                // SAFETY: `join` wrote the job before publishing READY and, the job now being
                // ours, waits for DONE.
                if let Some(Job(job)) = unsafe { (*shared.job.get()).take() } {
                    // SAFETY: the pointee lives on the stack of the waiting `join`.
                    let result = panic::catch_unwind(AssertUnwindSafe(|| unsafe { (*job)() }));
                    if let Err(p) = result {
                        // SAFETY: `join` reads `panic` only after DONE.
                        unsafe { *shared.panic.get() = Some(p) };
                    }
                }
                shared.state.store(DONE, Ordering::Release);
                idle_since = Instant::now();
            }
            STOP => return,
            _ => {
                spin_loop();
                spins += 1;
                if spins.is_multiple_of(SPINS_PER_CHECK) {
                    if idle_since.elapsed() > spin {
                        // `unpark` before `park` makes `park` return at once: no lost wake-up.
                        thread::park();
                        idle_since = Instant::now();
                    } else {
                        thread::yield_now();
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both closures run, borrow the caller's data, and return their results; a second join
    /// after the worker has parked works too; a panic on the worker reaches the caller.
    #[test]
    fn join_runs_both_sides_and_forwards_panics() {
        let worker = SpinningWorker::start(Duration::from_micros(50), false).unwrap();
        let data: Vec<u64> = (0..1000).collect();
        let (a, b) = worker.join(
            || data[..500].iter().sum::<u64>(),
            || data[500..].iter().sum::<u64>(),
        );
        assert_eq!(a + b, 999 * 1000 / 2);
        thread::sleep(Duration::from_millis(5));
        let mut out = [0u64; 2];
        let (lo, hi) = out.split_at_mut(1);
        worker.join(|| lo[0] = 7, || hi[0] = 9);
        assert_eq!(out, [7, 9]);
        let caught = panic::catch_unwind(AssertUnwindSafe(|| {
            worker.join(|| panic!("remote"), || 1);
        }));
        assert!(caught.is_err());
        assert_eq!(worker.join(|| 2, || 3), (2, 3));
        // A join from inside `local` runs its closures here, and the outer one completes.
        let ((a, (b, c)), d) = (
            worker.join(|| 4, || worker.join(|| 5, || 6)),
            worker.join(|| 7, || 8),
        );
        assert_eq!((a, b, c, d), (4, 5, 6, (7, 8)));
    }

    /// A job the worker never takes (here: there is no thread behind it, as if the host never
    /// ran it) is run by `join` itself once its own closure is done, panics included, and the
    /// worker is ready for the next join. Run on a thread of its own with a time limit: a
    /// `join` that waited for the worker instead would hang, and the test fails then instead
    /// of hanging with it.
    #[test]
    fn a_job_the_worker_does_not_take_runs_here() {
        let (done, finished) = std::sync::mpsc::channel();
        thread::spawn(move || {
            let worker = SpinningWorker {
                shared: Arc::new(Shared {
                    state: AtomicU8::new(IDLE),
                    job: UnsafeCell::new(None),
                    panic: UnsafeCell::new(None),
                }),
                thread: None,
                counted: false,
                busy: Cell::new(false),
                not_sync: PhantomData,
            };
            let here = thread::current().id();
            let (remote_thread, local_thread) =
                worker.join(|| thread::current().id(), || thread::current().id());
            let caught = panic::catch_unwind(AssertUnwindSafe(|| {
                worker.join(|| panic!("remote"), || 1);
            }));
            let after = worker.join(|| 2, || 3);
            let _ = done.send((
                remote_thread == here && local_thread == here,
                caught.is_err(),
                after,
            ));
        });
        let outcome = finished
            .recv_timeout(Duration::from_secs(20))
            .expect("join waited for a worker that has no thread instead of running its job");
        assert_eq!(outcome, (true, true, (2, 3)));
    }
}
