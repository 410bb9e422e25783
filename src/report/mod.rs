//! Binary-only support for `gic` (std): argument parsing, metrics, text and
//! SVG outputs, and the runs behind `reproduce`, `sweep` and `sensitivity`.
//! Nothing here is part of the library or its `no_std` core.

pub mod args;
pub mod format;
pub mod metrics;
pub mod outdir;
pub mod plot;
pub mod prng;
