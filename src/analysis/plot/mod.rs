//! PNG plots (plotters, text from a bundled font): a run's time series ([`run`]), a
//! controller's policy over the state space ([`policy`]), and benchmark bar charts ([`bench`](mod@bench)).

pub mod bench;
pub mod policy;
pub mod run;
pub mod text;

use thiserror::Error;

/// Why a plot could not be made.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The input data is unusable.
    #[error("{0}")]
    Input(String),
    /// Drawing or writing the PNG failed.
    #[error("cannot draw the plot: {0}")]
    Drawing(String),
}

/// Map a plotters error.
pub fn drawing_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Drawing(e.to_string())
}
