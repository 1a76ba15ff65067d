//! The kernel's SocketCAN as a [`CanTransport`] (the `socketcan` crate, blocking API).
//!
//! * Receive filters: only standard data frames with one of the given ids (the motor's reply
//!   id: 0 or its own), plus error frames, reach the driver.
//! * Error frames (bus-off, no-ack, controller problems) are returned as [`BusError`].
//! * `ENOBUFS` on write (transmit queue full: nobody acknowledges) becomes
//!   [`BusError::TxQueueFull`] after one short retry, instead of blocking the loop.
//! * Own frames are not looped back to this socket.

use super::transport::{CanTransport, Frame};
use crate::actuator::BusError;
use socketcan::{CanFilter, CanFrame, CanSocket, EmbeddedFrame, Frame as _, Socket, SocketOptions, StandardId, id};
use std::io::ErrorKind;
use std::time::Duration;

/// A SocketCAN interface.
pub struct SocketCanBus {
    sock: CanSocket,
    iface: String,
}

impl std::fmt::Debug for SocketCanBus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SocketCanBus").field("iface", &self.iface).finish()
    }
}

impl SocketCanBus {
    /// Open `iface` receiving only frames with the ids in `rx_ids` (all frames if empty).
    pub fn open(iface: &str, rx_ids: &[u16]) -> Result<Self, BusError> {
        let io = |e: std::io::Error| BusError::Io { iface: iface.to_string(), message: e.to_string() };
        let sock = CanSocket::open(iface).map_err(io)?;
        if !rx_ids.is_empty() {
            let mask = id::CAN_SFF_MASK | id::CAN_EFF_FLAG | id::CAN_RTR_FLAG;
            let filters: Vec<CanFilter> = rx_ids.iter().map(|&i| CanFilter::new(u32::from(i), mask)).collect();
            sock.set_filters(&filters).map_err(io)?;
        }
        sock.set_error_filter_accept_all().map_err(io)?;
        sock.set_loopback(true).map_err(io)?;
        sock.set_recv_own_msgs(false).map_err(io)?;
        Ok(Self { sock, iface: iface.to_string() })
    }

    fn io(&self, e: &std::io::Error) -> BusError {
        BusError::Io { iface: self.iface.clone(), message: e.to_string() }
    }
}

fn error_of(e: socketcan::CanError) -> BusError {
    if e.is_bus_off() {
        BusError::BusOff
    } else if e.is_no_ack() {
        BusError::NoAck
    } else {
        BusError::ErrorFrame(e.to_string())
    }
}

impl CanTransport for SocketCanBus {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        let sid = StandardId::new(frame.id)
            .ok_or_else(|| BusError::ErrorFrame(format!("id {:#x} is not 11-bit", frame.id)))?;
        let f =
            CanFrame::new(sid, frame.payload()).ok_or_else(|| BusError::ErrorFrame("payload over 8 bytes".into()))?;
        for attempt in 0..2 {
            match self.sock.write_frame(&f) {
                Ok(()) => return Ok(()),
                Err(e) if e.raw_os_error() == Some(105) => {
                    // ENOBUFS: the queue is full; give the controller 100 µs once, then report.
                    if attempt == 0 {
                        std::thread::sleep(Duration::from_micros(100));
                    }
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(self.io(&e)),
            }
        }
        Err(BusError::TxQueueFull)
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        let got = if timeout.is_zero() {
            self.sock.set_nonblocking(true).map_err(|e| self.io(&e))?;
            let r = self.sock.read_frame();
            self.sock.set_nonblocking(false).map_err(|e| self.io(&e))?;
            r
        } else {
            self.sock.read_frame_timeout(timeout)
        };
        match got {
            Ok(CanFrame::Data(d)) => Ok(Some(Frame::new(d.raw_id() as u16, d.data()))),
            Ok(CanFrame::Remote(_)) => Ok(None),
            Ok(CanFrame::Error(e)) => Err(error_of(e.into_error())),
            Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted) => {
                Ok(None)
            }
            Err(e) => Err(self.io(&e)),
        }
    }
}
