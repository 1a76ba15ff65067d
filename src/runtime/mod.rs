//! The session runtime (under construction).
