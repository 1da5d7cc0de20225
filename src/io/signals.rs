//! Terminating signals: the outputs being written are removed, and no progress bar is drawn
//! once one has come.

use super::*;

/// Installs (once) what Ctrl-C (SIGINT), SIGTERM, a closed terminal or dropped ssh session
/// (SIGHUP) and SIGQUIT do: remove the temporary output files not yet in place, clear a
/// progress line on a terminal, and exit with 128 + the signal number (130, 143, 129, 131), as
/// a shell reports a process killed by it. A signal ignored when the program started (`nohup`,
/// a background job of a script) stays ignored. Output files and progress bars install it; a
/// program may call it at its start.
pub fn handle_interrupts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    #[cfg(unix)]
    ONCE.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
        let wanted: Vec<i32> = [SIGINT, SIGTERM, SIGHUP, SIGQUIT]
            .into_iter()
            .filter(|&s| !ignored(s))
            .collect();
        for &s in &wanted {
            // set in the signal handler itself, before the thread below wakes
            let _ = signal_hook::flag::register(s, signalled().clone());
        }
        let Ok(mut signals) = signal_hook::iterator::Signals::new(wanted) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                for p in live().iter() {
                    let _ = std::fs::remove_file(p);
                }
                use std::io::IsTerminal;
                if std::io::stderr().is_terminal() {
                    eprint!("\r\x1b[2K");
                }
                // at once: an exit that flushes could wait on a full pipe while the main
                // thread goes on drawing its progress bar over the cleared line
                // SAFETY: _exit ends the process without running anything more of it.
                unsafe { libc::_exit(128 + signal) }
            }
        });
    });
}

/// Set the moment a terminating signal arrives: from then on no progress bar draws (the main
/// thread may go on a little while the process ends, and must not redraw the cleared line).
pub(super) fn signalled() -> &'static std::sync::Arc<std::sync::atomic::AtomicBool> {
    static FLAG: std::sync::OnceLock<std::sync::Arc<std::sync::atomic::AtomicBool>> =
        std::sync::OnceLock::new();
    FLAG.get_or_init(Default::default)
}

/// The terminal a progress bar draws on, silent once a terminating signal has arrived.
#[derive(Debug)]
pub(super) struct UntilSignalled(pub(super) console::Term);

impl UntilSignalled {
    fn draw(&self, f: impl FnOnce(&console::Term) -> std::io::Result<()>) -> std::io::Result<()> {
        if signalled().load(std::sync::atomic::Ordering::SeqCst) {
            Ok(())
        } else {
            f(&self.0)
        }
    }
}

impl indicatif::TermLike for UntilSignalled {
    fn width(&self) -> u16 {
        self.0.size().1
    }
    fn height(&self) -> u16 {
        self.0.size().0
    }
    fn move_cursor_up(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_up(n))
    }
    fn move_cursor_down(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_down(n))
    }
    fn move_cursor_right(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_right(n))
    }
    fn move_cursor_left(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_left(n))
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.draw(|t| t.write_line(s))
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        self.draw(|t| t.write_str(s))
    }
    fn clear_line(&self) -> std::io::Result<()> {
        self.draw(|t| t.clear_line())
    }
    fn flush(&self) -> std::io::Result<()> {
        self.draw(|t| t.flush())
    }
}

/// True when `signal` is ignored (`SIG_IGN`), as `nohup` leaves SIGHUP for the program it runs.
#[cfg(unix)]
pub(super) fn ignored(signal: i32) -> bool {
    // SAFETY: a null new action only reads the current one into `old`, a plain C struct.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(signal, std::ptr::null(), &mut old) == 0
            && old.sa_sigaction == libc::SIG_IGN
    }
}
