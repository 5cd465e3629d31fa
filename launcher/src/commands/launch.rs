//! `formation launch SCENARIO`: one process per vehicle, plus the reference and the
//! monitor, over iceoryx2 shared memory, supervised, with optional fault injection.

use crate::engine;
use crate::exit::{BadInput, Exit};
use crate::launch::faults::CliFaults;
use crate::launch::interrupt;
use crate::launch::plan::{LaunchPlan, NetPlan, Quirk, RobotsPlan, TlsPlan};
use clap::Args;
use formation_agents::ros2::Ros2Net;
use formation_runtime::scenario;
use formation_runtime::transport::MAX_OBSERVERS;
use std::path::PathBuf;

/// `--mode`: the run's [`Mode`](formation_agents::Mode) on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    Deterministic,
    Realtime,
}

impl ModeArg {
    pub fn mode(self) -> formation_agents::Mode {
        match self {
            ModeArg::Deterministic => formation_agents::Mode::Deterministic,
            ModeArg::Realtime => formation_agents::Mode::Realtime,
        }
    }
}

#[derive(Debug, Args)]
pub struct LaunchArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder (default: a fresh folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// deterministic: a dataflow pipeline, bit-identical to `simulate`;
    /// realtime: every process paced by CLOCK_MONOTONIC.
    #[arg(long, value_enum, default_value = "deterministic")]
    pub mode: ModeArg,
    /// Realtime: scenario seconds per wall-clock second (also scales stop durations),
    /// from 0.001 to 1000.
    #[arg(long, default_value_t = 1.0, value_parser = super::bounds::speed)]
    pub speed: f64,
    /// SIGKILL an agent at a scenario time: AGENT@TIME, e.g. v3@2.0 (repeatable).
    #[arg(long, value_name = "AGENT@TIME")]
    pub kill: Vec<String>,
    /// SIGSTOP an agent, SIGCONT after a while: AGENT@TIME+SECONDS, e.g. v2@1.0+0.5.
    #[arg(long, value_name = "AGENT@TIME+SECONDS")]
    pub stop: Vec<String>,
    /// Kill N agents drawn at random at random times (reproducible with --seed).
    #[arg(long, value_name = "N")]
    pub chaos: Option<usize>,
    /// Seed of --chaos.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Test only: make an agent publish one malformed sample, ID=KIND@STEP (KIND one
    /// of nan, non-rigid, layout, backwards), or start slowly, ID=slow-start@MS.
    #[arg(long, hide = true, value_name = "ID=KIND@STEP")]
    pub misbehave: Vec<Quirk>,
    /// Multi-host: run only this host's agents (one such launch per machine).
    #[arg(long, value_name = "NAME")]
    pub host: Option<String>,
    /// Multi-host: a Zenoh endpoint to listen on, e.g. tcp/10.0.0.2:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Multi-host: a Zenoh endpoint of another host to connect to (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Multi-host: a Zenoh JSON5 configuration (routers, timeouts); the flags override
    /// its endpoints, and the TLS and access settings of --tls override its own.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Multi-host: mutual TLS with the certificates of `formation certs` in DIR
    /// (ca.pem, <host>.pem, <host>.key); every endpoint must be tls/.
    #[arg(long, value_name = "DIR")]
    pub tls: Option<PathBuf>,
    /// Multi-host: the CA certificate, instead of DIR/ca.pem.
    #[arg(long, value_name = "FILE")]
    pub tls_ca: Option<PathBuf>,
    /// Multi-host: this host's certificate, instead of DIR/<host>.pem.
    #[arg(long, value_name = "FILE")]
    pub tls_cert: Option<PathBuf>,
    /// Multi-host: this host's private key, instead of DIR/<host>.key.
    #[arg(long, value_name = "FILE")]
    pub tls_key: Option<PathBuf>,
    /// Multi-host: plain TCP, no authentication and no encryption: anyone who
    /// reaches a port can read, forge and steer the run. Only on a network you trust
    /// (also the one-command local run, which is otherwise mutual TLS on loopback).
    #[arg(long, conflicts_with_all = ["tls", "tls_ca", "tls_cert", "tls_key"])]
    pub insecure: bool,
    /// Multi-host: the run's name on the network (default: the scenario's name).
    #[arg(long, value_name = "NAME")]
    pub run: Option<String>,
    /// Multi-host: how long to wait for every host to join, in seconds (at most a day).
    #[arg(long, value_name = "S", default_value_t = 30.0, value_parser = super::bounds::wait_seconds)]
    pub join_timeout: f64,
    /// Also write run.mcap (poses, states, events for Foxglove, Lichtblick, Rerun).
    #[arg(long)]
    pub mcap: bool,
    /// Readers outside the run that may attach at once, per agent (0 ..= 16): each
    /// agent's states are also offered on `observe/<agent>` with this many slots,
    /// a service that drops for a reader that falls behind instead of waiting.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_OBSERVERS)]
    pub observers: usize,
    /// Realtime: run the reference's and every vehicle's loop under SCHED_FIFO at
    /// this priority (1 ..= 99), so that a step going down the tree takes a core at
    /// once from ordinary processes (the monitor and the launcher stay ordinary).
    /// Needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least N.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// Realtime with ROS 2 robots: an endpoint their Zenoh session connects to, an
    /// rmw_zenoh router's (repeatable; default tcp/localhost:7447, as ROS 2 nodes do).
    #[arg(long, value_name = "ENDPOINT")]
    pub ros2_connect: Vec<String>,
    /// Realtime with ROS 2 robots: an endpoint that session listens on (repeatable;
    /// plain TCP on the loopback interface only, other addresses need
    /// --ros2-zenoh-config with TLS).
    #[arg(long, value_name = "ENDPOINT")]
    pub ros2_listen: Vec<String>,
    /// Realtime with ROS 2 robots: a Zenoh JSON5 configuration for that session
    /// (TLS, routers); the two flags above override its endpoints.
    #[arg(long, value_name = "FILE")]
    pub ros2_zenoh_config: Option<PathBuf>,
    /// Realtime with ROS 2 robots: start each robot vehicle from the pose its robot
    /// reports instead of refusing one farther than its start_tolerance.
    #[arg(long)]
    pub ros2_take_poses: bool,
    /// Internal: the one-command multi-host launcher that started this host's; this
    /// launcher ends its part of the run (SIGTERM) if that one dies.
    #[arg(long, hide = true, value_name = "PID")]
    pub with_parent: Option<u32>,
}

/// Observer slots per agent unless `--observers` says otherwise.
pub const DEFAULT_OBSERVERS: usize = 2;

impl LaunchArgs {
    /// What the engine is asked to do.
    pub fn plan(&self) -> LaunchPlan {
        LaunchPlan {
            scenario: self.scenario.clone(),
            out: self.out.clone(),
            mode: self.mode.mode(),
            speed: self.speed,
            faults: CliFaults {
                kill: self.kill.clone(),
                stop: self.stop.clone(),
                chaos: self.chaos.map(|n| (n, self.seed)),
            },
            quirks: self.misbehave.clone(),
            net: NetPlan {
                host: self.host.clone(),
                listen: self.listen.clone(),
                connect: self.connect.clone(),
                zenoh_config: self.zenoh_config.clone(),
                tls: TlsPlan {
                    dir: self.tls.clone(),
                    ca: self.tls_ca.clone(),
                    cert: self.tls_cert.clone(),
                    key: self.tls_key.clone(),
                },
                insecure: self.insecure,
                run: self.run.clone(),
                join_timeout: self.join_timeout,
            },
            mcap: self.mcap,
            observers: self.observers,
            rt_priority: self.rt_priority,
            robots: RobotsPlan {
                net: self.ros2_net(),
                take_poses: self.ros2_take_poses,
            },
        }
    }

    /// The robots' ROS 2 session: the default router unless told otherwise.
    fn ros2_net(&self) -> Ros2Net {
        let given = !self.ros2_connect.is_empty()
            || !self.ros2_listen.is_empty()
            || self.ros2_zenoh_config.is_some();
        if !given {
            return Ros2Net::default();
        }
        Ros2Net {
            connect: self.ros2_connect.clone(),
            listen: self.ros2_listen.clone(),
            zenoh_config: self.ros2_zenoh_config.clone(),
        }
    }
}

pub fn run(args: &LaunchArgs) -> anyhow::Result<Exit> {
    // From here on every signal that would end the launcher ends the run cleanly.
    interrupt::install();
    if let Some(parent) = args.with_parent {
        let _ =
            rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::TERM));
        let now = rustix::process::getppid().map_or(0, |p| p.as_raw_nonzero().get() as u32);
        anyhow::ensure!(
            now == parent,
            "the launcher that started this host (pid {parent}) is gone"
        );
    }
    if args.observers > MAX_OBSERVERS {
        return Err(BadInput(format!(
            "--observers must be 0 ..= {MAX_OBSERVERS}, got {}",
            args.observers
        ))
        .into());
    }
    if let Some(p) = args.rt_priority {
        if args.mode.mode() != formation_agents::Mode::Realtime {
            return Err(BadInput(
                "--rt-priority schedules the realtime loops: it needs --mode realtime".into(),
            )
            .into());
        }
        if let Err(e) = formation_agents::scheduling::may_use_fifo(p) {
            return Err(BadInput(format!(
                "--rt-priority {p}: this process may not use SCHED_FIFO at priority {p} \
                 (root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least {p} is needed): {e}"
            ))
            .into());
        }
    }
    // The text is kept: the agents read the copy of exactly what was validated.
    let text = scenario::read_text(&args.scenario)?;
    let any = scenario::parse_any(&text, &args.scenario)?;
    let plan = args.plan();
    formation_runtime::on_group!(any, s => {
        super::export::check_launch(&plan, &s)?;
        let launched = engine::launch(&plan, &s, &text)?;
        if let Some(outputs) = &launched.outputs {
            super::export::after_launch(plan.mcap, &outputs.dir, &s, &text)?;
        }
        Ok(launched.exit)
    })
}
