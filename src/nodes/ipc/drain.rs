//! The bounded drain: every loop that empties a stream takes at most a
//! bound of messages per wake-up (so a flooding peer cannot starve the
//! role's other work), one at a time, through [`drain`].

use super::IpcError;

/// A stream one queued message at a time can be taken from: the
/// subscribers ([`super::Receiver`], [`super::SliceReceiver`]).
pub trait Queue {
    /// What one taken message is handed on as: the publisher's id (`u128`)
    /// with the message (a copy, or the header and slice in place).
    type Item<'a>
    where
        Self: 'a;

    /// Takes the next queued message into `each`; `Ok(None)` when none is queued.
    fn take_one<R>(&self, each: impl FnOnce(Self::Item<'_>) -> R) -> Result<Option<R>, IpcError>;
}

/// Hands up to `bound` queued messages of `queue` to `each`, oldest first,
/// and stops early when the queue is empty or `each` fails; returns how
/// many were taken.
pub fn drain<Q: Queue>(
    queue: &Q,
    bound: usize,
    mut each: impl FnMut(Q::Item<'_>) -> Result<(), IpcError>,
) -> Result<usize, IpcError> {
    let mut taken = 0;
    while taken < bound {
        match queue.take_one(&mut each)? {
            Some(done) => {
                done?;
                taken += 1;
            }
            None => break,
        }
    }
    Ok(taken)
}
