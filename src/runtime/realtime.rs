//! Real-time scheduling of the control thread: SCHED_FIFO at priority 80 (the priority
//! cubemars_driver_node uses for its CAN thread), through the `thread-priority` crate (no
//! unsafe code here). Needs CAP_SYS_NICE (root, or `setcap cap_sys_nice+ep`); without it the
//! loop runs with normal scheduling and the statistics say `realtime: false`. The kernel's
//! RT throttling (`sched_rt_runtime_us`, 95 % by default) keeps a runaway loop from
//! freezing the machine.

use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
    set_thread_priority_and_policy, thread_native_id,
};

/// The SCHED_FIFO priority asked for (1–99).
pub const PRIORITY: u8 = 80;

/// Switch the calling thread to SCHED_FIFO at [`PRIORITY`].
pub fn try_realtime() -> Result<(), String> {
    let value = ThreadPriorityValue::try_from(PRIORITY).map_err(|e| e.to_string())?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| format!("{e:?}"))
}
