//! SIGINT, SIGTERM and SIGHUP stop `fm` without leaving a half-written file:
//! the handler removes the temporary files of atomic writes in progress
//! (`fm_mesh::io::abandon_pending_writes`) and then lets the signal end the
//! process as it would have (so the parent sees "killed by SIGTERM").
//! Result files are renamed into place only when complete, so the output
//! folder holds either no result file of this run or complete ones.
//!
//! Why by hand: a signal handler may only do async-signal-safe work, so it
//! just writes the signal number into a pipe (the classic self-pipe trick);
//! an ordinary thread reads it and does the clean-up. That needs four libc
//! functions (`signal`, `write`, `raise`, and the socket pair std already
//! gives), declared below, instead of a dependency (`signal-hook` or
//! `ctrlc`) for the same twenty lines. On non-Unix platforms it does
//! nothing (Ctrl-C there still leaves no partial *result* file, only
//! possibly a hidden `.NAME.PID.N.tmp` next to it).

/// Install the handlers (once, at start-up).
pub fn install() {
    #[cfg(unix)]
    unix::install();
}

#[cfg(unix)]
mod unix {
    use std::io::Read;
    use std::os::fd::IntoRawFd;
    use std::os::raw::c_int;
    use std::os::unix::net::UnixStream;
    use std::sync::atomic::{AtomicI32, Ordering};

    // The same numbers on Linux, the BSDs and macOS.
    const SIGHUP: c_int = 1;
    const SIGINT: c_int = 2;
    const SIGTERM: c_int = 15;
    const SIG_DFL: usize = 0;
    const SIG_ERR: usize = usize::MAX;

    extern "C" {
        fn signal(signum: c_int, handler: usize) -> usize;
        fn write(fd: c_int, buf: *const u8, count: usize) -> isize;
        fn raise(signum: c_int) -> c_int;
    }

    /// The write end of the pipe, -1 until installed.
    static PIPE: AtomicI32 = AtomicI32::new(-1);

    extern "C" fn on_signal(signum: c_int) {
        let byte = signum as u8;
        let fd = PIPE.load(Ordering::Relaxed);
        if fd >= 0 {
            // SAFETY: write(2) is async-signal-safe; the buffer is one valid
            // byte. A full pipe (a second signal) just drops the byte.
            unsafe {
                write(fd, &byte, 1);
            }
        }
    }

    pub(super) fn install() {
        let Ok((mut reader, writer)) = UnixStream::pair() else {
            return;
        };
        let _ = writer.set_nonblocking(true);
        PIPE.store(writer.into_raw_fd(), Ordering::Relaxed);
        let watcher = std::thread::Builder::new()
            .name("fm-signals".into())
            .spawn(move || {
                let mut byte = [0u8];
                if reader.read_exact(&mut byte).is_err() {
                    return;
                }
                let signum = c_int::from(byte[0]);
                fm_mesh::io::abandon_pending_writes();
                // SAFETY: restoring the default action and raising the
                // signal again ends the process the way the signal meant to.
                unsafe {
                    signal(signum, SIG_DFL);
                    raise(signum);
                }
                std::process::exit(128 + signum);
            });
        if watcher.is_err() {
            return;
        }
        for signum in [SIGHUP, SIGINT, SIGTERM] {
            // SAFETY: `on_signal` only loads an atomic and calls write(2).
            let previous = unsafe { signal(signum, on_signal as extern "C" fn(c_int) as usize) };
            if previous == SIG_ERR {
                eprintln!("fm: warning: could not install the handler of signal {signum}");
            }
        }
    }
}
