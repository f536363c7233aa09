//! Clean stops of `vbm run`: SIGINT (Ctrl-C) or SIGTERM (a batch system's time limit) asks the
//! run to stop at its next iteration or time step, where it writes its outputs so far with a
//! checkpoint, marked interrupted. A second signal ends the program at once.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;

/// The run's stop request, set by the signal handlers (the case runner's [`vbm_case::Interrupt`]).
pub struct Stop {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl Stop {
    /// Installs the handlers of SIGINT and SIGTERM for the rest of the program.
    pub fn install() -> std::io::Result<Stop> {
        let requested = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag as the previous signal left it.
            flag::register_conditional_shutdown(sig, exit_code(sig), Arc::clone(&requested))?;
            flag::register_usize(sig, Arc::clone(&signal), sig as usize)?;
            flag::register(sig, Arc::clone(&requested))?;
        }
        Ok(Stop { requested, signal })
    }

    /// The exit code of a run the signal stopped: 128 + the signal's number (130 for SIGINT,
    /// 143 for SIGTERM), as a shell reports a program the signal ended; none if no signal came.
    pub fn exit_code(&self) -> Option<u8> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            sig => Some(exit_code(sig as i32) as u8),
        }
    }
}

impl vbm_case::Interrupt for Stop {
    fn requested(&self) -> bool {
        self.requested.load(Ordering::SeqCst)
    }
}

/// 128 + `signal`.
fn exit_code(signal: i32) -> i32 {
    128 + signal
}
