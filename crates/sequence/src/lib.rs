//! Inpainting an image sequence of a deforming shape (paper §5.2; `docs/method.md` §4.1): frame
//! 2 of a sequence is distorted and partly hidden by a foreground object; the visible part is
//! registered to frame 1 from marked correspondences, the registration is BHF-inpainted over
//! the occlusion, and frame 2's hidden pixels are filled from frame 1 through the completed map.
//!
//! Owns: reading and checking the job's inputs (PNG frames and mask, CSV correspondences;
//! [`inputs`]), the triangulated image domain ([`ImageGrid`]), the registration by landmark
//! matching ([`register`]), the fills and their errors ([`fill`]), the fills compared with
//! (no map, coordinate interpolation, one linear Beltrami solve), the figure, the map file
//! and the job itself ([`run`], config [`SequenceJob`]), and the worked example made by code
//! ([`example`]: a gingerbread man, twisted and crossed by a bar).
//!
//! Depends on `bhf-mesh`, `bhf-flow`, `bhf-inpaint` (Algorithm 1 and its baselines),
//! `bhf-landmarks` (the matching solver), `bhf-io` (atomic writes, VTK) and `bhf-render`
//! (images, PNG encoding); only the command line depends on it.

pub mod example;
mod figure;
pub mod fill;
mod grid;
pub mod inputs;
mod job;
pub mod register;
mod spline;

pub use grid::ImageGrid;
pub use job::{map_file, run, Row, SequenceJob, Summary, OUTPUTS};
