//! Progress of a launch: a bar on a terminal, plain lines otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

pub struct Progress {
    bar: Option<ProgressBar>,
    last_percent: u64,
}

impl Progress {
    pub fn new() -> Progress {
        Progress {
            bar: None,
            last_percent: u64::MAX,
        }
    }

    /// Reports a phase ("starting 5 agents", ...).
    pub fn phase(&mut self, message: &str) {
        match &self.bar {
            Some(bar) => bar.set_message(message.to_string()),
            None => eprintln!("{message}"),
        }
    }

    /// Steps recorded by the monitor, of `total`.
    pub fn steps(&mut self, done: u64, total: u64) {
        if std::io::stderr().is_terminal() {
            let bar = self.bar.get_or_insert_with(|| {
                let bar = ProgressBar::new(total);
                if let Ok(style) =
                    ProgressStyle::with_template("{bar:40} {pos}/{len} steps {msg} [{elapsed}]")
                {
                    bar.set_style(style);
                }
                bar
            });
            bar.set_position(done);
        } else {
            let percent = done * 100 / total.max(1);
            if percent / 10 != self.last_percent / 10 || self.last_percent == u64::MAX {
                self.last_percent = percent;
                eprintln!("  {done}/{total} steps recorded ({percent}%)");
            }
        }
    }

    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Default for Progress {
    fn default() -> Self {
        Progress::new()
    }
}
