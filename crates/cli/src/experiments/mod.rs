//! The paper's experiments and the main job, each reproducible by one config file.

pub mod inpaint_distorted;
pub mod refine;
