//! Allocator settings of the `sinew` process.
//!
//! glibc's `malloc` serves blocks above its mmap threshold (128 KiB at
//! first, raised as such blocks are freed) with fresh `mmap`s, and returns
//! the top of the heap to the kernel once 128 KiB of it are free. A command
//! of this binary lives for milliseconds and allocates most of its memory
//! in blocks of that size: table columns, spline coefficients, output text.
//! Every such block was a run of fresh pages, each zeroed by the kernel on
//! its first touch, and freeing it gave the pages back only for the next
//! block to fault them in again. Keeping freed memory in the process
//! (blocks up to 32 MiB from the heap, no trimming) lets the next block
//! reuse pages already mapped: `sinew id` on the gait2392 walk (1500
//! frames) takes about 1,500 page faults instead of 2,500, and its whole
//! process 4–8 % less time on the 2-core benchmark machine (`perf stat`,
//! runs of the two builds alternated).
//!
//! The cost is that memory freed during a command is not returned to the
//! system before the process ends; the peak is unchanged.

/// Blocks up to this size come from the heap (glibc's upper limit for the
/// threshold on 64-bit systems is 32 MiB).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const MMAP_THRESHOLD_BYTES: libc::c_int = 32 * 1024 * 1024;

/// Set the allocator to keep freed memory for reuse (see the module docs).
/// Where the C library is not glibc this does nothing.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator parameters; it is called
    // before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES);
        libc::mallopt(libc::M_TRIM_THRESHOLD, libc::c_int::MAX);
    }
}
