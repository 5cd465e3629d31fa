//! The printed table of `bench throughput`.

use std::fmt::Write;

use super::{AcrossHosts, Throughput};

pub fn render(t: &Throughput) -> String {
    let mut out = String::new();
    let vehicle_steps = t.agents as u64 * (t.steps + 1);
    let _ = writeln!(
        out,
        "throughput: {} tree of {} vehicles, {} steps ({} vehicle-steps), seed {}, deterministic",
        t.shape, t.agents, t.steps, vehicle_steps, t.seed
    );
    let _ = writeln!(
        out,
        "{:<34} {:>16} {:>12}",
        "", "vehicle-steps/s", "seconds"
    );
    let _ = writeln!(
        out,
        "{:<34} {:>16.4e} {:>12.6}",
        format!("launch ({} processes)", t.agents + 2),
        t.vehicle_steps_per_s,
        t.wall_s
    );
    if t.wall_s_is_bound {
        let _ = writeln!(
            out,
            "  (the run took under the 50 ms start margin: its time is an upper bound, its rate a lower bound)"
        );
    }
    let sim = |rate: f64| vehicle_steps as f64 / rate;
    let _ = writeln!(
        out,
        "{:<34} {:>16.4e} {:>12.6}",
        format!("simulate, best of {}", t.simulate_repetitions),
        t.simulate_vehicle_steps_per_s,
        sim(t.simulate_vehicle_steps_per_s)
    );
    let _ = writeln!(
        out,
        "{:<34} {:>16.4e} {:>12.6}",
        "simulate, median",
        t.simulate_median_vehicle_steps_per_s,
        sim(t.simulate_median_vehicle_steps_per_s)
    );
    let floors = [
        ("floor (batches passed on)", &t.floor),
        ("floor, journaled", &t.floor_with_journal),
    ];
    for (name, f) in floors.iter().filter_map(|(n, f)| Some((n, f.as_ref()?))) {
        let _ = writeln!(
            out,
            "{name:<34} {:>16.4e} {:>12.6}",
            f.vehicle_steps_per_s, f.wall_s
        );
    }
    let _ = writeln!(
        out,
        "launch / simulate (best): {:.2}%",
        100.0 * t.ratio_to_simulate
    );
    if let Some(f) = &t.floor {
        let _ = writeln!(
            out,
            "floor / simulate (best): {:.2}%; launch / floor: {:.2}%",
            100.0 * f.ratio_to_simulate,
            100.0 * f.launch_ratio_to_floor
        );
        let _ = writeln!(
            out,
            "the most a launch can reach here: {:.2}% of simulate (at least the floor's wall time, and the floor's CPU plus simulate's on {} cores)",
            100.0 * f.bound_ratio_to_simulate,
            f.cores
        );
    }
    if let Some(f) = &t.floor_with_journal {
        let _ = writeln!(
            out,
            "journaled floor / simulate (best): {:.2}%; the most a launch can reach with its journal: {:.2}% of simulate",
            100.0 * f.ratio_to_simulate,
            100.0 * f.bound_ratio_to_simulate
        );
    }
    render_cpu(&mut out, t);
    let roles: Vec<String> = t
        .startup_cpu
        .iter()
        .map(|(role, r)| {
            format!(
                "{role} x{} {:.2} ms ({:.0}% system; {:.0} page faults)",
                r.processes,
                r.cpu_per_process_ms,
                100.0 * r.system_per_process_ms / r.cpu_per_process_ms.max(1e-9),
                r.minor_faults_per_process
            )
        })
        .collect();
    let _ = writeln!(
        out,
        "start-up CPU per process (its creation to its loop, user + system): {}",
        roles.join("; ")
    );
    let phased: Vec<String> = t
        .startup_cpu
        .iter()
        .filter(|(_, r)| !r.phases.is_empty())
        .map(|(role, r)| {
            let phases: Vec<String> = r
                .phases
                .iter()
                .map(|p| {
                    format!(
                        "{} {:.2} ({:.0})",
                        p.phase, p.cpu_per_process_ms, p.minor_faults_per_process
                    )
                })
                .collect();
            format!("{role}: {}", phases.join(", "))
        })
        .collect();
    if !phased.is_empty() {
        let _ = writeln!(
            out,
            "start-up CPU by phase, ms per process (page faults): {}",
            phased.join("; ")
        );
    }
    let _ = writeln!(
        out,
        "start-up (first spawn to every agent connected): {:.3} s",
        t.startup_s
    );
    let _ = writeln!(out, "launch run (start to last exit): {:.3} s", t.run_s);
    if let Some(h) = &t.across_hosts {
        render_hosts(&mut out, t, h);
    }
    out
}

/// CPU per process-tick by role, the launch's and (with --floor) both floors'.
fn render_cpu(out: &mut String, t: &Throughput) {
    let _ = writeln!(
        out,
        "CPU per process-tick (the loops', user + system; wake-ups per process-tick; page faults in the loop):"
    );
    let mut rows: Vec<(&str, &super::CpuSummary)> = vec![("launch", &t.cpu)];
    for (name, f) in [
        ("floor", &t.floor),
        ("floor, journaled", &t.floor_with_journal),
    ] {
        if let Some(f) = f {
            rows.push((name, &f.cpu));
        }
    }
    for (name, summary) in rows {
        let roles: Vec<String> = summary
            .by_role
            .iter()
            .map(|(role, r)| {
                format!(
                    "{role} x{} {:.0} ns ({:.0}% system, {:.2} wake-ups; {:.0} page faults per process)",
                    r.processes,
                    r.cpu_per_process_tick_ns,
                    100.0 * r.system_per_process_tick_ns / r.cpu_per_process_tick_ns.max(1e-9),
                    r.wakeups_per_process_tick,
                    r.minor_faults_per_process
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "  {name:<7} all {:.0} ns: {}",
            summary.per_process_tick_ns,
            roles.join("; ")
        );
    }
}

fn render_hosts(out: &mut String, t: &Throughput, h: &AcrossHosts) {
    let per_host = crate::per_host(&h.vehicles_per_host);
    let _ = writeln!(
        out,
        "across {} hosts on this machine (vehicles per host: {}; {} edges cross hosts, {} of them in the tree), {} pair(s) of launches:",
        h.hosts,
        per_host,
        h.cross_host_edges,
        h.cross_host_tree_edges,
        h.pairs.len()
    );
    let _ = writeln!(
        out,
        "{:>4} {:>14} {:>14} {:>9} {:>16} {:>16}",
        "pair", "1 host run s", "split run s", "ratio", "1 host start-up", "split start-up"
    );
    for (i, p) in h.pairs.iter().enumerate() {
        let _ = writeln!(
            out,
            "{:>4} {:>14.6} {:>14.6} {:>8.2}x {:>14.3} s {:>14.3} s",
            i + 1,
            p.single_host_wall_s,
            p.wall_s,
            p.ratio,
            p.single_host_startup_s,
            p.startup_s
        );
    }
    let _ = writeln!(
        out,
        "launch on {} hosts ({} processes): {:.4e} vehicle-steps/s; on 1 host ({} processes): {:.4e} (medians)",
        h.hosts,
        t.agents + 2 + h.hosts,
        h.vehicle_steps_per_s,
        t.agents + 2,
        h.single_host_vehicle_steps_per_s
    );
    let _ = writeln!(
        out,
        "{} hosts / 1 host: {:.2}x (median of the pairs){}",
        h.hosts,
        h.ratio_to_single_host,
        if h.passed {
            ""
        } else {
            "; a split launch missed the tolerance"
        }
    );
}
