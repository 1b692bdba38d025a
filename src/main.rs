//! The elude command-line program.
fn main() {}
