//! The sweep's three charts from a few hand-made measurements: every series, target
//! and axis label is there, drawn by record::plot's chart.

use super::plots;
use crate::throughput::Throughput;
use crate::tree::{Level, Tree};

fn throughput(agents: usize, launch: f64, simulate: f64, startup_s: f64) -> Throughput {
    Throughput {
        agents,
        steps: 200,
        shape: "binary",
        seed: 1,
        vehicle_steps_per_s: launch,
        simulate_vehicle_steps_per_s: simulate,
        simulate_median_vehicle_steps_per_s: simulate,
        simulate_repetitions: 7,
        ratio_to_simulate: launch / simulate,
        startup_s,
        wall_s: 0.01,
        report_wall_s: 0.01,
        wall_s_is_bound: false,
        run_s: 0.02,
        passed: true,
        across_hosts: None,
        floor: None,
        floor_with_journal: None,
        cpu: Default::default(),
        startup_cpu: Default::default(),
    }
}

fn level(depth: usize, path_p50_ns: u64, path_p99_ns: u64) -> Level {
    Level {
        depth,
        edges: 1,
        edge_p50_ns: path_p50_ns,
        edge_p99_ns: path_p99_ns,
        edge_max_ns: path_p99_ns,
        deadline_misses: 0,
        path_p50_ns,
        path_p99_ns,
    }
}

fn tree(shape: &'static str, agents: usize, levels: Vec<Level>) -> Tree {
    Tree {
        shape,
        agents,
        seed: 1,
        seconds: 1.0,
        speed: 1.0,
        steps: 100,
        depth: levels.len(),
        period_ns: 1e7,
        rt_priority: None,
        startup_s: 0.05 * agents as f64,
        wall_s: 1.0,
        missing_states: 0,
        rejected_states: 0,
        deadline_misses: 0,
        edge_steps: agents as u64 * 101,
        deadline_miss_rate: 0.0,
        median_edge_p50_ns: 0,
        worst_edge_p99_ns: 0,
        worst_edge_max_ns: 0,
        deepest_path_p99_ns: 0,
        cpu_per_process_tick_ns: 2.0,
        floor_cpu_per_process_tick_ns: Some(1.0),
        cpu_ratio_to_floor: Some(2.0),
        wakeups_per_process_tick: 1.0,
        floor_wakeups_per_process_tick: Some(1.0),
        floor_worst_edge_p99_ns: Some(1),
        board_floor: None,
        cpu_by_role: Default::default(),
        wakeups_by_role: Default::default(),
        cpu: Default::default(),
        floor_cpu: Some(Default::default()),
        passed: true,
        levels,
        edges: Vec::new(),
        across_hosts: None,
    }
}

fn rows() -> (Vec<Throughput>, Vec<Tree>) {
    let throughputs = vec![
        throughput(1, 7e5, 1e7, 0.007),
        throughput(4, 1e6, 1.3e7, 0.017),
    ];
    let trees = vec![
        tree("chain", 1, vec![level(1, 80_000, 250_000)]),
        tree(
            "chain",
            4,
            (1..=4)
                .map(|d| level(d, 80_000 * d as u64, 250_000 * d as u64))
                .collect(),
        ),
        tree("star", 4, vec![level(1, 50_000, 160_000)]),
    ];
    (throughputs, trees)
}

fn assert_has(doc: &str, texts: &[&str]) {
    assert!(doc.starts_with("<?xml") && doc.ends_with("</svg>\n"));
    for text in texts {
        assert!(
            doc.contains(&format!(">{text}</text>")),
            "no {text:?} in\n{doc}"
        );
    }
}

#[test]
fn throughput_chart_has_both_rates() {
    let (throughputs, _) = rows();
    let doc = plots::throughput(&throughputs);
    assert_has(
        &doc,
        &[
            "Deterministic throughput, binary trees",
            "launch (first step to last state recorded)",
            "simulate, one process (best repetition)",
            "vehicles (one process each)",
        ],
    );
    assert_eq!(doc.matches("class=\"point\"").count(), 2 * 2);
}

#[test]
fn startup_chart_has_every_shape_measured_and_the_target() {
    let (throughputs, trees) = rows();
    let doc = plots::startup(&throughputs, &trees);
    assert_has(
        &doc,
        &[
            "deterministic (bench throughput)",
            "realtime chain (bench tree)",
            "realtime star (bench tree)",
            "target: 3 s at 256 vehicles",
        ],
    );
    assert!(
        !doc.contains("realtime binary"),
        "no binary tree was measured"
    );
    // 2 throughput rows, 2 chains, 1 star; the target has no dots.
    assert_eq!(doc.matches("class=\"point\"").count(), 2 + 2 + 1);
}

#[test]
fn latency_chart_uses_the_largest_tree_of_each_shape() {
    let (_, trees) = rows();
    let doc = plots::latency(&trees);
    assert_has(
        &doc,
        &[
            "chain of 4: path p50",
            "chain of 4: path p99",
            "star of 4: path p99",
            "control period (10000 us)",
            "target: edge p99 &lt; 1 ms",
        ],
    );
    assert!(!doc.contains("chain of 1:"));
    // p50 and p99 at 4 depths of the chain and 1 of the star.
    assert_eq!(doc.matches("class=\"point\"").count(), 2 * 4 + 2);
}
