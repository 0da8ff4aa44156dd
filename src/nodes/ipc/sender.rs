//! The publishers: [`Sender`] of a fixed-size message and [`SliceSender`]
//! of a slice with a header, each with the notifier that wakes the
//! stream's listeners.

use super::ports::{EventPorts, Events, Sequencer, event_ports, pubsub_service};
use super::{Endpoint, Ipc, IpcError, Qos};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections as _;
use iceoryx2::prelude::*;
use std::fmt::Debug;

/// Publisher of a fixed-size message, with its notifier.
#[derive(Debug)]
pub struct Sender<T: Debug + ZeroCopySend + Copy + 'static> {
    publisher: Publisher<Ipc, T, ()>,
    ends: EventPorts,
    /// Stamps for this publisher's messages.
    pub stamps: Sequencer,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Sender<T> {
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as a publisher.
    pub fn open(node: &Node<Ipc>, endpoint: &Endpoint, suffix: &str, qos: Qos) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name).publish_subscribe::<T>()
        );
        let publisher = service
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::new(format!("publisher on '{name}'"), e))?;
        let ends = event_ports(node, &name)?;
        Ok(Self {
            publisher,
            ends,
            stamps: Sequencer::default(),
        })
    }

    /// Publishes `message` and wakes the stream's listeners.
    pub fn send(&self, message: T) -> Result<(), IpcError> {
        self.publisher
            .send_copy(message)
            .map_err(|e| IpcError::new("send", e))?;
        self.ends.sent_sample();
        Ok(())
    }

    /// Events on this stream (for example resync requests from subscribers).
    pub fn events(&self) -> Events {
        self.ends.events()
    }

    /// The listener to attach to a WaitSet, to wake on resync requests.
    pub fn listener(&self) -> &Listener<Ipc> {
        self.ends.listener()
    }

    /// This publisher's iceoryx2 id, as subscribers see it (`origin`).
    pub fn publisher_id(&self) -> u128 {
        self.publisher.id().value()
    }
}

/// Publisher of a slice of `E` with a user header `H` (maps, plans).
#[derive(Debug)]
pub struct SliceSender<
    E: Debug + ZeroCopySend + Copy + 'static,
    H: Debug + ZeroCopySend + Copy + Default + 'static,
> {
    publisher: Publisher<Ipc, [E], H>,
    ends: EventPorts,
    /// Stamps for this publisher's headers.
    pub stamps: Sequencer,
}

impl<E: Debug + ZeroCopySend + Copy + 'static, H: Debug + ZeroCopySend + Copy + Default + 'static>
    SliceSender<E, H>
{
    /// Opens (or creates) stream `suffix` with `qos` and its event service, as
    /// a publisher whose first slices hold `initial_len` elements.
    pub fn open(
        node: &Node<Ipc>,
        endpoint: &Endpoint,
        suffix: &str,
        qos: Qos,
        initial_len: usize,
    ) -> Result<Self, IpcError> {
        let name = endpoint.service_name(suffix)?;
        let service = pubsub_service!(
            node,
            name,
            qos,
            node.service_builder(&name)
                .publish_subscribe::<[E]>()
                .user_header::<H>()
        );
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(initial_len.max(1))
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(|e| IpcError::new(format!("publisher on '{name}'"), e))?;
        let ends = event_ports(node, &name)?;
        Ok(Self {
            publisher,
            ends,
            stamps: Sequencer::default(),
        })
    }

    /// Publishes `len` elements made by `element(i)`, with `header`.
    pub fn send_with(&self, header: H, len: usize, element: impl FnMut(usize) -> E) -> Result<(), IpcError> {
        let mut sample = self
            .publisher
            .loan_slice_uninit(len)
            .map_err(|e| IpcError::new("loan", e))?;
        *sample.user_header_mut() = header;
        sample
            .write_from_fn(element)
            .send()
            .map_err(|e| IpcError::new("send", e))?;
        self.ends.sent_sample();
        Ok(())
    }

    /// Publishes `data` with `header`.
    pub fn send(&self, header: H, data: &[E]) -> Result<(), IpcError> {
        self.send_with(header, data.len(), |i| data[i])
    }

    /// Connects the subscribers that came since the last send and hands
    /// each the stream's history (its newest sample): iceoryx2 0.10 does so
    /// only at a send or here, so a subscriber that comes while nothing is
    /// sent would otherwise wait for the next sample.
    pub fn update_connections(&self) -> Result<(), IpcError> {
        self.publisher
            .update_connections()
            .map_err(|e| IpcError::new("update connections", e))
    }

    /// Events on this stream (resync requests from subscribers).
    pub fn events(&self) -> Events {
        self.ends.events()
    }

    /// The listener to attach to a WaitSet, to wake on resync requests.
    pub fn listener(&self) -> &Listener<Ipc> {
        self.ends.listener()
    }
}
