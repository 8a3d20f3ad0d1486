//! Progress on stderr, drawn with `indicatif`: a spinner per phase with the count and the
//! residual of iterative phases. Hidden when stderr is not a terminal or under `--quiet`.

use std::cell::RefCell;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::progress::Progress;

/// Draws each phase as a spinner line on stderr.
pub struct StderrProgress {
    bar: RefCell<Option<ProgressBar>>,
    enabled: bool,
}

impl StderrProgress {
    /// A progress display; `enabled = false` draws nothing (`--quiet`).
    pub fn new(enabled: bool) -> Self {
        StderrProgress {
            bar: RefCell::new(None),
            enabled,
        }
    }
}

impl Progress for StderrProgress {
    fn phase(&self, name: &str) {
        if !self.enabled {
            return;
        }
        self.finish();
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {prefix:>10} {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_prefix(name.to_string());
        bar.enable_steady_tick(Duration::from_millis(120));
        *self.bar.borrow_mut() = Some(bar);
    }

    fn tick(&self, count: u64, residual: Option<f64>) {
        if let Some(b) = self.bar.borrow().as_ref() {
            match residual {
                Some(r) => b.set_message(format!("iteration {count}, residual {r:.3e}")),
                None => b.set_message(format!("{count}")),
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = self.bar.borrow_mut().take() {
            b.finish_and_clear();
        }
    }
}
