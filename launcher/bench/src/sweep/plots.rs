//! The sweep's three charts: throughput vs N, start-up vs N, message age vs depth.

use crate::throughput::Throughput;
use crate::tree::Tree;
use formation_runtime::record::plot::{Chart, Corner, Series};

/// The target of the issue: 256 agents publishing within 3 s of the launch.
const STARTUP_TARGET_S: f64 = 3.0;
/// The target of the issue: p99 message age under 1 ms.
const AGE_TARGET_US: f64 = 1000.0;

fn x_range(ns: impl Iterator<Item = f64>) -> (f64, f64) {
    ns.fold((f64::INFINITY, 0.0f64), |(lo, hi), n| {
        (lo.min(n), hi.max(n))
    })
}

pub fn throughput(rows: &[Throughput]) -> String {
    let launch = rows
        .iter()
        .map(|t| (t.agents as f64, t.vehicle_steps_per_s))
        .collect();
    let sim = rows
        .iter()
        .map(|t| (t.agents as f64, t.simulate_vehicle_steps_per_s))
        .collect();
    let shape = rows.first().map_or("", |t| t.shape);
    Chart {
        title: format!("Deterministic throughput, {shape} trees"),
        x_label: "vehicles (one process each)".into(),
        y_label: "vehicle-steps per second".into(),
        log_x: true,
        log_y: true,
        series: vec![
            Series::measured("launch (first step to last state recorded)", launch, false),
            Series::measured("simulate, one process (best repetition)", sim, false),
        ],
        legend: Corner::TopLeft,
    }
    .svg()
}

pub fn startup(throughput: &[Throughput], trees: &[Tree]) -> String {
    let mut series = vec![Series::measured(
        "deterministic (bench throughput)",
        throughput
            .iter()
            .map(|t| (t.agents as f64, t.startup_s))
            .collect(),
        false,
    )];
    for shape in ["chain", "star", "binary"] {
        let points: Vec<_> = trees
            .iter()
            .filter(|t| t.shape == shape)
            .map(|t| (t.agents as f64, t.startup_s))
            .collect();
        if !points.is_empty() {
            series.push(Series::measured(
                format!("realtime {shape} (bench tree)"),
                points,
                true,
            ));
        }
    }
    let (lo, hi) = x_range(
        throughput
            .iter()
            .map(|t| t.agents as f64)
            .chain(trees.iter().map(|t| t.agents as f64)),
    );
    if hi > 0.0 {
        series.push(Series::level(
            "target: 3 s at 256 vehicles",
            STARTUP_TARGET_S,
            lo,
            hi,
        ));
    }
    Chart {
        title: "Start-up: first spawn to every agent connected".into(),
        x_label: "vehicles".into(),
        y_label: "start-up (s)".into(),
        log_x: true,
        log_y: true,
        series,
        legend: Corner::TopLeft,
    }
    .svg()
}

/// Path age (sums of edge p50 and p99 from the reference) by depth, for the largest
/// tree of each shape.
pub fn latency(trees: &[Tree]) -> String {
    let mut series = Vec::new();
    let mut depth_max = 1.0f64;
    let mut period_us = None;
    for shape in ["chain", "binary", "star"] {
        let Some(t) = trees
            .iter()
            .filter(|t| t.shape == shape)
            .max_by_key(|t| t.agents)
        else {
            continue;
        };
        let us = |ns: u64| ns as f64 / 1e3;
        let p50 = t
            .levels
            .iter()
            .map(|l| (l.depth as f64, us(l.path_p50_ns)))
            .collect();
        let p99 = t
            .levels
            .iter()
            .map(|l| (l.depth as f64, us(l.path_p99_ns)))
            .collect();
        series.push(Series::measured(
            format!("{shape} of {}: path p50", t.agents),
            p50,
            false,
        ));
        series.push(Series::measured(
            format!("{shape} of {}: path p99", t.agents),
            p99,
            true,
        ));
        depth_max = depth_max.max(t.depth as f64);
        period_us = Some(t.period_ns / 1e3);
    }
    if let Some(period) = period_us {
        series.push(Series::level(
            format!("control period ({period} us)"),
            period,
            1.0,
            depth_max,
        ));
        series.push(Series::level(
            "target: edge p99 < 1 ms",
            AGE_TARGET_US,
            1.0,
            depth_max,
        ));
    }
    Chart {
        title: "Realtime message age from the reference, by depth".into(),
        x_label: "depth (edges from the reference)".into(),
        y_label: "age (us), sum over the path's edges".into(),
        log_x: true,
        log_y: true,
        series,
        legend: Corner::BottomRight,
    }
    .svg()
}
