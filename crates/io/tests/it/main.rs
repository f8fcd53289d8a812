//! The crate's integration tests, as one test binary (one link of the crate and its
//! dependencies instead of one a file); each module is one file of tests.

mod common;
mod freesurfer_util;
mod gifti_util;

mod bad_input;
mod freesurfer;
mod fsaverage5;
mod gifti_read;
mod gifti_write;
mod inspect;
mod legacy_ascii;
mod round_trip;
mod surface_bad_input;
mod typed_arrays;
mod vtk_fixtures;
