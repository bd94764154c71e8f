//! Runtime control of a batch run: the signals batch systems send before the wall-time limit
//! (SIGTERM, SIGUSR1), a wall-clock limit of the run's own (`time.wall_limit`), and a message
//! file in the output folder (`DIR/msg`, as in Piernik) with the commands `stop`, `dump` and
//! `hdf`.
//!
//! Each rank notes what it saw ([`Control::local`]); the driver reduces the notes with the
//! step's time-step agreement, so every rank acts on the same step.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Why a run is asked to stop early, in the order of precedence of the reduction (largest
/// wins).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum StopReason {
    /// `stop` in the message file.
    StopFile = 1,
    /// The wall-clock limit would be passed before the next step and checkpoint are done.
    WallLimit = 2,
    /// SIGUSR1.
    Sigusr1 = 3,
    /// SIGTERM.
    Sigterm = 4,
}

impl StopReason {
    /// The reason of a reduced code (0: none).
    pub fn from_code(c: f64) -> Option<StopReason> {
        match c as u32 {
            1 => Some(StopReason::StopFile),
            2 => Some(StopReason::WallLimit),
            3 => Some(StopReason::Sigusr1),
            4 => Some(StopReason::Sigterm),
            _ => None,
        }
    }

    /// The summary's `stop` value.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::StopFile => "stop_file",
            StopReason::WallLimit => "wall_limit",
            StopReason::Sigusr1 => "SIGUSR1",
            StopReason::Sigterm => "SIGTERM",
        }
    }
}

/// What one rank asks for at the end of a step; reduced with max over ranks.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Request {
    /// [`StopReason`] code, 0 for none.
    pub stop: f64,
    /// 1 to write a checkpoint now (`dump`).
    pub dump: f64,
    /// 1 to write an output now (`hdf`).
    pub hdf: f64,
}

impl Request {
    /// As the words of the reduction.
    pub fn words(&self) -> [f64; 3] {
        [self.stop, self.dump, self.hdf]
    }

    /// From the reduced words.
    pub fn from_words(w: &[f64]) -> Request {
        Request {
            stop: w[0],
            dump: w[1],
            hdf: w[2],
        }
    }
}

/// The run's control inputs on one rank.
pub struct Control {
    signal: Arc<AtomicUsize>,
    started: Instant,
    wall_limit: Option<f64>,
    /// The message file (rank 0 reads it; None on the other ranks).
    msg: Option<PathBuf>,
}

use signal_hook::consts::{SIGTERM, SIGUSR1};

impl Control {
    /// Installs the handlers of SIGTERM and SIGUSR1 (they only set a flag) and notes the
    /// limit. `started` is when the process started (the wall limit counts from there);
    /// `msg` is the message file, given on rank 0 only.
    pub fn new(started: Instant, wall_limit: Option<f64>, msg: Option<PathBuf>) -> Control {
        let signal = Arc::new(AtomicUsize::new(0));
        for (sig, code) in [(SIGTERM, StopReason::Sigterm), (SIGUSR1, StopReason::Sigusr1)] {
            // A failure to install leaves the default action (the run is killed): warn.
            if let Err(e) = signal_hook::flag::register_usize(sig, Arc::clone(&signal), code as usize) {
                log::warn!("cannot handle signal {sig}: {e}; it will kill the run without a checkpoint");
            }
        }
        Control {
            signal,
            started,
            wall_limit,
            msg,
        }
    }

    /// Seconds since the process started.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// This rank's request after a step. `margin` is the wall time the run needs to finish
    /// the next step and write a checkpoint: the wall limit stops the run when less than that
    /// is left.
    pub fn local(&self, margin: f64) -> Request {
        let mut r = Request {
            stop: self.signal.load(Ordering::Relaxed) as f64,
            ..Default::default()
        };
        if let Some(lim) = self.wall_limit {
            if self.elapsed() + margin >= lim {
                r.stop = r.stop.max(StopReason::WallLimit as u32 as f64);
            }
        }
        if let Some(path) = &self.msg {
            if let Ok(text) = std::fs::read_to_string(path) {
                let _ = std::fs::remove_file(path);
                for word in text.split_whitespace() {
                    match word {
                        "stop" => r.stop = r.stop.max(StopReason::StopFile as u32 as f64),
                        "dump" => r.dump = 1.0,
                        "hdf" => r.hdf = 1.0,
                        other => log::warn!(
                            "{}: unknown command '{other}' ignored (known: stop, dump, hdf)",
                            path.display()
                        ),
                    }
                }
            }
        }
        r
    }
}
