//! Which signals end a role: SIGINT and SIGTERM set a flag that the
//! roles' loops read; the other catchable ones are absorbed.

use iceoryx2_bb_posix::signal::{FetchableSignal, SignalHandler};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the handler of SIGINT and SIGTERM, and never cleared: iceoryx2
/// keeps only the last signal seen (and clears it when asked), so a SIGHUP
/// or SIGCONT right after a SIGTERM would otherwise hide the request.
static TERMINATION: AtomicBool = AtomicBool::new(false);

fn note_termination(_: FetchableSignal) {
    TERMINATION.store(true, Ordering::Relaxed);
}

fn absorb(_: FetchableSignal) {}

/// True once SIGINT or SIGTERM arrived (after [`absorb_signals`]).
pub fn termination_requested() -> bool {
    TERMINATION.load(Ordering::Relaxed)
}

/// Makes SIGINT and SIGTERM the only signals that end the process: they
/// set a flag that [`super::wait_once`] reports, and SIGHUP and SIGALRM, which
/// would end it by default, are absorbed. iceoryx2's signal handler, which
/// this installs, already catches SIGUSR1, SIGUSR2, SIGQUIT, SIGTSTP,
/// SIGTTIN, SIGTTOU, SIGPROF, SIGVTALRM, SIGURG and SIGCONT; SIGPIPE is
/// ignored by the Rust runtime and SIGWINCH by default. SIGKILL and SIGSTOP
/// cannot be caught, and the fault signals (SIGSEGV, SIGBUS, SIGILL, SIGFPE,
/// SIGABRT) keep their default action. Idempotent.
pub fn absorb_signals() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let terminate = vec![FetchableSignal::Interrupt, FetchableSignal::Terminate];
        // The registrations last for the life of the process: their guards
        // would restore the default actions when dropped.
        if let Ok(guard) = SignalHandler::register_multiple_signals(&terminate, &note_termination) {
            std::mem::forget(guard);
        }
        let absorbed = vec![FetchableSignal::Hangup, FetchableSignal::Alarm];
        if let Ok(guard) = SignalHandler::register_multiple_signals(&absorbed, &absorb) {
            std::mem::forget(guard);
        }
    });
}
