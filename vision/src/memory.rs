//! How the process's memory allocator treats the frames' large buffers.

/// Keeps freed memory for reuse instead of giving it back to the system, on glibc: its
/// malloc maps large blocks afresh and trims freed ones away, so that every decoded frame
/// (1.3 MB at 1280 x 1024) and every full-frame threshold image would be paged in (and
/// zeroed by the kernel) again. Blocks below 32 MB then come from the heap, and the heap is
/// trimmed only beyond 256 MB free. Call it first thing in `main`, before any other thread
/// starts.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use std::ffi::c_int;
        unsafe extern "C" {
            fn mallopt(param: c_int, value: c_int) -> c_int;
        }
        // glibc's <malloc.h>
        const M_TRIM_THRESHOLD: c_int = -1;
        const M_MMAP_THRESHOLD: c_int = -3;
        // SAFETY: mallopt only sets the allocator's parameters; it is called before other
        // threads exist, and a value it refuses leaves the parameter unchanged.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 32 << 20);
            mallopt(M_TRIM_THRESHOLD, 256 << 20);
        }
    }
}
