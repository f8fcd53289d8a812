pub mod bench;
pub mod grid;
pub mod inpaint;
pub mod inspect;
pub mod reconstruct;
pub mod refine;
pub mod run;
pub mod work;
