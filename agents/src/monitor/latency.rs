//! Per-edge message age and deadline misses, from what each vehicle reported about
//! the parent sample it used at every step.

use formation_runtime::RunGroup;
use formation_runtime::record::memory::{MemoryError, try_with_capacity};
use formation_runtime::record::{EdgeLatency, Input, percentile};
use formation_runtime::scenario::{Agent, Scenario};

/// `inputs[k + 1]` holds vehicle k's (parent step used, age on arrival) per step, in
/// step order.
pub fn edges<G: RunGroup>(
    scenario: &Scenario<G>,
    inputs: &[Vec<(u64, u64)>],
) -> Result<Vec<EdgeLatency>, MemoryError> {
    scenario
        .vehicles
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let used = &inputs[k + 1];
            let mut ages: Vec<u64> = try_with_capacity(used.len(), "one edge's message ages")?;
            let parent_step = |&(step, age): &(u64, u64)| match Input::of_vehicle_message(step, age)
            {
                Input::Parent { step, age_ns } => Some((step, age_ns)),
                _ => None,
            };
            ages.extend(used.iter().filter_map(parent_step).map(|(_, age)| age));
            // No parent sample at all (none yet, or coasting while down) is a miss.
            let missed = |(i, used): (usize, &(u64, u64))| {
                parent_step(used).is_none_or(|(input, _)| (i as u64).saturating_sub(input) > 2)
            };
            let deadline_misses = used.iter().enumerate().filter(|&x| missed(x)).count() as u64;
            let (mut run, mut longest) = (0u64, 0u64);
            for x in used.iter().enumerate() {
                run = if missed(x) { run + 1 } else { 0 };
                longest = longest.max(run);
            }
            Ok(EdgeLatency {
                parent: scenario.parent_id(v.parent).to_string(),
                child: v.id.clone(),
                samples: ages.len() as u64,
                p50_ns: percentile(&mut ages, 0.50),
                p99_ns: percentile(&mut ages, 0.99),
                max_ns: ages.iter().copied().max().unwrap_or(0),
                deadline_misses,
                outage_s: longest as f64 * scenario.dt,
                cross_host: scenario.placement.host_index(v.parent.into())
                    != scenario.placement.host_index(Agent::Vehicle(k)),
            })
        })
        .collect()
}
