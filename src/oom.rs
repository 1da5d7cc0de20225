//! Running out of memory as a failure like the others: one line on stderr, the temporary
//! output files not yet in place removed, exit status 1 (instead of Rust's abort: a few
//! lines, exit 134 and a temporary file left behind). A program installs it with
//! `#[global_allocator] static ALLOC: tarantula::oom::ExitOnOom = tarantula::oom::ExitOnOom;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// The system allocator, which ends the process as [`out_of_memory`] says when an allocation
/// fails.
pub struct ExitOnOom;

// SAFETY: every call is passed on to `System` unchanged; a failed one does not return.
unsafe impl GlobalAlloc for ExitOnOom {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            out_of_memory(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            out_of_memory(layout.size());
        }
        p
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            out_of_memory(new_size);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as `alloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Ends the process after an allocation of `bytes` failed: clears a progress line on a
/// terminal, writes one line (built without allocating), removes the temporary output files
/// not yet in place and exits with status 1. A second failure in the same thread meanwhile
/// (removing a file with a long path allocates) exits at once; one in another thread waits for
/// the first to end the process, so that its files are removed.
pub fn out_of_memory(bytes: usize) -> ! {
    static ENDING: AtomicBool = AtomicBool::new(false);
    thread_local! {
        static HERE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
    if HERE.with(|h| h.replace(true)) {
        std::process::exit(1);
    }
    if ENDING.swap(true, Ordering::SeqCst) {
        loop {
            std::thread::sleep(std::time::Duration::from_secs(1));
        }
    }
    let mut line = [0u8; 160];
    let mut w = std::io::Cursor::new(&mut line[..]);
    let _ = writeln!(
        w,
        "tarantula: out of memory (an allocation of {bytes} bytes failed): give the command more memory or a smaller input"
    );
    let end = w.position() as usize;
    let mut err = std::io::stderr();
    if std::io::IsTerminal::is_terminal(&err) {
        let _ = err.write_all(b"\r\x1b[2K");
    }
    let _ = err.write_all(&line[..end]);
    crate::io::remove_live_files();
    std::process::exit(1);
}
