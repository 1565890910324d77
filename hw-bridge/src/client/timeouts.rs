//! Every timeout, backoff and deadline of the client, in one parameter struct.

use std::time::Duration;

/// How long Tekkotsu's e-stop takes to let go of the joints after a release (`EStopController`'s
/// `FADE_OUT_TIME`, 400 ms; aibo-ers7.md §7): the default of
/// [`LinkTimeouts::estop_release_wait`], and of the fake robot's emulated fade.
pub const ESTOP_FADE_OUT: Duration = Duration::from_millis(400);

/// Timeouts of the PC side (defaults suit an ERS-7 on 802.11b; tests shorten them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkTimeouts {
    /// One TCP connection attempt (default: 2 s).
    pub connect_timeout: Duration,
    /// Socket read timeout, the interval at which reader threads check for shutdown and stalls
    /// (default: 50 ms).
    pub poll_interval: Duration,
    /// Socket write timeout (default: 2 s).
    pub write_timeout: Duration,
    /// Free-running: no complete camera frame (or world-state record) for this long counts as a
    /// stall; the connection is dropped and reopened (default: 3 s; frames come at 30 Hz).
    pub stall_timeout: Duration,
    /// Lockstep: how long to wait for the frame and record a step produced before asking the
    /// fake robot to send them again (default: 2 s).
    pub frame_timeout: Duration,
    /// Lockstep: how long to wait for the answer to a step request (default: 10 s).
    pub reply_timeout: Duration,
    /// How long after a connection is lost (or first tried) reconnecting may go on before the
    /// operation fails (default: 15 s).
    pub reconnect_deadline: Duration,
    /// First wait between connection attempts; it doubles up to `backoff_max` (default: 50 ms).
    pub backoff_initial: Duration,
    /// Longest wait between connection attempts (default: 1 s).
    pub backoff_max: Duration,
    /// After a `!select` that should start a server, how long to wait for its port before the
    /// next menu name is tried (default: 2 s).
    pub select_wait: Duration,
    /// How long to wait for the e-stop's `off` after `start` (default: 5 s).
    pub estop_timeout: Duration,
    /// After the e-stop reports `off`, how long bring-up waits before it returns, so that no
    /// motion command goes out earlier: Tekkotsu's e-stop lets go of the joints over 400 ms
    /// (`EStopController`'s `FADE_OUT_TIME`), and a head command that arrives inside that fade
    /// loses to the pose the e-stop froze (aibo-ers7.md §7) (default: 400 ms).
    pub estop_release_wait: Duration,
}

impl Default for LinkTimeouts {
    fn default() -> Self {
        Self {
            connect_timeout: Duration::from_secs(2),
            poll_interval: Duration::from_millis(50),
            write_timeout: Duration::from_secs(2),
            stall_timeout: Duration::from_secs(3),
            frame_timeout: Duration::from_secs(2),
            reply_timeout: Duration::from_secs(10),
            reconnect_deadline: Duration::from_secs(15),
            backoff_initial: Duration::from_millis(50),
            backoff_max: Duration::from_secs(1),
            select_wait: Duration::from_secs(2),
            estop_timeout: Duration::from_secs(5),
            estop_release_wait: ESTOP_FADE_OUT,
        }
    }
}

/// A duration in seconds with one decimal, for messages (`15.0 s`, `0.4 s`).
pub fn seconds(d: Duration) -> String {
    format!("{:.1} s", d.as_secs_f64())
}
