//! The CAN transport seen by the driver: send one classical frame, receive with a deadline.
//!
//! Two implementations: [`super::socketcan_bus::SocketCanBus`] (the kernel's SocketCAN, real
//! or virtual interfaces) and [`super::virtual_bus`] (in-process, for tests and dry runs).
//! Bus trouble is surfaced as [`BusError`] so the driver can count and trip, never hidden.

use crate::actuator::BusError;
use std::time::Duration;

/// One classical CAN 2.0A frame (11-bit id, up to 8 data bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Frame {
    /// Standard identifier, 0–0x7FF.
    pub id: u16,
    /// Payload (only the first `len` bytes are meaningful).
    pub data: [u8; 8],
    /// Data length code, 0–8.
    pub len: u8,
}

impl Frame {
    /// A frame from an id and a payload of at most 8 bytes (longer payloads are cut).
    pub fn new(id: u16, payload: &[u8]) -> Self {
        let len = payload.len().min(8);
        let mut data = [0u8; 8];
        data[..len].copy_from_slice(&payload[..len]);
        Self { id: id & 0x7FF, data, len: len as u8 }
    }

    /// The meaningful bytes.
    pub fn payload(&self) -> &[u8] {
        &self.data[..usize::from(self.len)]
    }
}

/// Send and receive classical CAN frames.
pub trait CanTransport: Send {
    /// Queue one frame for transmission.
    fn send(&mut self, frame: &Frame) -> Result<(), BusError>;
    /// The next received frame, or `None` when `timeout` passes first.
    fn recv(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError>;
    /// Discard every frame already received (stale replies); returns how many.
    fn drain(&mut self) -> Result<usize, BusError> {
        let mut n = 0;
        while self.recv(Duration::ZERO)?.is_some() {
            n += 1;
        }
        Ok(n)
    }
}

impl<T: CanTransport + ?Sized> CanTransport for Box<T> {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        (**self).send(frame)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        (**self).recv(timeout)
    }
    fn drain(&mut self) -> Result<usize, BusError> {
        (**self).drain()
    }
}
