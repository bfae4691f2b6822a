//! Progress on stderr: an `indicatif` bar when stderr is a terminal, a few plain lines when it
//! is not (a log file, a pipe), nothing with `--quiet`. Never on stdout.
//!
//! Plain lines, for the frames of `analyze` and `replay`: `<tool>: <p>% (<k>/<n> frames)` at
//! every 10 %, and only for inputs of at least [`PLAIN_MIN_FRAMES`] frames, so small runs print
//! what they always printed.

use std::io::IsTerminal;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Fewest frames for which plain progress lines are printed.
pub const PLAIN_MIN_FRAMES: u64 = 100;

/// Where progress goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Nothing (`--quiet`).
    Quiet,
    /// An animated bar (stderr is a terminal).
    Bar,
    /// Plain lines (stderr is not a terminal).
    Plain,
}

impl Mode {
    /// The mode for this process: quiet, else a bar on a terminal, else plain lines.
    pub fn detect(quiet: bool) -> Self {
        if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bar
        } else {
            Mode::Plain
        }
    }
}

/// A bar's look: `<prefix> [#####>----] 40/120 frames (eta 3s)`.
fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("#>-")
}

/// Progress over a known number of frames.
pub struct Frames {
    label: &'static str,
    bar: Option<ProgressBar>,
    plain: bool,
    total: u64,
    done: u64,
    /// Next tenth to report in plain mode (1 = 10 %).
    next_tenth: u64,
}

impl Frames {
    /// Progress over `total` frames, labelled `label` (the tool's name).
    pub fn new(label: &'static str, total: usize, mode: Mode) -> Self {
        let total = total as u64;
        let bar = (mode == Mode::Bar && total > 0).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            bar.set_style(style(
                "{prefix} [{bar:40}] {pos}/{len} frames ({elapsed}, eta {eta})",
            ));
            bar.set_prefix(label);
            bar
        });
        Self {
            label,
            bar,
            plain: mode == Mode::Plain && total >= PLAIN_MIN_FRAMES,
            total,
            done: 0,
            next_tenth: 1,
        }
    }

    /// `n` more frames done.
    pub fn inc(&mut self, n: usize) {
        self.done = self.done.saturating_add(n as u64);
        if let Some(bar) = &self.bar {
            bar.inc(n as u64);
        }
        if self.plain {
            while self.next_tenth <= 10 && self.done * 10 >= self.next_tenth * self.total {
                eprintln!(
                    "{}: {}% ({}/{} frames)",
                    self.label,
                    self.next_tenth * 10,
                    self.done,
                    self.total
                );
                self.next_tenth += 1;
            }
        }
    }

    /// Prints `line` on stderr without tearing the bar.
    pub fn eprintln(&self, line: &str) {
        match &self.bar {
            Some(bar) => bar.suspend(|| eprintln!("{line}")),
            None => eprintln!("{line}"),
        }
    }

    /// Removes the bar (before the final messages).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Frames {
    fn drop(&mut self) {
        self.finish();
    }
}

/// One bar per parallel run (`oxycut experiment`), each over the fraction of its path.
pub struct Runs {
    multi: Option<MultiProgress>,
    mode: Mode,
}

/// Resolution of a run's bar: the fraction of the path in thousandths.
const RUN_STEPS: u64 = 1000;

impl Runs {
    /// Bars (or nothing) for parallel runs.
    pub fn new(mode: Mode) -> Self {
        let multi = (mode == Mode::Bar)
            .then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()));
        Self { multi, mode }
    }

    /// A bar for one run, labelled `label`; hidden unless bars are shown.
    pub fn bar(&self, label: String) -> ProgressBar {
        match &self.multi {
            Some(multi) => {
                let bar = multi.add(ProgressBar::new(RUN_STEPS));
                bar.set_style(style(
                    "{prefix:<18} [{bar:40}] {percent:>3}% of the path ({elapsed})",
                ));
                bar.set_prefix(label);
                bar
            }
            None => ProgressBar::hidden(),
        }
    }

    /// Sets `bar` to `fraction` (0–1) of its path.
    pub fn set(bar: &ProgressBar, fraction: f64) {
        bar.set_position((fraction.clamp(0.0, 1.0) * RUN_STEPS as f64) as u64);
    }

    /// A finished run's line: above the bars on a terminal, plain on stderr otherwise, nowhere
    /// with `--quiet`.
    pub fn line(&self, line: &str) {
        match (&self.multi, self.mode) {
            (_, Mode::Quiet) => {}
            (Some(multi), _) => {
                if multi.println(line).is_err() {
                    eprintln!("{line}");
                }
            }
            (None, _) => eprintln!("{line}"),
        }
    }
}
