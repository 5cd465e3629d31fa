//! The vehicle process: subscribes to its parent's state only, evaluates its law
//! (the same [`Controller`](formation_runtime::control::Controller) as the
//! simulator) and publishes its own state to its children and the monitor.

mod deterministic;
mod misbehave;
mod realtime;

use crate::config::{AgentConfig, Mode};
use crate::launcher_link::{LauncherLink, Order};
use crate::outlet::Outlet;
use crate::ports::{Endpoint, handshake, warm_up};
use crate::topology::agent_of;
use crate::{AgentError, Msg};
use formation_runtime::RunGroup;
use formation_runtime::control::Controller;
use formation_runtime::record::State;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::sim::Stepper;
use formation_runtime::transport::{StateSample, StateSubscriber, Waiter};

/// What a vehicle process works with.
pub struct Vehicle<'a, G: RunGroup> {
    pub config: &'a AgentConfig,
    pub scenario: &'a Scenario<G>,
    pub k: usize,
    pub endpoint: Endpoint,
    /// Its current parent (changes when the supervisor reparents it).
    pub parent: Parent,
    pub subscription: StateSubscriber<Msg<G>>,
    pub outlet: Outlet<G>,
    pub waiter: Waiter,
    pub link: LauncherLink<G>,
}

impl<G: RunGroup> Vehicle<'_, G> {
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
        let Some(new_parent) = agent_of(self.scenario, parent) else {
            return Err(AgentError::UnknownAgent { id: parent.clone() });
        };
        self.subscription =
            self.endpoint
                .subscriber(self.scenario, new_parent, self.config.mode)?;
        self.parent = new_parent;
        let v = &self.scenario.vehicles[self.k];
        let initial = self.scenario.initial_pose(new_parent).between(&v.pose);
        stepper.set_controller(Controller::new(
            self.scenario.law,
            self.scenario.timing(),
            *desired,
            initial,
        ));
        Ok(true)
    }
}

pub fn run<G: RunGroup>(config: &AgentConfig, scenario: &Scenario<G>) -> Result<(), AgentError> {
    let Some(Parent::Vehicle(k)) = agent_of(scenario, &config.id) else {
        return Err(AgentError::UnknownAgent {
            id: config.id.clone(),
        });
    };
    let link = LauncherLink::<G>::connect()?;
    let parent = scenario.vehicles[k].parent;
    let endpoint = Endpoint::join(config)?;
    let subscription = endpoint.subscriber(scenario, parent, config.mode)?;
    let publisher = endpoint.publisher(scenario, Parent::Vehicle(k), config.mode)?;
    let waiter = Waiter::new()?;
    if !config.resume {
        handshake(
            scenario,
            Some((&publisher, Parent::Vehicle(k))),
            &[&subscription],
        )?;
    }
    warm_up(Some(&publisher), &[&subscription])?;
    let outlet = Outlet::<G>::new(&config.journal_dir(), &config.id, publisher)?;
    let mut orders = Vec::new();
    let start_ns = link.ready_then_wait_for_start(&mut orders)?;
    crate::scheduling::enter_for_loop(config)?;
    let mut stepper = Stepper::new(scenario, k);
    if config.resume {
        if let Some(last) = outlet.last()? {
            let state = State {
                pose: last.pose(),
                twist: last.twist(),
            };
            stepper.resume_after(last.step(), &state);
        }
    }
    let mut vehicle = Vehicle {
        config,
        scenario,
        k,
        endpoint,
        parent,
        subscription,
        outlet,
        waiter,
        link,
    };
    for order in &orders {
        vehicle.reparent(order, &mut stepper)?;
    }
    match config.mode {
        Mode::Deterministic => deterministic::run(&mut vehicle, stepper)?,
        Mode::Realtime => {
            let depth = scenario.vehicles[k].depth;
            let pacer = crate::pacing::Pacer::new(config, scenario, start_ns, depth);
            realtime::run(&mut vehicle, stepper, pacer)?
        }
    }
    crate::cpu::mark_loop_end();
    vehicle.link.linger(crate::LINGER);
    Ok(())
}

/// The composed desired configuration of reparenting (`e*_{k,p} = e*_{j,p} e*_{k,j}`).
pub fn composed<G: RunGroup>(parent_desired: &G, own_desired: &G) -> G {
    parent_desired.compose(own_desired)
}
