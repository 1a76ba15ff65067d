//! Reinforcement learning: the reference's gym environment and trainers for the learned
//! controllers (`docs/training.md`).
//!
//! | file | job |
//! |---|---|
//! | [`reward`] | the environment's reward functions |
//! | [`env`](mod@env) | the environment (step, reset, observation, goal, validation) |
//! | [`net`] | trainable perceptrons: backpropagation and Adam |
//! | [`replay`] | the replay buffer |
//! | [`sac`] | the soft actor-critic learner |
//! | [`ddpg`] | the DDPG learner |
//! | [`settings`] | training presets |
//! | [`run`] | a SAC run: evaluation, early stop, curves |
//!
//! Trained actors are exported as [`crate::controllers::mlp::Mlp`] and saved with
//! [`crate::controllers::policy_file::save_checkpoint`]; the `sac` and `ddpg` controller kinds
//! run them.

pub mod ddpg;
pub mod env;
pub mod net;
pub mod replay;
pub mod reward;
pub mod run;
pub mod sac;
pub mod settings;
