//! The estimate, the limit check and the fallible allocations.

use super::limits::{cgroup_v2_path, mem_available, memory_max};
use super::*;
use crate::trajectory::Trajectory;
use formation_lie::Se2;

fn example_3() -> Scenario<Se2> {
    let text = include_str!("../../../../../scenarios/paper-example-3.toml");
    crate::scenario::parse(text, std::path::Path::new("example-3.toml")).expect("valid")
}

fn with_steps(steps_total: u64) -> Scenario<Se2> {
    let mut s = example_3();
    s.steps_total = steps_total;
    s
}

#[test]
fn the_estimate_is_bytes_per_agent_step_times_agents_and_steps() {
    let s = with_steps(10_000_000);
    let e = Estimate::of(&s, Holder::Simulate);
    assert_eq!((e.agents, e.steps), (5, 10_000_001));
    assert_eq!(TRAJECTORY_BYTES_PER_AGENT_STEP, 56);
    assert_eq!(e.bytes, 5 * 10_000_001 * 56 + FIXED_BYTES);
    let m = Estimate::of(&s, Holder::Monitor { realtime: false });
    assert_eq!(MONITOR_BYTES_PER_AGENT_STEP, 73);
    assert_eq!(
        m.fixed_bytes,
        MONITOR_FIXED_BYTES + 5 * MONITOR_BYTES_PER_AGENT
    );
    assert_eq!(m.bytes, 5 * 10_000_001 * 73 + m.fixed_bytes);
    // Realtime: the receive times (8 bytes per agent-step) and one edge's ages.
    let r = Estimate::of(&s, Holder::Monitor { realtime: true });
    assert_eq!(REALTIME_BYTES_PER_AGENT_STEP, 8);
    assert_eq!(r.bytes, m.bytes + 5 * 10_000_001 * 8 + 10_000_001 * 8);
}

#[test]
fn a_run_over_the_tightest_limit_is_refused_naming_it_and_the_estimate() {
    let s = with_steps(10_000_000);
    let e = Estimate::of(&s, Holder::Simulate);
    let limits = [
        Limit {
            what: "a loose limit",
            bytes: e.bytes * 2,
        },
        Limit {
            what: "a tight limit",
            bytes: e.bytes - 1,
        },
    ];
    let err = check(&s, e, &limits).expect_err("over the tight limit");
    assert!(err.is_bad_input());
    let text = err.to_string();
    assert!(text.contains("a tight limit"), "{text}");
    assert!(text.contains("example-3.toml"), "{text}");
    assert!(text.contains(&human(e.bytes)), "{text}");
    assert!(
        text.contains("5 agents x 10000001 steps x 56 bytes, plus 32.0 MiB fixed"),
        "{text}"
    );
    assert_eq!(check(&s, e, &limits[..1]).expect("fits"), e);
    assert_eq!(check(&s, e, &[]).expect("no limit known"), e);
}

#[test]
fn an_allocation_that_cannot_succeed_is_an_error_not_an_abort() {
    // More than the 128 TiB of a process's address space, and more than isize::MAX.
    let e = try_filled(1 << 45, State::<Se2>::default(), "a test").expect_err("1.75 PiB");
    assert!(
        matches!(e, MemoryError::OutOfMemory { what: "a test", .. }),
        "{e}"
    );
    assert!(!e.is_bad_input());
    assert!(try_filled(usize::MAX / 2, 0u64, "overflow").is_err());
    assert_eq!(try_filled(3, 7u8, "small").expect("small"), [7, 7, 7]);
}

#[test]
fn a_trajectory_too_large_for_memory_fails_as_a_typed_error() {
    let e = Trajectory::try_new(&with_steps(1 << 45)).expect_err("1.75 PiB per agent");
    assert!(
        e.to_string().starts_with("out of memory: cannot allocate"),
        "{e}"
    );
    let t = Trajectory::try_new(&example_3()).expect("a small one");
    assert_eq!((t.ids.len(), t.len()), (5, 1001));
}

#[test]
fn limits_are_read_from_their_files() {
    let meminfo = "MemTotal:       24683512 kB\nMemFree: 1 kB\nMemAvailable:   24097532 kB\n";
    assert_eq!(mem_available(meminfo), Some(24_097_532 * 1024));
    assert_eq!(mem_available("MemTotal: 1 kB\n"), None);
    assert_eq!(
        cgroup_v2_path("4:memory:/x\n0::/user.slice/a.scope\n"),
        Some("/user.slice/a.scope")
    );
    assert_eq!(cgroup_v2_path("4:memory:/x\n"), None);
    assert_eq!(memory_max("1073741824\n"), Some(1 << 30));
    assert_eq!(memory_max("max\n"), None);
    assert_eq!(human(1536), "1.5 KiB");
    assert_eq!(human(100), "100 bytes");
}

#[test]
fn this_process_has_at_least_one_known_limit() {
    // /proc/meminfo exists on every Linux.
    assert!(limits().iter().any(|l| l.bytes > 0), "{:?}", limits());
}
