//! One vehicle's body, stepped: what it measures, what it applies, where it moves.
//!
//! Per step `i` (`t_i = t0 + i dt`), exactly as in the scenario's `[plant]`:
//! 1. measurement `m_i = g_j exp(n_i)` with `j = max(0, i - L)` (`L` = `delay_steps`),
//!    carried forward with the vehicle's own commands `exp(xi_j dt) ... exp(xi_{i-1} dt)`
//!    when `compensate_delay`; a lost measurement (`dropout`, step >= 1) is the
//!    prediction `m_{i-1} exp(xi_{i-1} dt)`;
//! 2. command `xi_i`: the law on `m_i` (the caller's);
//! 3. applied twist `u_i = sat(u_{i-1} + a (xi_i - u_{i-1}))`, `a = 1 - exp(-dt / lag)`
//!    (`lag = 0`: `u_i = sat(xi_i)`), `u_{-1} = 0`;
//! 4. motion `g_{i+1} = g_i exp((u_i + d + w_i) dt)`.
//!
//! Noise is counter-based ([`formation_lie::rng::counter_normals`]): a sample depends on
//! the seed, the vehicle's id, the step and the component alone, so every process that
//! steps this body gets the same bits. Each part is skipped when its setting is zero,
//! so the ideal body moves exactly as [`propagate`] with the commanded twist.

use super::spec::PlantSpec;
use crate::control::kinematics::propagate;
use formation_lie::LieGroup;
use formation_lie::rng::{CounterPrefix, counter_normals, fnv1a};
use std::collections::VecDeque;

/// Which noise a sample is for (a word of its counter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
enum Stream {
    Pose = 1,
    Process = 2,
    Dropout = 3,
}

/// One step of a body: its true pose, what it measured, what it commanded and applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyStep<G: LieGroup> {
    pub step: u64,
    /// `g_i`, the true pose.
    pub pose: G,
    /// `m_i`, the pose the law was evaluated on.
    pub measured: G,
    /// `xi_i`, the law's twist.
    pub commanded: G::Tangent,
    /// `u_i`, the twist the actuators applied (before `d` and `w`).
    pub applied: G::Tangent,
    /// Whether any applied component was clamped to `max_twist`.
    pub saturated: bool,
    /// Whether the measurement was lost (and predicted).
    pub dropped: bool,
}

impl<G: LieGroup> BodyStep<G> {
    #[inline(always)]
    fn of(step: u64, measured: G, commanded: G::Tangent, done: Applied<G>, dropped: bool) -> Self {
        BodyStep {
            step,
            pose: done.pose,
            measured,
            commanded,
            applied: done.applied,
            saturated: done.saturated,
            dropped,
        }
    }
}

/// The actuators and the motion of a body: from each commanded twist, the applied
/// twist and the next true pose. A run's record rebuilds a body's true poses from its
/// published commands with this alone (see [`Actuator::replay`]).
#[derive(Debug, Clone)]
pub struct Actuator<G: LieGroup> {
    spec: PlantSpec<G>,
    draws: Draws,
    parts: Parts,
    dt: f64,
    /// `1 - exp(-dt / lag)` (unused without lag).
    gain: f64,
    /// `g_i`.
    pose: G,
    /// `u_{i-1}`.
    applied: G::Tangent,
    /// The next step, `i`.
    next: u64,
}

/// Which parts of a body act, found once from its spec (not compared again each step).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Parts {
    lag: bool,
    limited: bool,
    disturbed: bool,
    process_noise: bool,
    pose_noise: bool,
    /// The sensor adds nothing: no delay, no pose noise, no dropout (then `m_i = g_i`).
    exact_sensor: bool,
}

impl Parts {
    fn of<G: LieGroup>(spec: &PlantSpec<G>) -> Parts {
        Parts {
            lag: spec.lag > 0.0,
            limited: spec.is_limited(),
            disturbed: spec.is_disturbed(),
            process_noise: spec.has_process_noise(),
            pose_noise: spec.has_pose_noise(),
            exact_sensor: spec.has_exact_sensor(),
        }
    }
}

/// What the actuators did with one command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Applied<G: LieGroup> {
    /// `g_i`, the true pose the step started from.
    pub pose: G,
    /// `u_i`.
    pub applied: G::Tangent,
    /// Whether a component was clamped to `max_twist`.
    pub saturated: bool,
}

impl<G: LieGroup> Actuator<G> {
    /// The actuators of vehicle `id` at step 0, at `pose`, at rest.
    pub fn new(spec: PlantSpec<G>, id: &str, pose: G, dt: f64) -> Actuator<G> {
        let gain = if spec.lag > 0.0 {
            1.0 - (-dt / spec.lag).exp()
        } else {
            1.0
        };
        Actuator {
            spec,
            draws: Draws::new(spec.seed, id),
            parts: Parts::of(&spec),
            dt,
            gain,
            pose,
            applied: G::Tangent::default(),
            next: 0,
        }
    }

    /// Applies `xi_i`: `u_i`, and moves to `g_{i+1}`.
    #[inline(always)]
    pub fn apply(&mut self, commanded: G::Tangent) -> Applied<G> {
        let i = self.next;
        let (applied, saturated) = self.actuate(commanded);
        let pose = self.pose;
        self.pose = propagate(&pose, self.motion(i, applied), self.dt);
        self.applied = applied;
        self.next = i + 1;
        Applied {
            pose,
            applied,
            saturated,
        }
    }

    /// The true poses, applied twists and clamps of a body that commanded `commands`
    /// from step 0 on: what [`Body::step`] did, from its published commands alone.
    pub fn replay(
        spec: PlantSpec<G>,
        id: &str,
        pose: G,
        dt: f64,
        commands: impl IntoIterator<Item = G::Tangent>,
    ) -> impl Iterator<Item = Applied<G>> {
        let mut actuator = Actuator::new(spec, id, pose, dt);
        commands.into_iter().map(move |xi| actuator.apply(xi))
    }

    /// `u_i` from `xi_i`, and whether a component was clamped.
    #[inline(always)]
    fn actuate(&self, commanded: G::Tangent) -> (G::Tangent, bool) {
        let wanted = if self.parts.lag {
            self.applied + (commanded - self.applied) * self.gain
        } else {
            commanded
        };
        if !self.parts.limited {
            return (wanted, false);
        }
        let mut saturated = false;
        let applied = G::tangent_from_fn(|c| {
            let (v, max) = (
                G::tangent_coord(wanted, c),
                G::tangent_coord(self.spec.max_twist, c),
            );
            if v.abs() > max {
                saturated = true;
                max.copysign(v)
            } else {
                v
            }
        });
        (applied, saturated)
    }

    /// The twist the body moves with over step `i`: `u_i + d + w_i`.
    #[inline]
    fn motion(&self, i: u64, applied: G::Tangent) -> G::Tangent {
        let mut twist = applied;
        if self.parts.disturbed {
            twist = twist + self.spec.disturbance;
        }
        if self.parts.process_noise {
            twist = twist
                + self
                    .draws
                    .normals::<G>(Stream::Process, i, self.spec.process_noise);
        }
        twist
    }
}

/// The draws of one vehicle's body: every sample's counter begins with the noise seed
/// and the vehicle's id (mixed in once), then the stream and the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Draws(CounterPrefix);

impl Draws {
    /// The draws of vehicle `id` under `seed`.
    pub fn new(seed: u64, id: &str) -> Draws {
        Draws(CounterPrefix::new(&[seed, fnv1a(id.as_bytes())]))
    }

    /// A normal sample of standard deviation `std` per component, for step `i`.
    fn normals<G: LieGroup>(self, stream: Stream, i: u64, std: G::Tangent) -> G::Tangent {
        let mut normals = [0.0; MAX_DIM];
        counter_normals(self.0.bits(&[stream as u64, i]), &mut normals[..G::DIM]);
        G::tangent_from_fn(|c| {
            let s = G::tangent_coord(std, c);
            if s == 0.0 { 0.0 } else { s * normals[c] }
        })
    }

    /// Whether the measurement of step `i` is lost, with probability `dropout` (a draw
    /// of its own, so that a record can count them from the scenario alone).
    pub fn dropped(self, i: u64, dropout: f64) -> bool {
        i >= 1 && dropout > 0.0 && self.0.unit(&[Stream::Dropout as u64, i]) < dropout
    }
}

/// The largest group dimension (SE(3)'s).
const MAX_DIM: usize = 6;

/// A vehicle's body: its sensor (delay line, noise, dropout) and its [`Actuator`].
#[derive(Debug, Clone)]
pub struct Body<G: LieGroup> {
    actuator: Actuator<G>,
    /// `(g_j, xi_j)` for the last `min(i, L)` steps, oldest first.
    history: VecDeque<(G, G::Tangent)>,
    /// `(m_{i-1}, xi_{i-1})`, for a lost measurement's prediction.
    last: Option<(G, G::Tangent)>,
}

impl<G: LieGroup> Body<G> {
    /// The body of the vehicle `id` at step 0, at `pose`.
    pub fn new(spec: PlantSpec<G>, id: &str, pose: G, dt: f64) -> Body<G> {
        Body {
            actuator: Actuator::new(spec, id, pose, dt),
            history: VecDeque::with_capacity(spec.delay_steps as usize + 1),
            last: None,
        }
    }

    /// The body of a vehicle that published `published` (its measured pose and
    /// commanded twist of steps 0, 1, ...) before it was restarted, exactly as the lost
    /// process held it after its last step: the actuators replayed with its commands,
    /// the delay line and the last measurement from the newest steps.
    pub fn resume(
        spec: PlantSpec<G>,
        id: &str,
        pose: G,
        dt: f64,
        published: &[(G, G::Tangent)],
    ) -> Body<G> {
        let mut body = Body::new(spec, id, pose, dt);
        let delay = spec.delay_steps as usize;
        for &(m, xi) in published {
            let done = body.actuator.apply(xi);
            body.remember(done.pose, xi, delay);
            body.last = Some((m, xi));
        }
        body
    }

    /// The body's settings.
    pub fn spec(&self) -> &PlantSpec<G> {
        &self.actuator.spec
    }

    /// The true pose `g_i` of the next step.
    pub fn pose(&self) -> G {
        self.actuator.pose
    }

    /// The next step `i`.
    pub fn next(&self) -> u64 {
        self.actuator.next
    }

    /// Steps the body once: measures, asks `law` for the command on the measurement,
    /// applies it and moves.
    #[inline]
    pub fn step(&mut self, law: impl FnOnce(&G) -> G::Tangent) -> BodyStep<G> {
        let i = self.actuator.next;
        if self.actuator.parts.exact_sensor {
            // Nothing between the true pose and the law: no delay line to keep, no
            // measurement to predict a lost one from. (A path of its own: folded into
            // the one below behind the same flag, the step measured slower; see
            // BENCHMARKS.md, "Exact sensors".)
            let measured = self.actuator.pose;
            let commanded = law(&measured);
            let done = self.actuator.apply(commanded);
            return BodyStep::of(i, measured, commanded, done, false);
        }
        let (measured, dropped) = self.measure(i);
        let commanded = law(&measured);
        let done = self.actuator.apply(commanded);
        self.remember(done.pose, commanded, self.spec().delay_steps as usize);
        self.last = Some((measured, commanded));
        BodyStep::of(i, measured, commanded, done, dropped)
    }

    fn remember(&mut self, pose: G, commanded: G::Tangent, delay: usize) {
        if delay > 0 {
            self.history.push_back((pose, commanded));
            if self.history.len() > delay {
                self.history.pop_front();
            }
        }
    }

    /// `m_i`, and whether it was lost.
    fn measure(&self, i: u64) -> (G, bool) {
        let spec = self.spec();
        if let Some((m, xi)) = self.last {
            if self.actuator.draws.dropped(i, spec.dropout) {
                return (propagate(&m, xi, self.actuator.dt), true);
            }
        }
        let base = self.history.front().map_or(self.pose(), |&(g, _)| g);
        let mut m = if self.actuator.parts.pose_noise {
            let n = self
                .actuator
                .draws
                .normals::<G>(Stream::Pose, i, spec.pose_noise);
            propagate(&base, n, 1.0)
        } else {
            base
        };
        if spec.compensate_delay {
            for &(_, xi) in &self.history {
                m = propagate(&m, xi, self.actuator.dt);
            }
        }
        (m, false)
    }
}
