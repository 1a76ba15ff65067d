//! PNG plots (plotters, text from a bundled font): a run's time series ([`run`]), a
//! controller's policy over the state space ([`policy`]), benchmark bar charts ([`bench`](mod@bench))
//! and a region of attraction's ellipses ([`roa`]).
//!
//! Text is drawn by plotters' own `ab_glyph` renderer with DejaVu Sans compiled into the
//! binary ([`backend`] registers it as "sans-serif"): no fontconfig, no system font.

pub mod bench;
pub mod curves;
pub mod policy;
pub mod roa;
pub mod run;

use plotters::prelude::BitMapBackend;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;
use thiserror::Error;

static FONT_BYTES: &[u8] = include_bytes!("../../../data/fonts/DejaVuSans.ttf");

/// A PNG bitmap backend with the bundled font registered for every style plotters asks for.
pub fn backend(out: &Path, size: (u32, u32)) -> BitMapBackend<'_> {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            // The bytes are a valid TrueType font compiled in; a failure leaves labels out.
            let _ = plotters::style::register_font("sans-serif", style, FONT_BYTES);
        }
    });
    BitMapBackend::new(out, size)
}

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
