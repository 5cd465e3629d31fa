//! The simulator and the record on SE(3) scenario files: every law and discretization
//! on `scenarios/se3-helix-4.toml` reaches e* at tf, `trajectory.csv` reads back with
//! the bits it was written with (quaternion sign chosen so that `qw >= 0`), and the
//! geodesic law's cost on `scenarios/se3-geodesic.toml` tends to its closed form.

use formation_core::control::{Discretization, LawKind};
use formation_core::scenario::{AnyScenario, Scenario, parse_any};
use formation_core::sim::simulate;
use formation_lie::{GroupKind, Se3};
use formation_record::{
    DesiredPose, RecordGroup, Report, Trajectory, write_csv, written_quaternion,
};
use std::path::{Path, PathBuf};

fn file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

/// The SE(3) scenario of `text`, read as if from `path`.
fn se3(text: &str, path: &Path) -> Scenario<Se3> {
    match parse_any(text, path).expect("valid scenario") {
        AnyScenario::Se3(s) => s,
        AnyScenario::Se2(_) => panic!("{}: not an SE(3) scenario", path.display()),
    }
}

/// `text` with `from` replaced, which must occur exactly once.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "{from:?}");
    text.replace(from, to)
}

/// `s` read again from its file's text with its law and step `dt`.
fn with_dt(s: &Scenario<Se3>, dt: &str) -> Scenario<Se3> {
    let text = helix_text(s.law.kind, s.law.discretization);
    se3(&edit(&text, "dt = 0.01", &format!("dt = {dt}")), &s.source)
}

/// se3-helix-4.toml with the law and discretization asked for.
fn helix(kind: LawKind, discretization: Discretization) -> Scenario<Se3> {
    let s = se3(&helix_text(kind, discretization), &file("se3-helix-4.toml"));
    assert_eq!((s.law.kind, s.law.discretization), (kind, discretization));
    s
}

fn helix_text(kind: LawKind, discretization: Discretization) -> String {
    let path = file("se3-helix-4.toml");
    let text = std::fs::read_to_string(&path).expect("se3-helix-4.toml");
    let law = match kind {
        LawKind::Smooth => "kind = \"smooth\"\ntau = 0.5".to_string(),
        other => format!("kind = \"{}\"", other.name()),
    };
    let text = edit(&text, "kind = \"switching\"", &law);
    edit(
        &text,
        "discretization = \"zoh\"",
        &format!("discretization = \"{}\"", discretization.name()),
    )
}

const LAWS: [LawKind; 4] = [
    LawKind::Switching,
    LawKind::OpenLoop,
    LawKind::Smooth,
    LawKind::Geodesic,
];
const DISCRETIZATIONS: [Discretization; 2] = [Discretization::Zoh, Discretization::Exact];

/// Eq. 24's error at tf by design (the smooth law plans for tf + tau): a fraction
/// `s = tau / (tf - t0 + tau)` of the initial error log is left,
/// `|log(e*^-1 exp(-s L0) e*)|` with `L0 = log(e* e0^-1)`.
fn smooth_residual(s: &Scenario<Se3>, k: usize) -> f64 {
    let v = &s.vehicles[k];
    let e0 = s.initial_pose(v.parent).between(&v.pose);
    let l0 = v.desired.compose(&e0.inverse()).log();
    let tau = 0.5;
    let fraction = tau / (s.tf - s.t0 + tau);
    v.desired
        .inverse()
        .compose(&Se3::exp(l0 * -fraction))
        .compose(&v.desired)
        .log()
        .norm()
}

#[test]
fn every_law_and_discretization_reaches_e_star_at_tf_on_the_helix() {
    for kind in LAWS {
        for discretization in DISCRETIZATIONS {
            let s = helix(kind, discretization);
            let trajectory = simulate(&s);
            let report = Report::evaluate(&s, &trajectory, "simulate");
            assert_eq!(report.group, GroupKind::Se3);
            assert_eq!(report.vehicles.len(), 4);
            for (k, v) in report.vehicles.iter().enumerate() {
                let e = v.terminal_error;
                let what = format!("{kind:?} {discretization:?} {}: terminal {e:e}", v.id);
                assert!(
                    e.is_finite() && v.cost.is_finite() && v.cost > 0.0,
                    "{what}"
                );
                if kind == LawKind::Smooth {
                    // By design the smooth law leaves a planned residual at tf.
                    let residual = smooth_residual(&s, k);
                    assert!(residual > 10.0 * s.tolerance, "{what}: residual {residual}");
                    let bound = match discretization {
                        Discretization::Exact => 1e-9 * residual,
                        Discretization::Zoh => 0.05 * residual,
                    };
                    assert!((e - residual).abs() < bound, "{what} vs {residual}");
                    assert!(
                        v.final_error < s.tolerance,
                        "{what}: final {}",
                        v.final_error
                    );
                    continue;
                }
                if (kind, discretization) == (LawKind::OpenLoop, Discretization::Zoh) {
                    // Open loop under the hold misses at first order in dt, by design
                    // (as on SE(2), paper-example-1-open-loop.toml): half with dt/2.
                    let finer = with_dt(&s, "0.005");
                    let trajectory = simulate(&finer);
                    let half = Report::evaluate(&finer, &trajectory, "simulate").vehicles[k]
                        .terminal_error;
                    let ratio = e / half;
                    assert!((1.8..2.2).contains(&ratio), "{what}, dt/2 {half:e}");
                    assert!(e < 0.05, "{what}");
                    continue;
                }
                assert!(e <= s.tolerance, "{what}");
                if discretization == Discretization::Exact {
                    assert!(e < 1e-9, "{what}");
                }
            }
            let by_design = kind == LawKind::Smooth
                || (kind, discretization) == (LawKind::OpenLoop, Discretization::Zoh);
            assert_eq!(report.passed, !by_design, "{kind:?} {discretization:?}");
        }
    }
}

/// The numbers of one row after `step,t,id`.
fn fields(line: &str) -> Vec<f64> {
    line.split(',')
        .skip(3)
        .map(|f| f.parse::<f64>().expect("a number"))
        .collect()
}

#[test]
fn an_se3_trajectory_file_reads_back_bit_for_bit_with_qw_non_negative() {
    // The helix turns the reference by 2.5 rad in all; spun faster (6 rad) its
    // quaternion passes qw = 0 and is written negated from then on.
    let spun = {
        let text = helix_text(LawKind::Switching, Discretization::Exact);
        se3(
            &edit(&text, "wy = 0.0, wz = -0.15 }", "wy = 0.0, wz = -0.6 }"),
            &file("se3-helix-4.toml"),
        )
    };
    let cases = [
        ("zoh", helix(LawKind::Switching, Discretization::Zoh), false),
        (
            "exact",
            helix(LawKind::Switching, Discretization::Exact),
            false,
        ),
        ("spun", spun, true),
    ];
    for (name, s, turns_past_pi) in cases {
        let trajectory = simulate(&s);
        let mut bytes = Vec::new();
        write_csv(&trajectory, &mut bytes).expect("csv");
        let text = String::from_utf8(bytes).expect("utf-8");
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("step,t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz")
        );
        assert_eq!(
            <Se3 as RecordGroup>::CSV_HEADER,
            text.lines().next().unwrap()
        );
        let agents = trajectory.ids.len();
        let mut flipped = 0;
        let mut rows = 0;
        for (n, line) in lines.enumerate() {
            let (step, agent) = (n / agents, n % agents);
            let prefix = format!(
                "{step},{},{},",
                trajectory.time(step),
                trajectory.ids[agent]
            );
            assert!(line.starts_with(&prefix), "line {}: {line}", n + 2);
            let got = fields(line);
            let state = &trajectory[agent][step];
            let q = written_quaternion(state.pose.q);
            if q != state.pose.q {
                flipped += 1;
            }
            let want: Vec<f64> = state
                .pose
                .p
                .iter()
                .chain(&q)
                .chain(&state.twist.v)
                .chain(&state.twist.w)
                .copied()
                .collect();
            let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "line {}: {line}", n + 2);
            assert!(
                got[3] >= 0.0 && !got[3].is_sign_negative(),
                "qw < 0: {line}"
            );
            // The written quaternion is the pose's rotation: the same matrix.
            let back = Se3 {
                q: [got[3], got[4], got[5], got[6]],
                p: [got[0], got[1], got[2]],
            };
            assert_eq!(back.matrix(), state.pose.matrix(), "line {}", n + 2);
            rows += 1;
        }
        assert_eq!(rows, agents * trajectory.len());
        eprintln!("{name}: {flipped} of {rows} rows written with -q");
        assert_eq!(flipped > 0, turns_past_pi, "{name}: {flipped} rows with -q");
    }
}

#[test]
fn written_quaternions_have_qw_non_negative_and_keep_their_rotation() {
    let q = [-0.5, 0.5, -0.5, 0.5];
    assert_eq!(written_quaternion(q), [0.5, -0.5, 0.5, -0.5]);
    assert_eq!(
        written_quaternion([0.6, 0.8, 0.0, 0.0]),
        [0.6, 0.8, 0.0, 0.0]
    );
    let negative_zero = written_quaternion([-0.0, 1.0, 0.0, 0.0]);
    assert!(!negative_zero[0].is_sign_negative());
    assert_eq!(negative_zero[1], -1.0);
}

#[test]
fn the_se3_report_gives_e_star_as_position_and_quaternion() {
    let s = helix(LawKind::Geodesic, Discretization::Exact);
    let report = Report::evaluate(&s, &simulate(&s), "simulate");
    let json = serde_json::to_string_pretty(&report).expect("json");
    assert!(
        json.starts_with("{\n  \"group\": \"SE3\",\n  \"scenario\": \"se3-helix-4\","),
        "{json}"
    );
    for v in &report.vehicles {
        match v.desired {
            DesiredPose::Se3(d) => {
                assert_eq!(
                    [d.x, d.y, d.z, d.qw, d.qx, d.qy, d.qz],
                    [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
                )
            }
            DesiredPose::Se2(d) => panic!("{}: SE(2) e* {d:?}", v.id),
        }
    }
    let back: Report = serde_json::from_str(&json).expect("reads back");
    assert_eq!(back, report);
}

/// se3-geodesic.toml with `law` in place of the geodesic law and step `dt`.
fn geodesic_file(kind: LawKind, dt: &str) -> Scenario<Se3> {
    let path = file("se3-geodesic.toml");
    let text = std::fs::read_to_string(&path).expect("se3-geodesic.toml");
    let text = edit(
        &text,
        "kind = \"geodesic\"",
        &format!("kind = \"{}\"", kind.name()),
    );
    let text = edit(&text, "dt = 0.01", &format!("dt = {dt}"));
    se3(&text, &path)
}

/// The geodesic's cost `(|dp|^2 + phi^2) / (2T)` of vehicle `k`, `dp` the offset
/// of e(t0) from e* and phi the angle of `R_e(t0)^T R*`.
fn closed_form(s: &Scenario<Se3>, k: usize) -> f64 {
    let v = &s.vehicles[k];
    let e0 = s.initial_pose(v.parent).between(&v.pose);
    let squared = |a: [f64; 3]| a.iter().map(|c| c * c).sum::<f64>();
    let dp: [f64; 3] = std::array::from_fn(|i| v.desired.p[i] - e0.p[i]);
    (squared(dp) + squared(e0.between(&v.desired).rotation_log())) / (2.0 * (s.tf - s.t0))
}

fn costs(s: &Scenario<Se3>) -> Vec<f64> {
    let trajectory: Trajectory<Se3> = simulate(s);
    let report = Report::evaluate(s, &trajectory, "simulate");
    assert!(report.passed, "{:?}", report.vehicles);
    report.vehicles.iter().map(|v| v.cost).collect()
}

#[test]
fn the_geodesic_cost_on_se3_geodesic_tends_to_its_closed_form() {
    let (coarse, fine) = (
        geodesic_file(LawKind::Geodesic, "0.01"),
        geodesic_file(LawKind::Geodesic, "0.005"),
    );
    let (jc, jf) = (costs(&coarse), costs(&fine));
    for k in 0..coarse.vehicles.len() {
        let closed = closed_form(&coarse, k);
        let gap = |j: f64| (j - closed).abs() / closed;
        // The cost samples the feed-forward of the moving reference at the start of
        // each step: a first-order term, halved with dt (as laws_se3.rs finds), and
        // removed by Richardson's 2 J(dt/2) - J(dt).
        let ratio = gap(jc[k]) / gap(jf[k]);
        assert!(
            (1.8..2.2).contains(&ratio),
            "v{}: {} {} vs {closed}",
            k + 1,
            jc[k],
            jf[k]
        );
        assert!(gap(jc[k]) < 0.05, "v{}: {} vs {closed}", k + 1, jc[k]);
        let extrapolated = 2.0 * jf[k] - jc[k];
        assert!(
            gap(extrapolated) < 0.1 * gap(jf[k]),
            "v{}: extrapolated {extrapolated} vs {closed}",
            k + 1
        );
        eprintln!(
            "v{}: closed form {closed}, dt 0.01 {}, dt 0.005 {}, extrapolated {extrapolated}",
            k + 1,
            jc[k],
            jf[k]
        );
    }
    // The paper's law on the same file costs more: both offsets cross their
    // rotation axes.
    let paper = costs(&geodesic_file(LawKind::Switching, "0.01"));
    for k in 0..paper.len() {
        assert!(
            paper[k] > jc[k],
            "v{}: paper {} vs geodesic {}",
            k + 1,
            paper[k],
            jc[k]
        );
    }
}
