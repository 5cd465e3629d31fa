//! The interactive screen: redrawn at 10 Hz until the run ends or a key quits
//! (`q` or Esc; `e`, `a`, `t` sort by error, by age, in tree order).

use super::group::TopGroup;
use super::screen;
use super::snapshot::SortBy;
use super::watch::Watch;
use super::{POLL, REFRESH};
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use std::time::Instant;

/// How the screen ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// The run ended.
    Run,
    /// The user quit.
    Quit,
}

/// Runs the screen on the terminal (raw mode, alternate screen; restored whatever
/// happens).
pub fn run<G: TopGroup>(watch: &mut Watch<G>, mut sort: SortBy) -> anyhow::Result<Ended> {
    let mut terminal = ratatui::try_init()?;
    let result = (|| -> anyhow::Result<Ended> {
        let mut drawn: Option<Instant> = None;
        loop {
            if !watch.poll()? {
                return Ok(Ended::Run);
            }
            // A signal (the caller names it): the terminal is restored first.
            if crate::launch::interrupt::received().is_some() {
                return Ok(Ended::Quit);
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
            if event::poll(POLL)? {
                if let Event::Key(key) = event::read()? {
                    if key.kind != KeyEventKind::Press {
                        continue;
                    }
                    let ctrl_c = key.modifiers.contains(KeyModifiers::CONTROL)
                        && key.code == KeyCode::Char('c');
                    match key.code {
                        KeyCode::Char('q') | KeyCode::Esc => return Ok(Ended::Quit),
                        _ if ctrl_c => return Ok(Ended::Quit),
                        KeyCode::Char('e') => sort = SortBy::Error,
                        KeyCode::Char('a') => sort = SortBy::Age,
                        KeyCode::Char('t') => sort = SortBy::Tree,
                        _ => continue,
                    }
                    // Shown at once, not at the next refresh.
                    drawn = None;
                }
            }
        }
    })();
    let restored = ratatui::try_restore();
    drop(terminal);
    let ended = result?;
    restored?;
    Ok(ended)
}
