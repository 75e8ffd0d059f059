//! Runs a computation on a short-lived thread of its own.
//!
//! The dense kernels keep large thread-local packing buffers whose destructors pin a dynamically
//! loaded library in memory until the thread that used them ends. An FMU host (FMPy loads and
//! unloads the library for every simulation) would then keep every copy of the library and its
//! buffers. Running the rare recomputations on a thread that ends at once releases both, while the
//! per-step mat-vec stays on the caller's thread. The thread is created with `pthread_create`
//! directly because `std::thread::spawn` registers a thread-local destructor (spawn hooks) on the
//! *calling* thread, which pins the library just the same. Nothing outlives the call.
//!
//! [`Background`] runs a longer computation the same way while its caller goes on, and waits
//! for it when it is taken or dropped.

use std::ffi::{c_int, c_void};
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::{Arc, Mutex, PoisonError};

type Job<'a> = Box<dyn FnOnce() + Send + 'a>;

extern "C" {
    fn pthread_create(
        thread: *mut u64,
        attr: *const c_void,
        start: extern "C" fn(*mut c_void) -> *mut c_void,
        arg: *mut c_void,
    ) -> c_int;
    fn pthread_join(thread: u64, retval: *mut *mut c_void) -> c_int;
    fn sched_setscheduler(pid: c_int, policy: c_int, param: *const SchedParam) -> c_int;
    fn sched_getcpu() -> c_int;
    fn sched_getaffinity(pid: c_int, size: usize, mask: *mut u64) -> c_int;
    fn sched_setaffinity(pid: c_int, size: usize, mask: *const u64) -> c_int;
}

/// Words of a `cpu_set_t` (1024 CPUs).
const CPU_SET_WORDS: usize = 16;

/// Moves the calling thread off CPU `cpu` when it may run elsewhere, then allows it every CPU
/// again (it stays where it moved). A new thread starts on its creator's CPU and, busy, would
/// share it with the creator until the load balancer moves it: the caller's steps lost one
/// scheduler slice (4.1–4.4 ms) a few steps after every start, with any busy worker.
fn move_off(cpu: c_int) {
    let size = CPU_SET_WORDS * 8;
    let mut allowed = [0u64; CPU_SET_WORDS];
    // SAFETY: the masks are `size` bytes; pid 0 is the calling thread.
    if cpu < 0 || unsafe { sched_getaffinity(0, size, allowed.as_mut_ptr()) } != 0 {
        return;
    }
    let (word, bit) = (cpu as usize / 64, cpu as usize % 64);
    let mut elsewhere = allowed;
    if let Some(w) = elsewhere.get_mut(word) {
        *w &= !(1u64 << bit);
    }
    if elsewhere.iter().all(|&w| w == 0) {
        return;
    }
    // SAFETY: as above.
    unsafe {
        sched_setaffinity(0, size, elsewhere.as_ptr());
        sched_setaffinity(0, size, allowed.as_ptr());
    }
}

/// `struct sched_param`.
#[repr(C)]
struct SchedParam {
    sched_priority: c_int,
}

/// Linux's scheduling policy for work that runs only where a CPU would otherwise idle.
const SCHED_IDLE: c_int = 5;

extern "C" fn trampoline(arg: *mut c_void) -> *mut c_void {
    // SAFETY: `arg` is the `Box<Job>` leaked by `isolated`, taken back exactly once.
    let job = unsafe { Box::from_raw(arg as *mut Job<'_>) };
    (*job)();
    std::ptr::null_mut()
}

/// Runs `f` on a fresh thread and returns its result (a panic is resumed on the caller).
/// Falls back to running `f` on the caller's thread when no thread can be created.
pub fn isolated<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    let mut out: Option<std::thread::Result<T>> = None;
    let slot = &mut out;
    let job: Job<'_> = Box::new(move || *slot = Some(catch_unwind(AssertUnwindSafe(f))));
    let arg = Box::into_raw(Box::new(job));
    let mut tid = 0u64;
    // SAFETY: `trampoline` takes ownership of `arg`; the thread is joined before `out` is read,
    // so the borrow inside the job does not outlive this frame.
    let created = unsafe { pthread_create(&mut tid, std::ptr::null(), trampoline, arg as *mut c_void) } == 0;
    if created {
        // SAFETY: `tid` is a joinable thread created above.
        unsafe { pthread_join(tid, std::ptr::null_mut()) };
    } else {
        // SAFETY: the thread was not created, so `arg` is still ours.
        let job = unsafe { Box::from_raw(arg) };
        (*job)();
    }
    match out {
        Some(Ok(v)) => v,
        Some(Err(panic)) => resume_unwind(panic),
        None => unreachable!("the job always stores its result"),
    }
}

/// A computation running on a thread of its own (created as in [`isolated`]), whose result is
/// taken later with [`Background::join`]. The thread leaves its creator's CPU at once
/// ([`move_off`]) and runs under `SCHED_IDLE`, so that a system task that wakes preempts it
/// rather than the caller. Dropping it waits for the thread, so that nothing
/// outlives its owner (an FMU instance freed while it runs, a library about to be unloaded).
pub struct Background<T: Send + 'static> {
    /// The thread, until joined; None when it ran on the caller's thread at the start.
    thread: Option<u64>,
    slot: Arc<Mutex<Option<std::thread::Result<T>>>>,
}

impl<T: Send + 'static> Background<T> {
    /// Starts `f` on a fresh thread (on the caller's thread, at once, when none can be created).
    pub fn spawn(f: impl FnOnce() -> T + Send + 'static) -> Background<T> {
        let slot = Arc::new(Mutex::new(None));
        let out = Arc::clone(&slot);
        // SAFETY: a plain query.
        let caller_cpu = unsafe { sched_getcpu() };
        let job: Job<'static> = Box::new(move || {
            move_off(caller_cpu);
            // SAFETY: a plain call for the running thread (pid 0); a refusal leaves its policy.
            unsafe { sched_setscheduler(0, SCHED_IDLE, &SchedParam { sched_priority: 0 }) };
            let result = catch_unwind(AssertUnwindSafe(f));
            *out.lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
        });
        let arg = Box::into_raw(Box::new(job));
        let mut tid = 0u64;
        // SAFETY: `trampoline` takes ownership of `arg`; the job owns everything it uses.
        let created =
            unsafe { pthread_create(&mut tid, std::ptr::null(), trampoline, arg as *mut c_void) } == 0;
        if !created {
            // SAFETY: the thread was not created, so `arg` is still ours.
            let job = unsafe { Box::from_raw(arg) };
            (*job)();
        }
        Background {
            thread: created.then_some(tid),
            slot,
        }
    }

    /// Whether the result is ready (a [`Background::join`] would not wait).
    pub fn is_finished(&self) -> bool {
        self.slot.lock().unwrap_or_else(PoisonError::into_inner).is_some()
    }

    /// Waits for the computation and returns its result (Err with the payload of a panic).
    pub fn join(mut self) -> std::thread::Result<T> {
        self.wait();
        let taken = self.slot.lock().unwrap_or_else(PoisonError::into_inner).take();
        taken.unwrap_or_else(|| Err(Box::new("the background computation left no result")))
    }

    fn wait(&mut self) {
        if let Some(tid) = self.thread.take() {
            // SAFETY: `tid` is a joinable thread of `spawn`, joined once (taken here).
            unsafe { pthread_join(tid, std::ptr::null_mut()) };
        }
    }
}

impl<T: Send + 'static> Drop for Background<T> {
    fn drop(&mut self) {
        self.wait();
    }
}

impl<T: Send + 'static> std::fmt::Debug for Background<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Background")
            .field("finished", &self.is_finished())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn a_background_result_is_joined_and_a_panic_comes_back_as_an_error() {
        let job = Background::spawn(|| (1..=10).sum::<u32>());
        assert_eq!(job.join().ok(), Some(55));
        let panicking = Background::spawn(|| -> u32 { panic!("deliberate") });
        assert!(panicking.join().is_err());
    }

    #[test]
    fn dropping_a_background_job_waits_for_it() {
        let done = Arc::new(AtomicUsize::new(0));
        let seen = Arc::clone(&done);
        let job = Background::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(50));
            seen.fetch_add(1, Ordering::SeqCst);
        });
        drop(job);
        assert_eq!(
            done.load(Ordering::SeqCst),
            1,
            "the thread ended before the drop returned"
        );
    }
}
