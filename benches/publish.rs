//! Criterion benchmarks of one `StatePublisher::publish`, the step that the
//! observers' path (issue 12) lengthens: a deterministic batch of 512 states and a
//! realtime sample of one, with no observer slots (the path off), with two slots and
//! nobody attached (what every run pays), and with one observer attached that never
//! reads (a copy of every sample into its queue).
//!
//! `cargo bench --bench publish`. No subscriber of the state service: a lossless
//! publisher then never waits, so only the publisher's own work is timed.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use formation_runtime::lie::{Se2, Twist};
use formation_runtime::transport::{
    Delivery, ObserverSubscriber, RunNamespace, ServiceLimits, StateMsg, StatePublisher,
};

fn limits(batch: usize, buffer: usize, delivery: Delivery, observers: usize) -> ServiceLimits {
    ServiceLimits {
        buffer,
        max_batch: batch,
        observers,
        delivery,
        ..ServiceLimits::default()
    }
}

fn publish(c: &mut Criterion) {
    let ns = RunNamespace::fresh();
    {
        let node = ns.create_node("bench").expect("node");
        let state = StateMsg::new(0, 0.0, Se2::new(1.0, 2.0, 0.3), Twist::new(1.0, 0.0, 0.1));
        for (mode, batch, buffer, delivery) in [
            ("deterministic-512", 512, 4, Delivery::Lossless),
            ("realtime-1", 1, 64, Delivery::Latest),
        ] {
            let states = vec![state; batch];
            let mut g = c.benchmark_group(format!("publish/{mode}"));
            for (case, observers, attached) in [
                ("no-observer-slots", 0, false),
                ("2-slots-none-attached", 2, false),
                ("1-attached-never-reading", 2, true),
            ] {
                let agent = format!("{mode}-{case}");
                let lim = limits(batch, buffer, delivery, observers);
                let p = StatePublisher::create(&node, &agent, &lim).expect("publisher");
                let observer = attached.then(|| {
                    ObserverSubscriber::<StateMsg>::open(&node, &agent).expect("observer")
                });
                g.bench_function(case, |b| b.iter(|| p.publish(black_box(&states))));
                assert!(p.take_observer_fault().is_none());
                drop(observer);
            }
            g.finish();
        }
    }
    let _ = ns.wipe();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    targets = publish
}
criterion_main!(benches);
