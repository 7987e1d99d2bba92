//! The `sss` command line.
fn main() {}
