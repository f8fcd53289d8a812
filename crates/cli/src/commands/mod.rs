pub mod bench;
pub mod grid;
pub mod reconstruct;
