//! Newest-request-wins bookkeeping: one slot per (client, channel) holding the sequence
//! number of the newest request and the [`Budget`] of its computation.
//!
//! A request with sequence number `s` starts by [`Slots::begin`]: a request not newer than the
//! slot's is refused at once (stale), otherwise the previous computation's budget is cancelled
//! and `s` takes the slot. When the computation ends, [`Slots::finish`] says whether `s` is
//! still the newest; only then is its result answered (else the answer is "superseded"), so
//! the server never answers a result for parameters the page has already moved away from.

use drillstab::budget::Budget;
use std::collections::HashMap;
use std::sync::Mutex;

/// Most clients (browser tabs) tracked at once; the least recently used slot is dropped
/// beyond it, so memory stays bounded whatever the clients send.
pub const MAX_CLIENTS: usize = 64;

/// Longest client id (bytes).
pub const MAX_CLIENT_ID: usize = 64;

/// The kind of work a slot holds: each channel cancels only its own kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// The RPM × WOB map.
    Map,
    /// The operating point: verdict, margins, roots.
    Point,
    /// The simulation panel.
    Simulate,
    /// The nonlinear envelope (on demand).
    Envelope,
}

#[derive(Debug)]
struct Slot {
    seq: u64,
    /// The running computation's budget (`None` when it has finished).
    running: Option<Budget>,
    touched: u64,
}

/// The slots by (client, channel), and a clock for least-recently-used eviction.
type SlotMap = (HashMap<(String, Channel), Slot>, u64);

/// The slots of all clients (shared by the handlers).
#[derive(Debug, Default)]
pub struct Slots {
    inner: Mutex<SlotMap>,
}

/// A request refused because a newer one of the same client and channel exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Superseded {
    /// The newest sequence number known.
    pub newest: u64,
}

impl Slots {
    /// Register request `seq` of `client` on `channel`: cancel the previous computation and
    /// return the new one's budget, or refuse a request not newer than the slot's.
    pub fn begin(&self, client: &str, channel: Channel, seq: u64) -> Result<Budget, Superseded> {
        let mut guard = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        let (map, clock) = &mut *guard;
        *clock += 1;
        let key = (client.to_string(), channel);
        if let Some(slot) = map.get_mut(&key) {
            if slot.seq >= seq {
                return Err(Superseded { newest: slot.seq });
            }
            if let Some(b) = slot.running.take() {
                b.cancel();
            }
            let budget = Budget::new();
            *slot = Slot {
                seq,
                running: Some(budget.clone()),
                touched: *clock,
            };
            return Ok(budget);
        }
        if map.len() >= MAX_CLIENTS {
            // least recently used: cancel its work and forget it
            if let Some(old) = map
                .iter()
                .min_by_key(|(_, s)| s.touched)
                .map(|(k, _)| k.clone())
                && let Some(slot) = map.remove(&old)
                && let Some(b) = slot.running
            {
                b.cancel();
            }
        }
        let budget = Budget::new();
        map.insert(
            key,
            Slot {
                seq,
                running: Some(budget.clone()),
                touched: *clock,
            },
        );
        Ok(budget)
    }

    /// The computation of `seq` has ended: `Ok` with its answer stamp if it is still the
    /// newest of its slot (its result may be answered), else the newer sequence number. Stamps
    /// increase with every begin and finish, all clients together: the answers of one slot,
    /// in stamp order, have increasing sequence numbers (a client that sees its answers
    /// complete in another order, under load, can tell the server's order from the stamps).
    pub fn finish(&self, client: &str, channel: Channel, seq: u64) -> Result<u64, Superseded> {
        let mut guard = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        let (map, clock) = &mut *guard;
        *clock += 1;
        match map.get_mut(&(client.to_string(), channel)) {
            Some(slot) if slot.seq == seq => {
                slot.running = None;
                Ok(*clock)
            }
            Some(slot) => Err(Superseded { newest: slot.seq }),
            // the slot was dropped (too many clients): the request is no longer tracked
            None => Err(Superseded { newest: seq }),
        }
    }

    /// Slots held (clients × channels), at most [`MAX_CLIENTS`].
    pub fn len(&self) -> usize {
        self.inner.lock().unwrap_or_else(|e| e.into_inner()).0.len()
    }

    /// Whether no slot is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Computations registered and not yet finished.
    pub fn running(&self) -> usize {
        let guard = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        guard.0.values().filter(|s| s.running.is_some()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_newer_request_cancels_the_older_and_the_older_is_not_answered() {
        let s = Slots::default();
        let b1 = s.begin("tab", Channel::Map, 1).unwrap();
        let b2 = s.begin("tab", Channel::Map, 2).unwrap();
        assert!(b1.is_cancelled());
        assert!(!b2.is_cancelled());
        assert_eq!(
            s.finish("tab", Channel::Map, 1),
            Err(Superseded { newest: 2 })
        );
        let stamp = s.finish("tab", Channel::Map, 2).unwrap();
        // the stamp follows every begin and finish before it
        assert!(stamp > 3, "{stamp}");
        // an out-of-order (older) request is refused at once
        assert_eq!(
            s.begin("tab", Channel::Map, 1).unwrap_err(),
            Superseded { newest: 2 }
        );
        // other channels and clients are independent
        let p = s.begin("tab", Channel::Point, 1).unwrap();
        let other = s.begin("other", Channel::Map, 1).unwrap();
        assert!(!p.is_cancelled() && !other.is_cancelled());
        assert_eq!(s.running(), 2);
        assert_eq!(s.len(), 3);
    }

    #[test]
    fn clients_beyond_the_limit_evict_the_least_recently_used() {
        let s = Slots::default();
        let first = s.begin("c0", Channel::Map, 1).unwrap();
        for k in 1..(MAX_CLIENTS + 10) {
            s.begin(&format!("c{k}"), Channel::Map, 1).unwrap();
        }
        assert_eq!(s.len(), MAX_CLIENTS);
        assert!(first.is_cancelled(), "the evicted slot's work is cancelled");
        assert_eq!(
            s.finish("c0", Channel::Map, 1),
            Err(Superseded { newest: 1 })
        );
    }
}
