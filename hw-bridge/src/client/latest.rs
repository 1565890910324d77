//! A single-slot queue that keeps only the newest value: what a reader thread hands to the
//! consumer, so a slow consumer never makes anything grow.

use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use super::error::LinkError;

struct State<T> {
    value: Option<Arc<T>>,
    seq: u64,
    failed: Option<LinkError>,
}

/// The newest value of a stream, with a sequence number that counts values published, and the
/// producer's failure if it gave up.
pub struct Latest<T> {
    state: Mutex<State<T>>,
    changed: Condvar,
}

impl<T> Default for Latest<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T> Latest<T> {
    /// An empty slot.
    pub fn new() -> Self {
        Self {
            state: Mutex::new(State {
                value: None,
                seq: 0,
                failed: None,
            }),
            changed: Condvar::new(),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State<T>> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Replaces the value (the previous one is dropped if nobody holds it).
    pub fn publish(&self, value: T) {
        self.publish_shared(Arc::new(value));
    }

    /// Replaces the value with one the producer keeps a handle on (no copy).
    pub fn publish_shared(&self, value: Arc<T>) {
        let mut s = self.lock();
        s.value = Some(value);
        s.seq += 1;
        self.changed.notify_all();
    }

    /// Marks the producer as failed; waiters get the error.
    pub fn fail(&self, err: LinkError) {
        let mut s = self.lock();
        s.failed = Some(err);
        self.changed.notify_all();
    }

    /// The newest value and its sequence number.
    pub fn newest(&self) -> Option<(u64, Arc<T>)> {
        let s = self.lock();
        s.value.clone().map(|v| (s.seq, v))
    }

    /// Waits up to `timeout` for a value whose sequence number is above `after` and that
    /// satisfies `accept`; `Ok(None)` when the time runs out, `Err` when the producer failed.
    pub fn wait_for(
        &self,
        after: u64,
        timeout: Duration,
        accept: impl Fn(&T) -> bool,
    ) -> Result<Option<(u64, Arc<T>)>, LinkError> {
        let deadline = Instant::now() + timeout;
        let mut s = self.lock();
        loop {
            if let Some(v) = &s.value
                && s.seq > after
                && accept(v)
            {
                return Ok(Some((s.seq, v.clone())));
            }
            if let Some(err) = &s.failed {
                return Err(err.clone());
            }
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            s = self
                .changed
                .wait_timeout(s, deadline - now)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }
}

/// A slot shared between a producer thread and a consumer.
pub(crate) type SharedLatest<T> = Arc<Latest<T>>;
