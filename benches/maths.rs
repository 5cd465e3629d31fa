//! Criterion benchmarks of the maths on every vehicle's step: SE(2) exp, log, Ad and
//! compose, one evaluation of each law in both discretizations, and nalgebra's
//! general 3x3 matrix exponential on the same twist as the closed-form exp; and the
//! same group operations and law evaluations on SE(3) (the same generic laws), with
//! nalgebra's general 4x4 matrix exponential.
//!
//! `cargo bench --bench maths` (`-- se3` for the SE(3) group alone, `-- law` for the
//! laws on both groups). Targets of the issue: SE(2) exp, log, Ad each under 30 ns,
//! one law evaluation under 150 ns, the closed-form exp at least 10x faster than the
//! general matrix exponential; SE(3) exp and log each under 60 ns.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use formation_runtime::control::{Controller, Discretization, Law, LawKind, Timing};
use formation_runtime::lie::{LieGroup, Se2, Se3, Twist, Twist3};
use nalgebra::{Matrix3, Matrix4};

/// A twist with a turn large enough to leave the small-angle series.
const XI: Twist = Twist::new(0.8, -0.3, 0.9);

fn pose() -> Se2 {
    Se2::new(1.2, -0.7, 0.9)
}

/// An SE(3) twist turning 1.15 rad about an oblique axis, outside the series.
const XI3: Twist3 = Twist3::new([0.8, -0.3, 0.5], [0.4, 0.9, -0.6]);

fn lie(c: &mut Criterion) {
    let mut g = c.benchmark_group("se2");
    let (a, b) = (pose(), Se2::new(-0.4, 2.1, -2.3));
    g.bench_function("exp", |bench| bench.iter(|| Se2::exp(black_box(XI))));
    g.bench_function("log", |bench| bench.iter(|| black_box(&a).log()));
    g.bench_function("adjoint", |bench| {
        bench.iter(|| black_box(&a).adjoint(black_box(XI)))
    });
    g.bench_function("compose", |bench| {
        bench.iter(|| black_box(&a).compose(black_box(&b)))
    });
    g.finish();
}

fn lie3(c: &mut Criterion) {
    let mut g = c.benchmark_group("se3");
    let a = Se3::new([1.2, -0.7, 0.4], 0.3, -0.5, 0.9);
    let b = Se3::new([-0.4, 2.1, 1.0], -1.1, 0.4, -2.3);
    g.bench_function("exp", |bench| bench.iter(|| Se3::exp(black_box(XI3))));
    g.bench_function("log", |bench| bench.iter(|| black_box(&a).log()));
    g.bench_function("adjoint", |bench| {
        bench.iter(|| black_box(&a).adjoint(black_box(XI3)))
    });
    g.bench_function("compose", |bench| {
        bench.iter(|| black_box(&a).compose(black_box(&b)))
    });
    let hat = Matrix4::from_row_slice(&XI3.hat().concat());
    g.bench_function("nalgebra_matrix4_exp", |bench| {
        bench.iter(|| black_box(&hat).exp())
    });
    g.finish();
}

fn exp_against_general(c: &mut Criterion) {
    let mut g = c.benchmark_group("exp_vs_general");
    let hat = Matrix3::from_row_slice(&XI.hat().concat());
    g.bench_function("se2_closed_form", |bench| {
        bench.iter(|| Se2::exp(black_box(XI)))
    });
    g.bench_function("nalgebra_matrix3_exp", |bench| {
        bench.iter(|| black_box(&hat).exp())
    });
    g.finish();
}

/// One evaluation of every law in both discretizations, at step 100 of 500 to tf,
/// in the criterion group `group`.
fn law_evaluations<G: LieGroup>(
    c: &mut Criterion,
    group: &str,
    (desired, parent, own): (G, G, G),
    parent_twist: G::Tangent,
) {
    let timing = Timing {
        t0: 0.0,
        tf: 5.0,
        dt: 0.01,
        steps_to_tf: 500,
    };
    let initial = parent.between(&own);
    let mut g = c.benchmark_group(group);
    for kind in [
        LawKind::Switching,
        LawKind::OpenLoop,
        LawKind::Smooth,
        LawKind::Geodesic,
    ] {
        for discretization in [Discretization::Zoh, Discretization::Exact] {
            let law = Law {
                kind,
                alpha: 0.6,
                tau: 1.0,
                discretization,
            };
            let controller = Controller::new(law, timing, desired, initial);
            let name = format!("{}-{}", kind.name(), discretization.name());
            g.bench_function(name, |bench| {
                bench.iter(|| {
                    black_box(&controller).twist(
                        black_box(100),
                        black_box(&own),
                        black_box(&parent),
                        black_box(parent_twist),
                    )
                })
            });
        }
    }
    g.finish();
}

fn laws(c: &mut Criterion) {
    let poses = (
        Se2::new(-1.5, 1.2, 0.2),
        Se2::new(0.5, 0.3, 1.0),
        Se2::new(-2.0, 3.0, -0.4),
    );
    law_evaluations(c, "law", poses, Twist::new(1.0, 0.0, -0.15));
}

/// The same laws on SE(3): the poses of the SE(2) benches lifted off the plane with
/// roll and pitch, the parent on the climbing helix.
fn laws3(c: &mut Criterion) {
    let poses = (
        Se3::new([-1.5, 1.2, 0.4], 0.1, -0.2, 0.2),
        Se3::new([0.5, 0.3, 1.0], 0.3, 0.2, 1.0),
        Se3::new([-2.0, 3.0, -0.5], -0.4, 0.35, -0.4),
    );
    let helix = Twist3::new([1.0, 0.0, 0.2], [0.0, 0.0, -0.15]);
    law_evaluations(c, "law_se3", poses, helix);
}

criterion_group! {
    name = maths;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = lie, lie3, exp_against_general, laws, laws3
}
criterion_main!(maths);
