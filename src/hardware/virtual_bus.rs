//! An in-process CAN bus: two connected ends (host and device) over channels. Every frame
//! sent on one end is received on the other, in order; nothing is looped back.

use super::transport::{CanTransport, Frame};
use crate::actuator::BusError;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, TryRecvError, channel};
use std::time::Duration;

/// One end of a virtual bus.
#[derive(Debug)]
pub struct VirtualBusEnd {
    tx: Sender<Frame>,
    rx: Receiver<Frame>,
}

/// A connected pair of ends: (host, device).
pub fn virtual_bus() -> (VirtualBusEnd, VirtualBusEnd) {
    let (a_tx, a_rx) = channel();
    let (b_tx, b_rx) = channel();
    (VirtualBusEnd { tx: a_tx, rx: b_rx }, VirtualBusEnd { tx: b_tx, rx: a_rx })
}

impl CanTransport for VirtualBusEnd {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        self.tx.send(*frame).map_err(|_| BusError::Closed)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        if timeout.is_zero() {
            return match self.rx.try_recv() {
                Ok(f) => Ok(Some(f)),
                Err(TryRecvError::Empty) => Ok(None),
                Err(TryRecvError::Disconnected) => Err(BusError::Closed),
            };
        }
        match self.rx.recv_timeout(timeout) {
            Ok(f) => Ok(Some(f)),
            Err(RecvTimeoutError::Timeout) => Ok(None),
            Err(RecvTimeoutError::Disconnected) => Err(BusError::Closed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_cross_in_order() {
        let (mut host, mut dev) = virtual_bus();
        host.send(&Frame::new(1, &[1, 2])).unwrap();
        host.send(&Frame::new(1, &[3])).unwrap();
        assert_eq!(dev.recv(Duration::from_millis(10)).unwrap().unwrap().payload(), &[1, 2]);
        assert_eq!(dev.drain().unwrap(), 1);
        assert_eq!(dev.recv(Duration::ZERO).unwrap(), None);
        assert_eq!(host.recv(Duration::from_millis(1)).unwrap(), None, "no loopback");
        drop(dev);
        assert_eq!(host.recv(Duration::ZERO), Err(BusError::Closed));
    }
}
