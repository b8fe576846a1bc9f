//! Ctrl-C: a flag the searches check between generations, raised by the first Ctrl-C.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// The Ctrl-C flag of a process: the first Ctrl-C raises it and prints `message` on stderr; a
/// second one while the outputs are being written is ignored. Failing to install the handler
/// only means Ctrl-C ends the process at once (the last checkpoint is still resumable).
///
/// A process has one handler (the `ctrlc` crate installs it once): the flag is the process's,
/// and each call lowers it and sets the message, so that a process that runs several searches one
/// after the other (the Python module) stops the one that is running, with its message.
pub fn stop_flag(message: &'static str) -> Arc<AtomicBool> {
    static FLAG: OnceLock<(Arc<AtomicBool>, Mutex<&'static str>)> = OnceLock::new();
    let (flag, msg) = FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        let _ = ctrlc::set_handler(move || {
            if let Some((_, m)) = FLAG.get() {
                if !f.swap(true, Ordering::SeqCst) {
                    let m = *m.lock().unwrap_or_else(|e| e.into_inner());
                    eprintln!("\n{m}");
                }
            }
        });
        (flag, Mutex::new(message))
    });
    *msg.lock().unwrap_or_else(|e| e.into_inner()) = message;
    flag.store(false, Ordering::SeqCst);
    flag.clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_flag_per_process_lowered_by_each_run() {
        let a = stop_flag("first run");
        a.store(true, Ordering::SeqCst);
        let b = stop_flag("second run");
        assert!(Arc::ptr_eq(&a, &b));
        assert!(!a.load(Ordering::SeqCst));
    }
}
