//! Runs a computation on a short-lived thread of its own.
//!
//! The dense kernels keep large thread-local packing buffers whose destructors pin a dynamically
//! loaded library in memory until the thread that used them ends. An FMU host (FMPy loads and
//! unloads the library for every simulation) would then keep every copy of the library and its
//! buffers. Running the rare recomputations on a thread that ends at once releases both, while the
//! per-step mat-vec stays on the caller's thread. The thread is created with `pthread_create`
//! directly because `std::thread::spawn` registers a thread-local destructor (spawn hooks) on the
//! *calling* thread, which pins the library just the same. Nothing outlives the call.

use std::ffi::{c_int, c_void};
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};

type Job<'a> = Box<dyn FnOnce() + Send + 'a>;

extern "C" {
    fn pthread_create(
        thread: *mut u64,
        attr: *const c_void,
        start: extern "C" fn(*mut c_void) -> *mut c_void,
        arg: *mut c_void,
    ) -> c_int;
    fn pthread_join(thread: u64, retval: *mut *mut c_void) -> c_int;
}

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
