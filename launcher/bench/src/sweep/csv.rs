//! The sweep's CSV files: one row per throughput run, per tree run, per tree level.

use std::fmt::Write;
use std::path::Path;

use anyhow::Context;

use crate::throughput::Throughput;
use crate::tree::Tree;

pub fn throughput(rows: &[Throughput]) -> String {
    let mut o = String::from(
        "agents,shape,steps,vehicle_steps_per_s,simulate_vehicle_steps_per_s,simulate_median_vehicle_steps_per_s,ratio_to_simulate,startup_s,wall_s,wall_s_is_bound,run_s\n",
    );
    for t in rows {
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{}",
            t.agents,
            t.shape,
            t.steps,
            t.vehicle_steps_per_s,
            t.simulate_vehicle_steps_per_s,
            t.simulate_median_vehicle_steps_per_s,
            t.ratio_to_simulate,
            t.startup_s,
            t.wall_s,
            t.wall_s_is_bound,
            t.run_s
        );
    }
    o
}

pub fn tree(rows: &[Tree]) -> String {
    let mut o = String::from(
        "shape,agents,depth,steps,speed,period_ns,startup_s,wall_s,missing_states,deadline_misses,edge_steps,deadline_miss_rate,median_edge_p50_ns,worst_edge_p99_ns,worst_edge_max_ns,deepest_path_p99_ns\n",
    );
    for t in rows {
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.shape,
            t.agents,
            t.depth,
            t.steps,
            t.speed,
            t.period_ns,
            t.startup_s,
            t.wall_s,
            t.missing_states,
            t.deadline_misses,
            t.edge_steps,
            t.deadline_miss_rate,
            t.median_edge_p50_ns,
            t.worst_edge_p99_ns,
            t.worst_edge_max_ns,
            t.deepest_path_p99_ns
        );
    }
    o
}

pub fn tree_levels(rows: &[Tree]) -> String {
    let mut o = String::from(
        "shape,agents,depth,edges,edge_p50_ns,edge_p99_ns,edge_max_ns,path_p50_ns,path_p99_ns,deadline_misses\n",
    );
    for t in rows {
        for l in &t.levels {
            let _ = writeln!(
                o,
                "{},{},{},{},{},{},{},{},{},{}",
                t.shape,
                t.agents,
                l.depth,
                l.edges,
                l.edge_p50_ns,
                l.edge_p99_ns,
                l.edge_max_ns,
                l.path_p50_ns,
                l.path_p99_ns,
                l.deadline_misses
            );
        }
    }
    o
}

pub fn write(dir: &Path, name: &str, text: &str) -> anyhow::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
}
