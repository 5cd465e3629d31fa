#!/usr/bin/env bash
# What the screen of `formation top` (ratatui 0.30 with its crossterm backend, as this
# workspace takes it: default features off) adds to a cold release build: builds a
# throwaway crate that depends on it alone, in a fresh target folder, and prints the
# packages it pulls in and the time taken. Leaves nothing behind.
set -euo pipefail
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
cat > "$dir/Cargo.toml" <<'TOML'
[package]
name = "ratatui-cold-build"
version = "0.1.0"
edition = "2024"
[dependencies]
ratatui = { version = "0.30", default-features = false, features = ["crossterm"] }
[profile.release]
debug = "line-tables-only"
TOML
cat > "$dir/src/main.rs" <<'RS'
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
}
RS
cd "$dir"
cargo generate-lockfile -q
echo "packages: $(grep -c '^name = ' Cargo.lock)"
time cargo build --release -q
