//! The interactive screen: redrawn at 10 Hz until the run ends, a key quits (`q`,
//! Esc or Ctrl-C; `e`, `a`, `t` sort by error, by age, in tree order), a signal
//! comes, or the terminal hangs up.

use super::group::TopGroup;
use super::keys::{Input, Key, KeyReader};
use super::screen;
use super::snapshot::SortBy;
use super::watch::Watch;
use super::{POLL, REFRESH};
use std::time::Instant;

/// How the screen ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// The run ended.
    Run,
    /// The user quit.
    Quit,
    /// The terminal hung up (nothing is restored on it: it is gone).
    Gone,
}

/// Runs the screen on the terminal (raw mode, alternate screen; restored whatever
/// happens).
pub fn run<G: TopGroup>(watch: &mut Watch<G>, mut sort: SortBy) -> anyhow::Result<Ended> {
    let keys = KeyReader::open()?;
    let mut terminal = ratatui::try_init()?;
    let result = (|| -> anyhow::Result<Ended> {
        let mut drawn: Option<Instant> = None;
        loop {
            if !watch.poll()? {
                return Ok(Ended::Run);
            }
            // A signal (the caller names it): the terminal is restored first, unless
            // the signal says that it hung up.
            match crate::launch::interrupt::received() {
                Some(libc::SIGHUP) => return Ok(Ended::Gone),
                Some(_) => return Ok(Ended::Quit),
                None => {}
            }
            if drawn.is_none_or(|t| t.elapsed() >= REFRESH) {
                watch.refresh();
                if watch.ended() {
                    return Ok(Ended::Run);
                }
                let snap = watch.snapshot();
                terminal.draw(|f| screen::draw(f, &snap, sort))?;
                drawn = Some(Instant::now());
            }
            // The keys are read while waiting for the next poll.
            match keys.wait(POLL) {
                Input::Gone => return Ok(Ended::Gone),
                Input::Keys(typed) => {
                    for key in typed {
                        match key {
                            Key::Quit => return Ok(Ended::Quit),
                            Key::Sort(by) => sort = by,
                        }
                        // Shown at once, not at the next refresh.
                        drawn = None;
                    }
                }
            }
        }
    })();
    if matches!(result, Ok(Ended::Gone)) {
        // Nothing to restore on a terminal that hung up.
        return Ok(Ended::Gone);
    }
    let restored = ratatui::try_restore();
    drop(terminal);
    let ended = result?;
    restored?;
    Ok(ended)
}
