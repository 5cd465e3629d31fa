//! The quantities the figures draw, read from a trajectory: poses, twists, the
//! configuration relative to the reference, the terminal error, and angles unwrapped
//! over time. Missing or non-finite samples come back as `None` and are skipped.

use super::components::StateComponents;
use formation_core::scenario::{Parent, Scenario};
use formation_core::trajectory::Trajectory;
use formation_lie::{LieGroup, wrap_angle};

/// A drawn sample: (time, value).
pub type Point = (f64, f64);

/// The pose of `agent` at `step`, if recorded and finite.
pub fn pose<G: LieGroup>(trajectory: &Trajectory<G>, agent: usize, step: usize) -> Option<G> {
    let p = trajectory.get(agent, step)?.pose;
    p.is_finite().then_some(p)
}

/// The twist of `agent` at `step`, if recorded and finite.
pub fn twist<G: StateComponents>(
    trajectory: &Trajectory<G>,
    agent: usize,
    step: usize,
) -> Option<G::Tangent> {
    let t = trajectory.get(agent, step)?.twist;
    G::twist_is_finite(&t).then_some(t)
}

/// The step of tf, clamped to the recorded steps (`None` for an empty trajectory).
pub fn tf_step<G: LieGroup>(scenario: &Scenario<G>, trajectory: &Trajectory<G>) -> Option<usize> {
    let last = trajectory.len().checked_sub(1)?;
    Some(
        usize::try_from(scenario.steps_to_tf)
            .unwrap_or(usize::MAX)
            .min(last),
    )
}

/// `e = g_ref^-1 g_agent`, the configuration relative to the reference.
pub fn relative_to_reference<G: LieGroup>(
    trajectory: &Trajectory<G>,
    agent: usize,
    step: usize,
) -> Option<G> {
    let e = pose(trajectory, 0, step)?.between(&pose(trajectory, agent, step)?);
    e.is_finite().then_some(e)
}

/// `|log(e*^-1 g_j^-1 g_k)|` for vehicle `k` (its parent `j`) at `step`.
pub fn terminal_error<G: LieGroup>(
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    k: usize,
    step: usize,
) -> Option<f64> {
    let vehicle = scenario.vehicles.get(k)?;
    let parent = pose(trajectory, vehicle.parent.agent(), step)?;
    let own = pose(trajectory, k + 1, step)?;
    let offset = vehicle.desired.inverse().compose(&parent.between(&own));
    let norm = G::norm(offset.log());
    norm.is_finite().then_some(norm)
}

/// Every vehicle's desired configuration relative to the reference at tf: the
/// product of the desired offsets along its branch of the tree (`None` where a
/// parent is missing or comes later in `scenario.order`).
pub fn desired_relative_to_reference<G: LieGroup>(scenario: &Scenario<G>) -> Vec<Option<G>> {
    let mut out: Vec<Option<G>> = vec![None; scenario.vehicles.len()];
    for &k in &scenario.order {
        let Some(v) = scenario.vehicles.get(k) else {
            continue;
        };
        let base = match v.parent {
            Parent::Reference => Some(G::identity()),
            Parent::Vehicle(j) => out.get(j).copied().flatten(),
        };
        if let Some(slot) = out.get_mut(k) {
            *slot = base.map(|b| b.compose(&v.desired));
        }
    }
    out
}

/// `value(step)` at each of `steps` (increasing), with the time of the step.
pub fn sample<G: LieGroup>(
    trajectory: &Trajectory<G>,
    steps: &[usize],
    value: impl Fn(usize) -> Option<f64>,
) -> Vec<Point> {
    steps
        .iter()
        .filter_map(|&s| {
            value(s)
                .filter(|v| v.is_finite())
                .map(|v| (trajectory.time(s), v))
        })
        .collect()
}

/// The first `columns` components of `value(step)` sampled at `steps` (increasing),
/// one line per component, from one evaluation of `value` per step. The components
/// for which `angle(c)` holds are unwrapped through every step up to the last of
/// `steps`, so that a line never jumps at +-pi however coarse the sampling; without
/// angles only `steps` are evaluated. A non-finite component is skipped in its own
/// line (a missing value in every line).
pub fn sample_components<G: LieGroup, const N: usize>(
    trajectory: &Trajectory<G>,
    steps: &[usize],
    columns: usize,
    angle: impl Fn(usize) -> bool,
    value: impl Fn(usize) -> Option<[f64; N]>,
) -> Vec<Vec<Point>> {
    let columns = columns.min(N);
    let mut out = vec![Vec::with_capacity(steps.len()); columns];
    let Some(&last) = steps.last() else {
        return out;
    };
    let is_angle: Vec<bool> = (0..columns).map(angle).collect();
    let visit: Box<dyn Iterator<Item = usize>> = if is_angle.contains(&true) {
        Box::new(0..=last)
    } else {
        Box::new(steps.iter().copied())
    };
    let finite = |raw: Option<[f64; N]>, c: usize| raw.map(|r| r[c]).filter(|v| v.is_finite());
    let mut unwrapped: [Option<f64>; N] = [None; N];
    let mut wanted = steps.iter().peekable();
    for step in visit {
        let raw = value(step);
        for c in (0..columns).filter(|&c| is_angle[c]) {
            if let Some(v) = finite(raw, c) {
                unwrapped[c] = Some(match unwrapped[c] {
                    None => v,
                    Some(previous) => unwrap(previous, v),
                });
            }
        }
        while wanted.peek().is_some_and(|&&s| s < step) {
            wanted.next();
        }
        if wanted.peek() != Some(&&step) {
            continue;
        }
        wanted.next();
        let time = trajectory.time(step);
        for (c, line) in out.iter_mut().enumerate() {
            if let Some(v) = finite(raw, c) {
                line.push((
                    time,
                    if is_angle[c] {
                        unwrapped[c].unwrap_or(v)
                    } else {
                        v
                    },
                ));
            }
        }
    }
    out
}

/// The representative of `raw` (mod 2 pi) nearest to `previous`.
pub fn unwrap(previous: f64, raw: f64) -> f64 {
    previous + wrap_angle(raw - previous)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_core::trajectory::State;
    use formation_lie::{Se2, Twist};
    use std::f64::consts::PI;

    /// One angle through [`sample_components`].
    fn sample_angle(
        trajectory: &Trajectory<Se2>,
        steps: &[usize],
        angle: impl Fn(usize) -> Option<f64>,
    ) -> Vec<Point> {
        let mut lines =
            sample_components(trajectory, steps, 1, |_| true, |s| angle(s).map(|a| [a]));
        lines.pop().unwrap_or_default()
    }

    fn spinning(steps: usize, omega_dt: f64) -> Trajectory<Se2> {
        let mut pose = Se2::IDENTITY;
        let mut states = Vec::new();
        for _ in 0..steps {
            states.push(State {
                pose,
                twist: Twist::new(0.0, 0.0, omega_dt),
            });
            pose = pose
                .compose(&Se2::exp(Twist::new(0.0, 0.0, omega_dt)))
                .renormalized();
        }
        Trajectory::from_agents(vec!["reference".into()], 0.0, 1.0, vec![states])
            .expect("one agent")
    }

    #[test]
    fn unwrapped_angles_do_not_jump_even_when_sampled_coarsely() {
        let t = spinning(1001, 0.05);
        let steps: Vec<usize> = (0..=1000).step_by(100).collect();
        let raw = sample(&t, &steps, |s| pose(&t, 0, s).map(|p| p.theta()));
        let unwrapped = sample_angle(&t, &steps, |s| pose(&t, 0, s).map(|p| p.theta()));
        assert!(
            raw.windows(2).any(|w| w[1].1 < w[0].1),
            "the raw angle wraps"
        );
        assert_eq!(unwrapped.len(), steps.len());
        for (i, &(time, u)) in unwrapped.iter().enumerate() {
            assert!(
                (u - 0.05 * time).abs() < 1e-9,
                "sample {i}: {u} at t = {time}"
            );
        }
        assert!(unwrapped.last().is_some_and(|&(_, u)| u > 7.0 * PI));
    }

    #[test]
    fn non_finite_samples_are_skipped() {
        let mut t = spinning(10, 0.1);
        t[0][4].pose.x = f64::NAN;
        t[0][5].twist.vx = f64::INFINITY;
        let steps: Vec<usize> = (0..10).collect();
        let xs = sample(&t, &steps, |s| pose(&t, 0, s).map(|p| p.x));
        assert_eq!(xs.len(), 9);
        assert!(xs.iter().all(|&(time, _)| time != 4.0));
        let vx = sample(&t, &steps, |s| twist(&t, 0, s).map(|w| w.vx));
        assert_eq!(vx.len(), 9);
        let th = sample_angle(&t, &steps, |s| pose(&t, 0, s).map(|p| p.theta()));
        assert_eq!(th.len(), 9);
        assert!(
            (th[8].1 - 0.9).abs() < 1e-12,
            "unwrapping continues past the gap"
        );
        assert_eq!(sample(&t, &[42], |s| pose(&t, 0, s).map(|p| p.x)), vec![]);
    }

    #[test]
    fn components_are_sampled_together_and_only_angles_unwrapped() {
        let t = spinning(1001, 0.05);
        let steps: Vec<usize> = (0..=1000).step_by(100).collect();
        let poses = |s| pose(&t, 0, s).map(|p| [p.x, p.theta(), p.theta()]);
        let lines = sample_components(&t, &steps, 3, |c| c == 2, poses);
        assert_eq!(lines.len(), 3);
        assert_eq!(
            lines[0],
            sample(&t, &steps, |s| pose(&t, 0, s).map(|p| p.x))
        );
        assert_eq!(
            lines[1],
            sample(&t, &steps, |s| pose(&t, 0, s).map(|p| p.theta()))
        );
        assert_eq!(
            lines[2],
            sample_angle(&t, &steps, |s| pose(&t, 0, s).map(|p| p.theta()))
        );
        assert_ne!(
            lines[1], lines[2],
            "the raw angle wraps, the unwrapped one does not"
        );
        // A non-finite component leaves a gap in its own line only.
        let gap = sample_components(
            &t,
            &steps,
            2,
            |_| false,
            |s| Some([if s == 300 { f64::NAN } else { 1.0 }, 2.0]),
        );
        assert_eq!((gap[0].len(), gap[1].len()), (steps.len() - 1, steps.len()));
    }

    #[test]
    fn unwrap_picks_the_nearest_turn() {
        assert!((unwrap(3.0, -3.0) - (2.0 * PI - 3.0)).abs() < 1e-12);
        assert!((unwrap(-3.0, 3.0) - (3.0 - 2.0 * PI)).abs() < 1e-12);
        assert!((unwrap(10.0, 0.5) - (0.5 + 4.0 * PI)).abs() < 1e-12);
    }

    #[test]
    fn desired_offsets_compose_down_the_tree() {
        let s = crate::fixture::scenario(4, 10, 20);
        let d = desired_relative_to_reference(&s);
        assert_eq!(d[0], Some(s.vehicles[0].desired));
        let Parent::Vehicle(j) = s.vehicles[2].parent else {
            panic!("fixture: 3 follows 1")
        };
        let expected = s.vehicles[j].desired.compose(&s.vehicles[2].desired);
        assert_eq!(d[2], Some(expected));
    }
}
