#!/usr/bin/env bash
# What the screen of `formation top` (ratatui 0.30 with its crossterm backend, as this
# workspace takes it: default features off) adds to a cold release build
# (benches/cold_build.sh: a throwaway crate that depends on it alone).
exec "$(dirname "$0")/cold_build.sh" ratatui-cold-build '
use ratatui::backend::TestBackend;
use ratatui::widgets::{Cell, LineGauge, Row, Table};
fn main() {
    let mut t = ratatui::Terminal::new(TestBackend::new(40, 5)).expect("terminal");
    t.draw(|f| {
        let row = Row::new([Cell::from("v1"), Cell::from("1.0")]);
        let widths = [ratatui::layout::Constraint::Length(5); 2];
        f.render_widget(Table::new([row], widths), f.area());
        f.render_widget(LineGauge::default().ratio(0.5), f.area());
    })
    .expect("draw");
    let _ = ratatui::crossterm::terminal::size();
}' \
    'ratatui = { version = "0.30", default-features = false, features = ["crossterm"] }'
