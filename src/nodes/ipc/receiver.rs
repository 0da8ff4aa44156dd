//! The subscribers: [`Receiver`] of a fixed-size message and
//! [`SliceReceiver`] of a slice with a header, each with the listener a
//! WaitSet wakes on, and each a [`Queue`] that [`super::drain`] empties.

use super::drain::Queue;
use super::ports::{EventPorts, Events, event_ports, pubsub_service};
use super::{Endpoint, Ipc, IpcError, Qos};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::fmt::Debug;

/// Subscriber of a fixed-size message, with its listener.
#[derive(Debug)]
pub struct Receiver<T: Debug + ZeroCopySend + Copy + 'static> {
    subscriber: Subscriber<Ipc, T, ()>,
    ends: EventPorts,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Receiver<T> {
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as a subscriber.
    pub fn open(node: &Node<Ipc>, endpoint: &Endpoint, suffix: &str, qos: Qos) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name).publish_subscribe::<T>()
        );
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::new(format!("subscriber on '{name}'"), e))?;
        let ends = event_ports(node, &name)?;
        Ok(Self { subscriber, ends })
    }

    /// The next queued message, copied out; `Ok(None)` when none is queued.
    pub fn receive(&self) -> Result<Option<T>, IpcError> {
        Ok(self.receive_with_origin()?.map(|(_, message)| message))
    }

    /// The next queued message with its publisher's id (`u128`).
    pub fn receive_with_origin(&self) -> Result<Option<(u128, T)>, IpcError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => Ok(Some((sample.origin().value(), *sample.payload()))),
            Ok(None) => Ok(None),
            Err(e) => Err(IpcError::new("receive", e)),
        }
    }

    /// Drains the wake-up events (call before draining the messages).
    pub fn events(&self) -> Events {
        self.ends.events()
    }

    /// The listener to attach to a WaitSet, to wake on new messages.
    pub fn listener(&self) -> &Listener<Ipc> {
        self.ends.listener()
    }

    /// Asks the publishers to resend their current state.
    pub fn request_resync(&self) {
        self.ends.request_resync();
    }
}

/// Subscriber of a slice of `E` with a user header `H`.
#[derive(Debug)]
pub struct SliceReceiver<
    E: Debug + ZeroCopySend + Copy + 'static,
    H: Debug + ZeroCopySend + Copy + Default + 'static,
> {
    subscriber: Subscriber<Ipc, [E], H>,
    ends: EventPorts,
}

impl<E: Debug + ZeroCopySend + Copy + 'static, H: Debug + ZeroCopySend + Copy + Default + 'static>
    SliceReceiver<E, H>
{
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as a subscriber.
    pub fn open(node: &Node<Ipc>, endpoint: &Endpoint, suffix: &str, qos: Qos) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name)
                .publish_subscribe::<[E]>()
                .user_header::<H>()
        );
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::new(format!("subscriber on '{name}'"), e))?;
        let ends = event_ports(node, &name)?;
        Ok(Self { subscriber, ends })
    }

    /// Hands the next queued sample to `read` in place (zero copy);
    /// `Ok(false)` when none is queued.
    pub fn receive_with(&self, read: impl FnOnce(&H, &[E])) -> Result<bool, IpcError> {
        self.receive_with_origin(|_, header, data| read(header, data))
    }

    /// [`receive_with`](Self::receive_with), with the publisher's id (`u128`).
    pub fn receive_with_origin(&self, read: impl FnOnce(u128, &H, &[E])) -> Result<bool, IpcError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => {
                read(sample.origin().value(), sample.user_header(), sample.payload());
                Ok(true)
            }
            Ok(None) => Ok(false),
            Err(e) => Err(IpcError::new("receive", e)),
        }
    }

    /// Drains the wake-up events (call before draining the samples).
    pub fn events(&self) -> Events {
        self.ends.events()
    }

    /// The listener to attach to a WaitSet, to wake on new samples.
    pub fn listener(&self) -> &Listener<Ipc> {
        self.ends.listener()
    }

    /// Asks the publishers to resend their current state (a full map).
    pub fn request_resync(&self) {
        self.ends.request_resync();
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Queue for Receiver<T> {
    type Item<'a> = (u128, T);

    fn take_one<R>(&self, each: impl FnOnce((u128, T)) -> R) -> Result<Option<R>, IpcError> {
        Ok(self.receive_with_origin()?.map(each))
    }
}

impl<E: Debug + ZeroCopySend + Copy + 'static, H: Debug + ZeroCopySend + Copy + Default + 'static> Queue
    for SliceReceiver<E, H>
{
    type Item<'a> = (u128, &'a H, &'a [E]);

    fn take_one<R>(&self, each: impl FnOnce(Self::Item<'_>) -> R) -> Result<Option<R>, IpcError> {
        let mut out = None;
        self.receive_with_origin(|origin, header, data| out = Some(each((origin, header, data))))?;
        Ok(out)
    }
}
