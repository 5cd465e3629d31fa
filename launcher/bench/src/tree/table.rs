//! The printed tables of `bench tree`: one row per depth, then the worst edges, then
//! the CPU per process-tick against the floor, by role.

use std::fmt::Write;

use super::{EdgeGroup, Tree, TreeAcrossHosts};

/// Edges listed individually: all of them up to this many, else the worst by p99.
const EDGES_SHOWN: usize = 10;

fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1e3)
}

fn of_period(ns: u64, period_ns: f64) -> String {
    format!("{:.2}%", 100.0 * ns as f64 / period_ns)
}

pub fn render(t: &Tree) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "tree: {} of {} vehicles (depth {}), realtime at speed {}: period {} us, {} s = {} steps, seed {}",
        t.shape,
        t.agents,
        t.depth,
        t.speed,
        us(t.period_ns as u64),
        t.seconds,
        t.steps,
        t.seed
    );
    if let Some(p) = t.rt_priority {
        let _ = writeln!(
            out,
            "reference and vehicles (and the floor's processes but its monitor) under SCHED_FIFO, priority {p}"
        );
    }
    let _ = writeln!(
        out,
        "start-up {:.3} s, wall {:.3} s, missing states {}, rejected {}",
        t.startup_s, t.wall_s, t.missing_states, t.rejected_states
    );
    let _ = writeln!(
        out,
        "message age in us (receive - send of the parent sample used), by the child's depth:"
    );
    let _ = writeln!(
        out,
        "{:>5} {:>5} {:>9} {:>9} {:>10} {:>10} {:>10} {:>11} {:>7}",
        "depth",
        "edges",
        "edge p50",
        "edge p99",
        "edge max",
        "path p50",
        "path p99",
        "p99/period",
        "misses"
    );
    for l in &t.levels {
        let _ = writeln!(
            out,
            "{:>5} {:>5} {:>9} {:>9} {:>10} {:>10} {:>10} {:>11} {:>7}",
            l.depth,
            l.edges,
            us(l.edge_p50_ns),
            us(l.edge_p99_ns),
            us(l.edge_max_ns),
            us(l.path_p50_ns),
            us(l.path_p99_ns),
            of_period(l.edge_p99_ns, t.period_ns),
            l.deadline_misses
        );
    }
    let _ = writeln!(
        out,
        "edge p50: median of the level's edges; p99, max: worst edge; path: worst sum along a path from the reference"
    );
    let mut worst: Vec<_> = t.edges.iter().collect();
    worst.sort_by_key(|e| std::cmp::Reverse(e.p99_ns));
    let shown = worst.len().min(EDGES_SHOWN);
    let title = if shown == worst.len() {
        "edges".to_string()
    } else {
        format!("worst {shown} edges by p99")
    };
    let _ = writeln!(out, "{title} (us):");
    let _ = writeln!(
        out,
        "{:<10} {:<10} {:>5} {:>8} {:>9} {:>9} {:>10} {:>7}",
        "parent", "child", "depth", "samples", "p50", "p99", "max", "misses"
    );
    for e in &worst[..shown] {
        let _ = writeln!(
            out,
            "{:<10} {:<10} {:>5} {:>8} {:>9} {:>9} {:>10} {:>7}",
            e.parent,
            e.child,
            e.depth,
            e.samples,
            us(e.p50_ns),
            us(e.p99_ns),
            us(e.max_ns),
            e.deadline_misses
        );
    }
    let _ = writeln!(
        out,
        "deadline misses {} of {} edge-steps ({:.3}%); worst edge p99 {} us = {} of the period",
        t.deadline_misses,
        t.edge_steps,
        100.0 * t.deadline_miss_rate,
        us(t.worst_edge_p99_ns),
        of_period(t.worst_edge_p99_ns, t.period_ns)
    );
    if let Some(floor) = t.floor_worst_edge_p99_ns {
        let _ = writeln!(
            out,
            "floor (one wake-up and one publish per process and tick, same tree): worst edge p99 {} us = {} of the period",
            us(floor),
            of_period(floor, t.period_ns)
        );
    }
    if let Some(board) = &t.board_floor {
        let p99 = board.worst_edge_p99_ns.unwrap_or(0);
        let _ = writeln!(
            out,
            "floor woken by the wake board (one futex wake-up per publish for all children): worst edge p99 {} us = {} of the period; CPU per process-tick {:.1} us, wake-ups {:.2}",
            us(p99),
            of_period(p99, t.period_ns),
            board.cpu_per_process_tick_ns / 1e3,
            board.wakeups_per_process_tick
        );
    }
    render_cpu(&mut out, t);
    if let Some(h) = &t.across_hosts {
        render_hosts(&mut out, t, h);
    }
    out
}

fn render_cpu(out: &mut String, t: &Tree) {
    let Some(floor) = &t.floor_cpu else {
        let _ = writeln!(
            out,
            "CPU per process-tick (loops only; {} processes x {} steps, launchers included): {:.1} us; system time {:.0}% (no floor across hosts)",
            t.cpu.processes,
            t.cpu.ticks,
            t.cpu_per_process_tick_ns / 1e3,
            100.0 * t.cpu.system_share
        );
        let _ = writeln!(
            out,
            "wake-ups per process-tick: {:.2}; preemptions {:.2}",
            t.wakeups_per_process_tick, t.cpu.preemptions_per_process_tick
        );
        render_roles(out, t, None);
        return;
    };
    let _ = writeln!(
        out,
        "CPU per process-tick (loops only; {} processes x {} steps, launcher included): {:.1} us, floor {:.1} us, ratio {:.2}x to the floor; system time {:.0}% (floor {:.0}%)",
        t.cpu.processes,
        t.cpu.ticks,
        t.cpu_per_process_tick_ns / 1e3,
        floor.per_process_tick_ns / 1e3,
        t.cpu.per_process_tick_ns / floor.per_process_tick_ns,
        100.0 * t.cpu.system_share,
        100.0 * floor.system_share
    );
    let _ = writeln!(
        out,
        "wake-ups per process-tick: {:.2} (floor {:.2}); preemptions {:.2} (floor {:.2})",
        t.wakeups_per_process_tick,
        floor.wakeups_per_process_tick,
        t.cpu.preemptions_per_process_tick,
        floor.preemptions_per_process_tick
    );
    render_roles(out, t, Some(floor));
}

fn render_roles(out: &mut String, t: &Tree, floor: Option<&super::CpuSummary>) {
    let _ = writeln!(
        out,
        "{:<10} {:>9} {:>13} {:>12} {:>14} {:>13}",
        "role", "processes", "cpu/tick us", "sys/tick us", "wake-ups/tick", "floor cpu us"
    );
    for (role, r) in &t.cpu.by_role {
        let floor = floor
            .and_then(|f| f.by_role.get(role))
            .map_or("-".to_string(), |f| {
                format!("{:.1}", f.cpu_per_process_tick_ns / 1e3)
            });
        let _ = writeln!(
            out,
            "{:<10} {:>9} {:>13.1} {:>12.1} {:>14.2} {:>13}",
            role,
            r.processes,
            r.cpu_per_process_tick_ns / 1e3,
            r.system_per_process_tick_ns / 1e3,
            r.wakeups_per_process_tick,
            floor
        );
    }
}

fn render_hosts(out: &mut String, t: &Tree, h: &TreeAcrossHosts) {
    let per_host = crate::per_host(&h.vehicles_per_host);
    let _ = writeln!(
        out,
        "across {} hosts on this machine (vehicles per host: {}), the tree's edges by where their ends are (us):",
        h.hosts, per_host
    );
    let _ = writeln!(
        out,
        "{:<11} {:>5} {:>10} {:>7} {:>8} {:>10} {:>9} {:>9} {:>10}",
        "edges",
        "count",
        "edge-steps",
        "misses",
        "miss %",
        "no sample",
        "edge p50",
        "edge p99",
        "edge max"
    );
    let row = |out: &mut String, name: &str, g: &EdgeGroup| {
        let _ = writeln!(
            out,
            "{:<11} {:>5} {:>10} {:>7} {:>8.3} {:>10} {:>9} {:>9} {:>10}",
            name,
            g.edges,
            g.edge_steps,
            g.deadline_misses,
            100.0 * g.deadline_miss_rate,
            g.misses_without_sample,
            us(g.median_edge_p50_ns),
            us(g.worst_edge_p99_ns),
            us(g.worst_edge_max_ns)
        );
    };
    row(out, "cross-host", &h.cross_host);
    row(out, "local", &h.local);
    let b = &h.single_host;
    let _ = writeln!(
        out,
        "{:<11} {:>5} {:>10} {:>7} {:>8.3} {:>10} {:>9} {:>9} {:>10}",
        "1 host",
        t.agents,
        b.edge_steps,
        b.deadline_misses,
        100.0 * b.deadline_miss_rate,
        b.misses_without_sample,
        us(b.median_edge_p50_ns),
        us(b.worst_edge_p99_ns),
        us(b.worst_edge_max_ns)
    );
    let _ = writeln!(
        out,
        "no sample: misses at steps before the child's first parent sample arrived; edge p50: median of the group's edges; p99, max: worst edge; 1 host: the same tree launched on one host just before"
    );
    let _ = writeln!(
        out,
        "cross-host edges (their ages include the clock offset the gateway corrected them by):"
    );
    let _ = writeln!(
        out,
        "{:<10} {:<10} {:>9} {:>9} {:>9} {:>10} {:>7} {:>10}",
        "parent", "child", "hosts", "p50", "p99", "max", "misses", "offset"
    );
    for e in t.edges.iter().filter(|e| e.crosses_hosts()) {
        let _ = writeln!(
            out,
            "{:<10} {:<10} {:>9} {:>9} {:>9} {:>10} {:>7} {:>10}",
            e.parent,
            e.child,
            format!(
                "{}>{}",
                e.parent_host.as_deref().unwrap_or("?"),
                e.child_host.as_deref().unwrap_or("?")
            ),
            us(e.p50_ns),
            us(e.p99_ns),
            us(e.max_ns),
            e.deadline_misses,
            e.clock_offset_ns
                .map_or("-".to_string(), |o| format!("{:.1}", o as f64 / 1e3))
        );
    }
    let clocks: Vec<String> = h
        .clocks
        .iter()
        .map(|c| {
            format!(
                "{} sees {} at {:+.1} us (round trip {:.1} us)",
                c.host,
                c.from,
                c.clock_offset_ns as f64 / 1e3,
                c.round_trip_ns as f64 / 1e3
            )
        })
        .collect();
    let _ = writeln!(
        out,
        "clock offsets measured at join (one machine: the true offsets are 0): {}",
        clocks.join("; ")
    );
}
