//! The reference process: publishes the root trajectory g_d (eq. 7), a known
//! function of time, step by step. A restarted reference continues after the last
//! state in its journal (the reference moves with its constant twist regardless).

use crate::agent_plan::AgentPlan;
use crate::config::{AgentConfig, Mode};
use crate::cpu::{StartupPhase, mark_phase};
use crate::launcher_link::{LauncherLink, Order};
use crate::outlet::Outlet;
use crate::pacing::Pacer;
use crate::ports::{Endpoint, Mailbox, handshake, warm_up};
use crate::{AgentError, launcher_link};
use formation_runtime::RunGroup;
use formation_runtime::control::kinematics::propagate;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{StateSample, monotonic_ns};

pub fn run<G: RunGroup>(
    config: &AgentConfig,
    scenario: &Scenario<G>,
    plan: &AgentPlan<G>,
) -> Result<(), AgentError> {
    let link = LauncherLink::<G>::connect()?;
    let endpoint = Endpoint::join(config)?;
    let publisher = endpoint.publisher(scenario, plan)?;
    endpoint.announce_publisher(scenario, plan.agent)?;
    mark_phase(StartupPhase::Ports);
    if !config.resume {
        let mailbox = endpoint.mailbox(scenario, Mailbox::Agent(plan.agent))?;
        handshake(Some((&publisher, plan.subscribers)), Vec::new(), &mailbox)?;
    }
    mark_phase(StartupPhase::Handshake);
    let samples = crate::prefault::samples_of_run(publisher.max_batch(), scenario.steps_total);
    warm_up(Some((&publisher, samples)), &[])?;
    let mut outlet = Outlet::<G>::new(
        &config.journal_dir(),
        &config.id,
        publisher,
        crate::prefault::journal_appends(config.mode, scenario.steps_total),
        config.mode,
    )?;
    let twist = scenario.reference.twist;
    let (mut pose, first) = match outlet.last()? {
        Some(last) if config.resume => {
            (propagate(&last.pose(), twist, scenario.dt), last.step() + 1)
        }
        _ => (scenario.reference.pose, 0),
    };
    // A step taken and thrown away: the maths' code is paged in before the start.
    std::hint::black_box(propagate(&pose, twist, scenario.dt));
    let batch_len = outlet.max_batch();
    let mut batch = crate::prefault::vec(crate::prefault::states_of_run(
        batch_len,
        scenario.steps_total,
    ));
    outlet.reserve(crate::prefault::journal_states(scenario.steps_total))?;
    mark_phase(StartupPhase::Ready);
    let start_ns = link.ready_then_wait_for_start(&mut Vec::new())?;
    crate::scheduling::enter_for_loop(config)?;
    let pacer = Pacer::new(config, scenario, start_ns, 0);
    let mut announced = !config.resume;
    let mut allowed = if config.gated { None } else { Some(u64::MAX) };
    for step in first..=scenario.steps_total {
        // Fault injection in deterministic mode: hold at the launcher's gate.
        while allowed.is_none_or(|a| step > a) {
            if !batch.is_empty() {
                outlet.send(&batch)?;
                batch.clear();
            }
            if let Some(Order::Allow(a)) = link.next(std::time::Duration::from_millis(100)) {
                allowed = Some(a);
            }
        }
        // Realtime: a restarted reference catches up at once with the steps it missed.
        if config.mode == Mode::Realtime {
            pacer.sleep_until_tick(step);
        }
        batch.push(crate::Msg::<G>::new(step, scenario.time(step), pose, twist));
        pose = propagate(&pose, twist, scenario.dt);
        if batch.len() == batch_len || step == scenario.steps_total || config.mode == Mode::Realtime
        {
            outlet.send(&batch)?;
            batch.clear();
            if !announced {
                announced = true;
                launcher_link::say(launcher_link::AgentLine::Resumed {
                    step,
                    at_ns: monotonic_ns(),
                })?;
            }
        }
    }
    crate::cpu::mark_loop_end();
    link.linger(crate::LINGER);
    Ok(())
}
