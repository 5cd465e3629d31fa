//! The printed table of `bench throughput`.

use std::fmt::Write;

use super::Throughput;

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
    let _ = writeln!(
        out,
        "launch / simulate (best): {:.2}%",
        100.0 * t.ratio_to_simulate
    );
    let _ = writeln!(
        out,
        "start-up (first spawn to every agent connected): {:.3} s",
        t.startup_s
    );
    let _ = writeln!(out, "launch run (start to last exit): {:.3} s", t.run_s);
    out
}
