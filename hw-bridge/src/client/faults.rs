//! A bounded log of what went wrong on the link and was recovered from (or not yet).

use std::collections::VecDeque;
use std::fmt;
use std::sync::{Arc, Mutex};

/// Faults kept before the oldest are dropped.
const MAX_FAULTS: usize = 64;

/// One fault: which server, what happened.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkFault {
    /// The server (`"camera"`, `"walk"`, …).
    pub server: &'static str,
    /// What happened, in words (with byte offsets where the protocol was broken).
    pub what: String,
}

impl fmt::Display for LinkFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let prefix = format!("{} server", self.server);
        if self.what.starts_with(&prefix) {
            write!(f, "{}", self.what)
        } else {
            write!(f, "{prefix}: {}", self.what)
        }
    }
}

/// A shared, bounded fault log: at most 64 faults are kept, and a count of those dropped.
#[derive(Debug, Clone, Default)]
pub struct FaultLog {
    inner: Arc<Mutex<(VecDeque<LinkFault>, u64)>>,
}

impl FaultLog {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records a fault.
    pub fn push(&self, server: &'static str, what: impl Into<String>) {
        let mut guard = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        let (faults, dropped) = &mut *guard;
        if faults.len() == MAX_FAULTS {
            faults.pop_front();
            *dropped += 1;
        }
        faults.push_back(LinkFault {
            server,
            what: what.into(),
        });
    }

    /// Takes the faults recorded since the last call, and how many were dropped meanwhile.
    pub fn take(&self) -> (Vec<LinkFault>, u64) {
        let mut guard = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        let (faults, dropped) = &mut *guard;
        let out = faults.drain(..).collect();
        (out, std::mem::take(dropped))
    }
}
