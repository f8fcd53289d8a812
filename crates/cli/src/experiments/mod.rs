//! The paper's experiments, each reproducible by one config file.

pub mod inpaint_distorted;
pub mod refine;
