//! Runs: scenario files, the suite, the run summary and its verdict in words, figures and SVG plots,
//! the 3-D view, and the accuracy study.

pub mod accuracy;
pub mod figures;
pub mod plot;
pub mod report;
pub mod scenario;
pub mod suite;
pub mod verdict;
pub mod view;
