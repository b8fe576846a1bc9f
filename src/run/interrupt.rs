//! Ctrl-C: a flag the searches check between generations, raised by the first Ctrl-C.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The Ctrl-C flag of a process: the first Ctrl-C raises it and prints `message` on stderr; a
/// second one while the outputs are being written is ignored. Failing to install the handler
/// only means Ctrl-C ends the process at once (the last checkpoint is still resumable).
pub fn stop_flag(message: &'static str) -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || {
        if !f.swap(true, Ordering::SeqCst) {
            eprintln!("\n{message}");
        }
    });
    flag
}
