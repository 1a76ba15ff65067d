//! The step machine: looks at every sample and queues the scenario's commands.
//!
//! A command step is sent when the sample of tick `k` has been seen; in fast mode the loop
//! runs in lock step with the supervisor (credit window 1), so the command applies at tick
//! `k + 1` exactly. `run_for` and `until` wait on session time. Each step leaves a [`Check`]:
//! commands are checked against the session's event log (accepted or refused, and why),
//! `until` passes when its condition held for `hold_s` before `timeout_s`.

use super::checks::{Check, describe, holds};
use crate::controllers::Controller;
use crate::runtime::Command;
use crate::script::scenario::Step;
use crate::telemetry::{EventKind, SessionReport, Telemetry};
use std::collections::VecDeque;

/// A command that was sent, to match with the event log afterwards.
#[derive(Debug, Clone)]
struct Sent {
    label: String,
    name: &'static str,
    after_tick: u64,
}

/// Walks the steps.
pub struct Steps {
    steps: Vec<Step>,
    idx: usize,
    started_s: Option<f64>,
    hold_since_s: Option<f64>,
    switches: VecDeque<Box<dyn Controller>>,
    sent: Vec<Sent>,
    checks: Vec<Check>,
    quit_sent: bool,
}

impl Steps {
    /// The steps with their pre-built switch controllers (in step order).
    pub fn new(steps: Vec<Step>, switches: Vec<Box<dyn Controller>>) -> Self {
        Self {
            steps,
            idx: 0,
            started_s: None,
            hold_since_s: None,
            switches: switches.into(),
            sent: Vec::new(),
            checks: Vec::new(),
            quit_sent: false,
        }
    }

    /// Whether every step is done and Quit was queued.
    pub fn is_done(&self) -> bool {
        self.quit_sent
    }

    /// Look at sample `t`; returns the commands to queue now (in order).
    pub fn on_sample(&mut self, t: &Telemetry) -> Vec<Command> {
        let mut out = Vec::new();
        while let Some(step) = self.steps.get(self.idx).cloned() {
            let label = format!("step {}: {}", self.idx + 1, step.label());
            match self.command(&step) {
                Some(cmd) => {
                    self.sent.push(Sent { label, name: cmd.name(), after_tick: t.tick });
                    out.push(cmd);
                    self.next();
                }
                None => {
                    if !self.wait(&step, &label, t) {
                        return out;
                    }
                    self.next();
                }
            }
        }
        // Quit one sample after the last commands, so the final sample shows their effect.
        if !self.quit_sent && out.is_empty() {
            self.quit_sent = true;
            out.push(Command::Quit);
        }
        out
    }

    /// Abort: no more steps, quit now.
    pub fn abort(&mut self, why: &str) -> Vec<Command> {
        if self.quit_sent {
            return Vec::new();
        }
        for i in self.idx..self.steps.len() {
            self.checks.push(Check::new(format!("step {}: {}", i + 1, self.steps[i].label()), false, why));
        }
        self.idx = self.steps.len();
        self.quit_sent = true;
        vec![Command::Quit]
    }

    fn next(&mut self) {
        self.idx += 1;
        self.started_s = None;
        self.hold_since_s = None;
    }

    fn command(&mut self, step: &Step) -> Option<Command> {
        Some(match step {
            Step::Arm => Command::Arm,
            Step::Start => Command::Start,
            Step::Stop => Command::Stop,
            Step::Disarm => Command::Disarm,
            Step::EStop => Command::EStop,
            Step::Reset => Command::Reset,
            Step::Perturb { torque_nm, duration_s } => Command::Perturb(*torque_nm, *duration_s),
            Step::Switch(name) => Command::SwitchController(self.switches.pop_front()?, name.clone()),
            Step::RunFor(_) | Step::Until { .. } => return None,
        })
    }

    /// A waiting step on sample `t`: true when it is over (a check is left for `until`).
    fn wait(&mut self, step: &Step, label: &str, t: &Telemetry) -> bool {
        let start = *self.started_s.get_or_insert(t.time_s);
        let elapsed = t.time_s - start;
        match step {
            Step::RunFor(d) => elapsed >= d - 1e-9,
            Step::Until { cond, hold_s, timeout_s } => {
                if holds(cond, t) {
                    let since = *self.hold_since_s.get_or_insert(t.time_s);
                    if t.time_s - since >= hold_s - 1e-9 {
                        let msg = format!("{} held from t = {since:.3} s to {:.3} s", describe(cond), t.time_s);
                        self.checks.push(Check::new(label, true, msg));
                        return true;
                    }
                } else {
                    self.hold_since_s = None;
                }
                if elapsed >= timeout_s - 1e-9 {
                    let msg = format!(
                        "timed out after {timeout_s} s at t = {:.3} s waiting for {}",
                        t.time_s,
                        describe(cond)
                    );
                    self.checks.push(Check::new(label, false, msg));
                    return true;
                }
                false
            }
            _ => true,
        }
    }

    /// Every step's check, in step order, matching sent commands with the event log.
    pub fn checks(mut self, report: &SessionReport) -> Vec<Check> {
        let mut used = vec![false; report.events.len()];
        for s in &self.sent {
            let found = report.events.iter().enumerate().find(|(i, e)| {
                !used[*i]
                    && e.tick > s.after_tick
                    && matches!(e.kind, EventKind::Accepted(n) | EventKind::Refused(n, _) if n == s.name)
            });
            let check = match found {
                Some((i, e)) => {
                    used[i] = true;
                    match &e.kind {
                        EventKind::Refused(_, why) => {
                            Check::new(&s.label, false, format!("refused at t = {:.3} s: {why}", e.time_s))
                        }
                        _ => Check::new(&s.label, true, format!("accepted at t = {:.3} s", e.time_s)),
                    }
                }
                None => Check::new(&s.label, false, "never applied (the session ended first)"),
            };
            self.checks.push(check);
        }
        let order = |c: &Check| -> usize {
            c.name.strip_prefix("step ").and_then(|r| r.split(':').next()).and_then(|n| n.parse().ok()).unwrap_or(0)
        };
        self.checks.sort_by_key(order);
        self.checks
    }
}
