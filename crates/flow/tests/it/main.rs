//! The crate's integration tests, as one test binary; each module is one file of tests.

mod fast_sum;
mod first_order;
mod reconstruct;
