//! The sweep's printed tables (also saved as summary.txt) and the machine it ran on.

use std::fmt::Write;

use serde::Serialize;

use crate::throughput::Throughput;
use crate::tree::Tree;

#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    pub cores: usize,
    pub kernel: String,
    pub cpu: String,
}

impl Machine {
    pub fn here() -> Machine {
        let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
        let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|_| "unknown".into());
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|text| {
                text.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        Machine { cores, kernel, cpu }
    }
}

fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1e3)
}

pub fn render(machine: &Machine, throughput: &[Throughput], trees: &[Tree]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "machine: {} cores, {}, kernel {}",
        machine.cores, machine.cpu, machine.kernel
    );
    let _ = writeln!(
        o,
        "\nthroughput (deterministic; vehicle-steps per second, start-up excluded):"
    );
    let _ = writeln!(
        o,
        "{:>8} {:<7} {:>6} {:>12} {:>12} {:>9} {:>10} {:>9}",
        "vehicles", "shape", "steps", "launch", "simulate", "ratio", "start-up s", "run s"
    );
    for t in throughput {
        let bound = if t.wall_s_is_bound { ">=" } else { "" };
        let _ = writeln!(
            o,
            "{:>8} {:<7} {:>6} {:>12} {:>12.3e} {:>9} {:>10.3} {:>9}",
            t.agents,
            t.shape,
            t.steps,
            format!("{bound}{:.3e}", t.vehicle_steps_per_s),
            t.simulate_vehicle_steps_per_s,
            format!("{bound}{:.2}%", 100.0 * t.ratio_to_simulate),
            t.startup_s,
            format!(
                "{}{:.3}",
                if t.wall_s_is_bound { "<=" } else { "" },
                t.wall_s
            )
        );
    }
    let _ = writeln!(
        o,
        "ratio: launch / simulate (best repetition); run s: first step to last state recorded"
    );
    let _ = writeln!(
        o,
        "\ntree (realtime; message age in us, receive - send of the parent sample used):"
    );
    let _ = writeln!(
        o,
        "{:<7} {:>8} {:>5} {:>9} {:>10} {:>9} {:>9} {:>10} {:>10} {:>8} {:>8} {:>7}",
        "shape",
        "vehicles",
        "depth",
        "period",
        "start-up s",
        "edge p50",
        "edge p99",
        "edge max",
        "path p99",
        "misses",
        "miss %",
        "missing"
    );
    for t in trees {
        let _ = writeln!(
            o,
            "{:<7} {:>8} {:>5} {:>9} {:>10.3} {:>9} {:>9} {:>10} {:>10} {:>8} {:>8.3} {:>7}",
            t.shape,
            t.agents,
            t.depth,
            us(t.period_ns as u64),
            t.startup_s,
            us(t.median_edge_p50_ns),
            us(t.worst_edge_p99_ns),
            us(t.worst_edge_max_ns),
            us(t.deepest_path_p99_ns),
            t.deadline_misses,
            100.0 * t.deadline_miss_rate,
            t.missing_states
        );
    }
    let _ = writeln!(
        o,
        "edge p50: median over edges; edge p99, max: worst edge; path p99: deepest level's worst sum of edge p99s;\n\
         misses: steps whose parent sample was > 2 steps old (of vehicles x (steps + 1)); missing: states the monitor never got"
    );
    o
}
