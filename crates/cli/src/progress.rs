//! Progress bars on stderr (hidden when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over the iterations of a solver, with a message for the latest residual.
pub fn iteration_bar(max_iterations: usize, label: &str) -> ProgressBar {
    let bar = ProgressBar::new(max_iterations as u64);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}")
            .expect("a valid template"),
    );
    bar.set_prefix(label.to_string());
    bar
}
