//! The vehicle process: subscribes to its parent's state only, evaluates its law
//! (the same [`Controller`](formation_runtime::control::Controller) as the
//! simulator) and publishes its own state to its children and the monitor.

mod deterministic;
mod misbehave;
mod realtime;
pub mod robot;

use crate::agent_plan::{AgentPlan, Feed};
use crate::config::{AgentConfig, Mode, Role};
use crate::cpu::{StartupPhase, mark_phase};
use crate::launcher_link::{LauncherLink, Order};
use crate::outlet::Outlet;
use crate::ports::{Endpoint, Mailbox, handshake, warm_up};
use crate::protocol::awaits_start;
use crate::{AgentError, Msg, prefault};
use formation_runtime::RunGroup;
use formation_runtime::control::Controller;
use formation_runtime::record::State;
use formation_runtime::scenario::Scenario;
use formation_runtime::sim::{self, Stepper};
use formation_runtime::transport::{ParentWait, StateSample, StateSubscriber};

/// What a vehicle process works with.
pub struct Vehicle<'a, G: RunGroup> {
    pub config: &'a AgentConfig,
    pub scenario: &'a Scenario<G>,
    pub k: usize,
    /// Its plan; the parent in it changes when the supervisor reparents it.
    pub plan: AgentPlan<G>,
    pub endpoint: Endpoint,
    pub subscription: StateSubscriber<Msg<G>>,
    pub outlet: Outlet<G>,
    /// How it sleeps until its parent's next state (events, or the wake board).
    pub wait: ParentWait,
    pub link: LauncherLink<G>,
    /// Its robot, if it is a ROS 2 robot (realtime only).
    pub robot: Option<robot::RobotDriver<G>>,
}

impl<G: RunGroup> Vehicle<'_, G> {
    /// The parent it follows now.
    pub fn parent(&self) -> &Feed<G> {
        self.plan
            .parent
            .as_ref()
            .expect("a vehicle's plan always has a parent")
    }

    /// Applies a `reparent` order for this vehicle: subscribe to the new parent and
    /// aim at the composed desired configuration. Returns whether it applied.
    pub fn reparent(
        &mut self,
        order: &Order<G>,
        stepper: &mut Stepper<G>,
    ) -> Result<bool, AgentError> {
        let Order::Reparent {
            vehicle,
            parent,
            desired,
        } = order
        else {
            return Ok(false);
        };
        if *vehicle != self.config.id {
            return Ok(false);
        }
        let feed = self
            .plan
            .reparent(self.scenario, self.config.mode, parent)?;
        (self.subscription, self.wait) = self.endpoint.parent_subscription(self.scenario, feed)?;
        let v = &self.scenario.vehicles[self.k];
        let initial = self.scenario.initial_pose(feed.agent).between(&v.pose);
        stepper.set_controller(Controller::new(
            self.scenario.law,
            self.scenario.timing(),
            *desired,
            initial,
        ));
        Ok(true)
    }
}

/// The loop a vehicle runs, with what it works in.
enum Loop<G: RunGroup> {
    Deterministic(Box<deterministic::Stage<G>>),
    Realtime,
}

/// Runs vehicle `plan.agent` (a plan of another agent is an error).
pub fn run<G: RunGroup>(
    config: &AgentConfig,
    scenario: &Scenario<G>,
    plan: AgentPlan<G>,
) -> Result<(), AgentError> {
    let (Some(k), Some(parent)) = (plan.vehicle(), plan.parent.as_ref()) else {
        return Err(AgentError::UnknownAgent {
            id: config.id.clone(),
        });
    };
    let link = LauncherLink::<G>::connect()?;
    let endpoint = Endpoint::join(config)?;
    let mut robot = robot::open(config, scenario, k, &endpoint.node)?;
    let (subscription, wait) = endpoint.parent_subscription(scenario, parent)?;
    let publisher = endpoint.publisher(scenario, &plan)?;
    endpoint.announce_publisher(scenario, plan.agent)?;
    mark_phase(StartupPhase::Ports);
    if !config.resume {
        let mailbox = endpoint.mailbox(scenario, Mailbox::Agent(plan.agent))?;
        let parents = endpoint.mailbox(scenario, Mailbox::Agent(parent.agent))?;
        handshake(
            Some((&publisher, plan.subscribers)),
            vec![(&subscription, parents)],
            &mailbox,
        )?;
    }
    mark_phase(StartupPhase::Handshake);
    let samples = prefault::samples_of_run(publisher.max_batch(), scenario.steps_total);
    warm_up(Some((&publisher, samples)), &[&subscription])?;
    warm_up_law(scenario, k);
    let outlet = Outlet::<G>::new(
        &config.journal_dir(),
        &config.id,
        publisher,
        prefault::journal_appends(config.mode, scenario.steps_total),
        config.mode,
    )?;
    if let Some(r) = &mut robot {
        r.wait_for_first_pose()?;
    }
    let mut stepper = Stepper::new(scenario, k);
    if config.resume && stepper.has_body() {
        // A body's state (its delay line, its actuators, its last measurement) follows
        // from everything it published.
        let published: Vec<State<G>> = outlet
            .all()?
            .iter()
            .map(|m| State {
                pose: m.pose(),
                twist: m.twist(),
            })
            .collect();
        stepper.resume_published(scenario, k, &published);
    } else if config.resume {
        if let Some(last) = outlet.last()? {
            let state = State {
                pose: last.pose(),
                twist: last.twist(),
            };
            stepper.resume_after(last.step(), &state);
        }
    }
    wait.prepare(&subscription)?;
    let mut vehicle = Vehicle {
        config,
        scenario,
        k,
        plan,
        endpoint,
        subscription,
        outlet,
        wait,
        link,
        robot,
    };
    // Everything the loop allocates is made here, before the start, and dropped
    // after its end (see `deterministic::Stage`); the journal's first pages too.
    vehicle
        .outlet
        .reserve(prefault::journal_states(scenario.steps_total))?;
    let mut stage = match config.mode {
        Mode::Deterministic => {
            Loop::Deterministic(Box::new(deterministic::Stage::new(&vehicle, stepper.next)))
        }
        Mode::Realtime => Loop::Realtime,
    };
    mark_phase(StartupPhase::Ready);
    let mut orders = Vec::new();
    let start_ns = match awaits_start(Role::Vehicle, config.mode, config.resume) {
        true => vehicle.link.ready_then_wait_for_start(&mut orders)?,
        // A deterministic stage: its parent's first state starts it (the instant is
        // used by realtime pacing alone).
        false => vehicle.link.ready().map(|()| 0)?,
    };
    crate::scheduling::enter_for_loop(config)?;
    for order in &orders {
        if vehicle.reparent(order, &mut stepper)? {
            if let Loop::Deterministic(stage) = &mut stage {
                stage.follow_parent(&vehicle, stepper.next);
            }
        }
    }
    match &mut stage {
        Loop::Deterministic(stage) => deterministic::run(&mut vehicle, stepper, stage)?,
        Loop::Realtime => {
            let depth = scenario.vehicles[k].depth;
            let pacer = crate::pacing::Pacer::new(config, scenario, start_ns, depth);
            realtime::run(&mut vehicle, stepper, pacer)?
        }
    }
    crate::cpu::mark_loop_end();
    if let Some(r) = &mut vehicle.robot {
        r.record(scenario.time(scenario.steps_total))
            .write(&config.out)?;
    }
    vehicle.link.linger(crate::LINGER);
    // Freed after the lingering, not before: giving the stage's memory back (a
    // shrinking heap, and the other cores' TLBs flushed for it) would take CPU from
    // the stages and the monitor still at work.
    drop(stage);
    Ok(())
}

/// The composed desired configuration of reparenting (`e*_{k,p} = e*_{j,p} e*_{k,j}`).
pub fn composed<G: RunGroup>(parent_desired: &G, own_desired: &G) -> G {
    parent_desired.compose(own_desired)
}

/// Steps a throwaway copy of vehicle `k` once from the scenario's initial states, so
/// that the law's code and data are paged in and cached before the run starts, not
/// on its first steps.
fn warm_up_law<G: RunGroup>(scenario: &Scenario<G>, k: usize) {
    let parent = sim::initial_state(scenario, scenario.vehicles[k].parent);
    let mut stepper = Stepper::new(scenario, k);
    std::hint::black_box(stepper.step(&parent.pose, parent.twist));
}
