//! Planner benchmarks (placeholder).
fn main() {}
