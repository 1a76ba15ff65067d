//! Exchange rate of the driver with the emulated motor on the in-process virtual bus
//! (command → emulator thread → reply). Run: `cargo bench --bench hardware`.
//! The SocketCAN figure comes from the vcan VM test (`tests/integration/vcan.rs`).

#![allow(missing_docs, clippy::unwrap_used)]

use divan::Bencher;
use pendulum::actuator::{Motor, MotorCommand, MotorSpec};
use pendulum::hardware::driver::CanMotor;
use pendulum::hardware::virtual_bus::virtual_bus;
use pendulum::hardware::virtual_motor::{Clocking, VirtualMotor};
use pendulum::plant::{PendulumParams, State};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

fn main() {
    divan::main();
}

#[divan::bench]
fn exchange_on_virtual_bus(b: Bencher) {
    let spec = MotorSpec::by_name("ak80-6-v1p1").unwrap().clone();
    let (host, mut dev) = virtual_bus();
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    let mut vm = VirtualMotor::new(spec.clone(), 1, PendulumParams::reference_benchmark(), State::DOWN);
    let h = std::thread::spawn(move || vm.serve(&mut dev, Clocking::Lockstep { dt_s: 0.001 }, &s2));
    let mut m = CanMotor::new(host, spec, 1, Duration::from_millis(100));
    m.enable().unwrap();
    b.bench_local(|| m.exchange(&MotorCommand::ZERO).unwrap());
    m.disable().unwrap();
    stop.store(true, Ordering::Relaxed);
    h.join().unwrap().unwrap();
}
