//! The baseline: `formation simulate`'s loop (`sim::simulate`) timed in this process
//! on the same scenario, several times.

use formation_runtime::lie::Se2;
use std::hint::black_box;
use std::time::{Duration, Instant};

use formation_runtime::scenario::Scenario;
use formation_runtime::sim;

/// Best and median wall time of the repetitions.
#[derive(Debug, Clone, Copy)]
pub struct Timed {
    pub repetitions: usize,
    pub best_s: f64,
    pub median_s: f64,
}

/// How many times to run: at least `min_reps`, and until `min_total` has passed
/// (at most `max_reps`).
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    pub min_reps: usize,
    pub max_reps: usize,
    pub min_total: Duration,
}

impl Budget {
    pub const FULL: Budget = Budget {
        min_reps: 7,
        max_reps: 200,
        min_total: Duration::from_millis(500),
    };
    pub const QUICK: Budget = Budget {
        min_reps: 5,
        max_reps: 50,
        min_total: Duration::from_millis(100),
    };
}

pub fn time_simulate(scenario: &Scenario<Se2>, budget: Budget) -> Timed {
    let mut times = Vec::with_capacity(budget.min_reps);
    let began = Instant::now();
    while times.len() < budget.min_reps
        || (began.elapsed() < budget.min_total && times.len() < budget.max_reps)
    {
        let t = Instant::now();
        let trajectory = sim::simulate(black_box(scenario));
        black_box(&trajectory);
        times.push(t.elapsed().as_secs_f64());
        drop(trajectory);
    }
    times.sort_by(f64::total_cmp);
    Timed {
        repetitions: times.len(),
        best_s: times[0],
        median_s: times[times.len() / 2],
    }
}
