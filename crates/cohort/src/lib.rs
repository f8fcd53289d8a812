//! A cohort: every subject-hemisphere of a FreeSurfer subjects folder (`SUBJECTS_DIR`, or a
//! BIDS `derivatives/freesurfer/`), run as the main job and gathered into one table and one QA
//! report, under BIDS-derivatives names (`bhf cohort SUBJECTS_DIR OUTPUT_DIR
//! participant|group`, the BIDS-app convention).
//!
//! Owns: finding the subjects ([`discover`]), each one's config, written from a template with
//! the shipped landmark set and shared targets as defaults ([`prepare_entries`]), running each
//! in a process of its own so that one failure (or a crash) stops no other
//! ([`run_participants`]), and the group level: the table, the thumbnails, the report pages
//! ([`group`]), the cohort's mean and deviation maps on the template's vertices
//! ([`write_group_maps`]).
//!
//! Depends on `bhf-cortex` (the config, the file conventions, the output names) and `bhf-io`
//! (atomic writes); the numerics run in the child processes.

mod discover;
mod entries;
mod group;
mod group_maps;
mod participant;
mod report;
mod shipped;
mod thumbnail;

pub use discover::{discover, Found, HemiName};
pub use entries::{prepare_entries, Cohort, Entry, Status};
pub use group::{group, Flag, GroupOutcome, Row};
pub use group_maps::{group_map, write_group_maps, GroupMap};
pub use participant::{run_participants, RunOutcome};
