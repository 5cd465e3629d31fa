//! `run.json`: which run this folder's launch is (its iceoryx2 namespace, so that tools
//! and tests can check that nothing of it remains), and how a reader outside the run
//! attaches to it (`iceoryx2`: prefix, root path, message type, services).

use crate::hosts::control::ClockSample;
use crate::hosts::per_host::HostRun;
use formation_agents::Mode;
use formation_agents::topology::published_on;
use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{Attachment, RunNamespace, SHM_DIR};
use std::path::{Path, PathBuf};

#[derive(Debug, serde::Serialize)]
pub struct RunFile<'a> {
    pub run_id: &'a str,
    /// Where the run's shared memory files are: `/dev/shm/<prefix>*`.
    pub shm_prefix: PathBuf,
    /// The run's iceoryx2 folder (`iceoryx2.root_path` without its trailing `/`).
    pub iceoryx2_root: &'a Path,
    pub launcher_pid: u32,
    pub mode: Mode,
    /// Realtime: scenario seconds per wall-clock second (`launch --speed`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Realtime: the SCHED_FIFO priority of the reference's and the vehicles' loops
    /// (`launch --rt-priority`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rt_priority: Option<u8>,
    pub iceoryx2: Attachment,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub host: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub network_run: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clocks: Option<&'a [ClockSample]>,
}

impl<'a> RunFile<'a> {
    /// The run file of this launch: run `ns` of scenario `s` in `mode` (at `speed`,
    /// realtime) with `observers` slots per observer service, one host's part of it
    /// if `here`.
    pub fn new<G: RunGroup>(
        s: &'a Scenario<G>,
        ns: &'a RunNamespace,
        (mode, speed): (Mode, f64),
        observers: usize,
        here: Option<&'a HostRun>,
    ) -> RunFile<'a> {
        let host = here.map_or(0, |h| {
            s.placement
                .hosts()
                .iter()
                .position(|name| *name == h.host)
                .unwrap_or(0)
        });
        let agents = published_on(s, host).into_iter().map(|a| {
            let parent = match a {
                formation_runtime::scenario::Parent::Reference => None,
                formation_runtime::scenario::Parent::Vehicle(k) => {
                    Some(s.parent_id(s.vehicles[k].parent))
                }
            };
            (s.parent_id(a), parent)
        });
        RunFile {
            run_id: ns.id(),
            shm_prefix: Path::new(SHM_DIR).join(ns.prefix()),
            iceoryx2_root: ns.root(),
            launcher_pid: std::process::id(),
            mode,
            speed: (mode == Mode::Realtime).then_some(speed),
            rt_priority: None,
            iceoryx2: Attachment::new::<G::Msg>(ns, observers, agents),
            host: here.map(|h| h.host.as_str()),
            network_run: here.map(|h| h.net_run.as_str()),
            clocks: here.map(|h| h.control.clocks.as_slice()),
        }
    }
}
