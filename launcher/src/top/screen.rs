//! The screen of `formation top`: the run and its progress, a row per agent, the
//! latest faults and the keys, drawn with ratatui from a [`Snapshot`]; also as plain
//! text (`--once` without `--json`). The twist columns are the group's
//! (`vx, vy, omega` on SE(2), `|v|, |w|` on SE(3)).

use super::snapshot::{AgentView, Snapshot, SortBy};
use crate::attach::PortState;
use formation_agents::{Mode, Role};
use ratatui::Frame;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Cell, LineGauge, Paragraph, Row, Table};

/// Faults shown (the latest).
const FAULTS_SHOWN: usize = 5;
/// Width of the text screen of `--once`.
pub const TEXT_WIDTH: u16 = 118;

/// Draws `snap` with its agents in the order of `sort`.
pub fn draw(frame: &mut Frame, snap: &Snapshot, sort: SortBy) {
    let faults = snap.faults.len().min(FAULTS_SHOWN) as u16;
    let [head, to_tf, to_end, table, fault_area, keys] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Min(3),
        Constraint::Length(faults + 1),
        Constraint::Length(1),
    ])
    .areas(frame.area());
    frame.render_widget(Paragraph::new(title(snap)), head);
    let p = &snap.progress;
    let t = p.t.map_or("-".to_string(), |t| format!("{t:.2}"));
    // Filled and unfilled apart in plain text too (`--once`, a captured screen).
    let gauge = |ratio: f64, label: String| {
        LineGauge::default()
            .ratio(ratio)
            .label(format!("{label} {:>3.0} %", ratio * 100.0))
            .filled_symbol("=")
            .unfilled_symbol("-")
            .filled_style(Style::new().add_modifier(Modifier::BOLD))
    };
    frame.render_widget(gauge(p.to_tf, format!("t {t} of tf    {:<5}", p.tf)), to_tf);
    frame.render_widget(
        gauge(p.to_t_end, format!("t {t} of t_end {:<5}", p.t_end)),
        to_end,
    );
    frame.render_widget(agent_table(snap, sort), table);
    frame.render_widget(Paragraph::new(fault_lines(snap)), fault_area);
    frame.render_widget(
        Paragraph::new(format!(
            "sorted by {}   keys: e error  a age  t tree  q/Esc quit",
            sort.name()
        )),
        keys,
    );
}

fn title(snap: &Snapshot) -> String {
    let mode = match (snap.mode, snap.speed) {
        (Some(m), Some(speed)) => format!("{}, speed {speed}", m.name()),
        (Some(m), None) => m.name().to_string(),
        (None, _) => "mode unknown".to_string(),
    };
    let state = if snap.ended {
        "ended"
    } else if snap.complete {
        "live"
    } else {
        "attaching"
    };
    format!(
        "formation top: {} ({mode}), run {} [{state}]  {}",
        snap.scenario, snap.run_id, snap.run_dir
    )
}

/// The columns before the twist's, and their widths.
const BEFORE: [(&str, u16); 5] = [
    ("agent", 10),
    ("parent", 10),
    ("state", 8),
    ("step", 6),
    ("error", 9),
];
/// The width of each twist column (the group's: vx, vy, omega or |v|, |w|).
const TWIST_WIDTH: u16 = 8;
/// The columns after the twist's, and their widths.
const AFTER: [(&str, u16); 5] = [
    ("age p50", 9),
    ("age p99", 9),
    ("misses", 6),
    ("restarts", 8),
    ("stalls", 6),
];

fn agent_table(snap: &Snapshot, sort: SortBy) -> Table<'static> {
    let twist_columns = snap.twist_columns.len();
    let rows: Vec<Row> = snap
        .sorted(sort)
        .into_iter()
        .map(|a| row(a, snap.mode != Some(Mode::Deterministic), twist_columns))
        .collect();
    let twist = snap.twist_columns.iter().map(|&name| (name, TWIST_WIDTH));
    let columns: Vec<(&str, u16)> = BEFORE.into_iter().chain(twist).chain(AFTER).collect();
    let widths = columns.iter().map(|&(_, w)| Constraint::Length(w));
    let header = Row::new(columns.iter().map(|&(name, _)| Cell::from(name)))
        .style(Style::new().add_modifier(Modifier::BOLD));
    Table::new(rows, widths).header(header).column_spacing(1)
}

fn row(a: &AgentView, realtime: bool, twist_columns: usize) -> Row<'static> {
    let opt = |v: Option<String>| v.unwrap_or_else(|| "-".to_string());
    let state = match (a.port, a.step) {
        (PortState::Waiting, _) => "waiting",
        (PortState::Down, _) => "down",
        (PortState::Up, None) => "up",
        (PortState::Up, Some(_)) => "running",
    };
    // Deadline misses count for the vehicles of a realtime run.
    let paced = realtime && a.role == Role::Vehicle;
    let twist: Vec<String> = match &a.twist {
        Some(w) => w.cells().iter().map(|v| format!("{v:.3}")).collect(),
        None => vec!["-".to_string(); twist_columns],
    };
    let dash_unless = |yes: bool, text: String| if yes { text } else { "-".to_string() };
    let before = [
        a.id.clone(),
        opt(a.parent.clone()),
        state.to_string(),
        opt(a.step.map(|s| s.to_string())),
        opt(a.error.map(|e| format!("{e:.2e}"))),
    ];
    let after = [
        opt(a.input_age_p50_ns.map(age)),
        opt(a.input_age_p99_ns.map(age)),
        dash_unless(paced, a.deadline_misses.to_string()),
        a.restarts.to_string(),
        a.stalls.to_string(),
    ];
    let cells = before.into_iter().chain(twist).chain(after);
    let style = match a.port {
        PortState::Down | PortState::Waiting => Style::new().add_modifier(Modifier::DIM),
        PortState::Up => Style::new(),
    };
    Row::new(cells.map(Cell::from)).style(style)
}

/// An age in ns as µs or ms.
fn age(ns: u64) -> String {
    if ns < 1_000_000 {
        format!("{:.1} us", ns as f64 * 1e-3)
    } else {
        format!("{:.2} ms", ns as f64 * 1e-6)
    }
}

fn fault_lines(snap: &Snapshot) -> Vec<Line<'static>> {
    let mut lines = vec![Line::from(format!("faults: {}", snap.faults.len()))];
    let skip = snap.faults.len().saturating_sub(FAULTS_SHOWN);
    for f in &snap.faults[skip..] {
        let at = f.at.map_or(String::new(), |t| format!(" at t = {t}"));
        let ms =
            |v: Option<f64>, what: &str| v.map_or(String::new(), |v| format!(", {what} {v:.1} ms"));
        lines.push(Line::from(format!(
            "  {} {}{at}, pid {}: {}{}{}",
            f.kind,
            f.agent,
            f.pid,
            f.outcome,
            ms(f.detected_after_ms, "detected in"),
            ms(f.recovered_after_ms, "publishing again after")
        )));
    }
    lines
}

/// The screen as text, `TEXT_WIDTH` wide and as tall as it needs.
pub fn text(snap: &Snapshot, sort: SortBy) -> String {
    let height = (snap.agents.len() + snap.faults.len().min(FAULTS_SHOWN) + 8) as u16;
    let mut terminal = match ratatui::Terminal::new(TestBackend::new(TEXT_WIDTH, height)) {
        Ok(t) => t,
        Err(never) => match never {},
    };
    let drawn = terminal.draw(|f| draw(f, snap, sort));
    if drawn.is_err() {
        return String::new();
    }
    lines(terminal.backend().buffer())
}

fn lines(buffer: &Buffer) -> String {
    let Rect { width, height, .. } = buffer.area;
    let mut out = String::new();
    for y in 0..height {
        let mut line = String::new();
        for x in 0..width {
            if let Some(cell) = buffer.cell((x, y)) {
                line.push_str(cell.symbol());
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}
