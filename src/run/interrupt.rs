//! Ctrl-C: a flag the searches check between generations, and the batch and robustness loops
//! between designs, raised by the first Ctrl-C.
//!
//! Who raises it depends on the host. On the command line, the first run of the process installs
//! a handler (the `ctrlc` crate) for SIGINT and SIGTERM. A host with its own signal handling, the
//! Python module, calls [`host_delivers_interrupts`] once instead: no handler is ever installed,
//! so the host's own (Python's, which turns SIGINT into `KeyboardInterrupt`) stays in place, and
//! the host raises the flag with [`raise_stop`] when its interrupt arrives.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// Whether the host delivers interrupts itself ([`host_delivers_interrupts`]).
static HOST_DELIVERS: AtomicBool = AtomicBool::new(false);

/// The process's flag and the message its first raise prints.
fn process() -> &'static (Arc<AtomicBool>, Mutex<&'static str>) {
    static FLAG: OnceLock<(Arc<AtomicBool>, Mutex<&'static str>)> = OnceLock::new();
    FLAG.get_or_init(|| (Arc::new(AtomicBool::new(false)), Mutex::new("")))
}

/// The host delivers interrupts: [`stop_flag`] never installs a signal handler in this process,
/// and the host calls [`raise_stop`] on its interrupt. Call it before the first run.
pub fn host_delivers_interrupts() {
    HOST_DELIVERS.store(true, Ordering::SeqCst);
}

/// Raise the process's flag: the running search stops at its next generation (with its
/// checkpoint), a batch or robustness study at its next design. The first raise after a run
/// began prints the run's message on stderr; later ones are silent.
pub fn raise_stop() {
    let (flag, msg) = process();
    if !flag.swap(true, Ordering::SeqCst) {
        let m = *msg.lock().unwrap_or_else(|e| e.into_inner());
        if !m.is_empty() {
            eprintln!("\n{m}");
        }
    }
}

/// The process's flag, as it stands (not lowered): what a batch or robustness study a host
/// runs checks between designs.
pub fn process_flag() -> Arc<AtomicBool> {
    process().0.clone()
}

/// Lower the process's flag (and forget the last run's message) before a host's call, so that
/// an interrupt of an earlier call neither stops this one nor speaks for it.
pub fn lower() {
    let (flag, msg) = process();
    *msg.lock().unwrap_or_else(|e| e.into_inner()) = "";
    flag.store(false, Ordering::SeqCst);
}

/// The Ctrl-C flag of a run: the first Ctrl-C raises it and prints `message` on stderr; a
/// second one while the outputs are being written is ignored. Failing to install the handler
/// only means Ctrl-C ends the process at once (the last checkpoint is still resumable).
///
/// A process has one flag (the `ctrlc` crate installs its handler once): each call lowers it and
/// sets the message, so that a process that runs several searches one after the other stops the
/// one that is running, with its message. Under [`host_delivers_interrupts`] no handler is
/// installed; the host raises the flag.
pub fn stop_flag(message: &'static str) -> Arc<AtomicBool> {
    static HANDLER: OnceLock<()> = OnceLock::new();
    if !HOST_DELIVERS.load(Ordering::SeqCst) {
        HANDLER.get_or_init(|| {
            let _ = ctrlc::set_handler(raise_stop);
        });
    }
    let (flag, msg) = process();
    *msg.lock().unwrap_or_else(|e| e.into_inner()) = message;
    flag.store(false, Ordering::SeqCst);
    flag.clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_flag_per_process_lowered_by_each_run_and_raised_by_the_host() {
        let a = stop_flag("first run");
        a.store(true, Ordering::SeqCst);
        let b = stop_flag("second run");
        assert!(Arc::ptr_eq(&a, &b));
        assert!(!a.load(Ordering::SeqCst));
        raise_stop();
        assert!(process_flag().load(Ordering::SeqCst));
        lower();
        assert!(!b.load(Ordering::SeqCst));
    }
}
