//! Runs: scenario files, the suite, the run summary, figures and SVG plots, and the accuracy study.

pub mod accuracy;
pub mod figures;
pub mod plot;
pub mod report;
pub mod scenario;
pub mod suite;
