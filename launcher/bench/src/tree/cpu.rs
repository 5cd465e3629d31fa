//! CPU time and wake-ups per process-tick, from the processes' CPU records.
//!
//! A process-tick is one process for one control step (`steps + 1` steps are run).
//! Each process's usage is its loop's, `loop_end - start` (getrusage, see
//! `formation_agents::cpu`): start-up, output writing and lingering are left out.
//! The totals add every process of the run, the launcher included, and divide by the
//! agent processes (reference, vehicles, monitor) times the steps, so that a run and
//! its floor (which has the same processes and no launcher) compare directly. Per
//! role, the role's processes' usage is divided by their own number times the steps.

use std::collections::BTreeMap;

use anyhow::bail;
use formation_agents::cpu::{CpuRecord, StartupPhase, Usage};
use serde::Serialize;

/// The CPU summary of one run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CpuSummary {
    /// Agent processes the totals are divided by (the launcher not counted).
    pub processes: usize,
    /// Steps per process (`steps + 1`).
    pub ticks: u64,
    /// User plus system time per process-tick, ns.
    pub per_process_tick_ns: f64,
    /// The system time's share of it.
    pub system_share: f64,
    /// Voluntary context switches (wake-ups) per process-tick.
    pub wakeups_per_process_tick: f64,
    /// Preemptions per process-tick.
    pub preemptions_per_process_tick: f64,
    pub by_role: BTreeMap<String, RoleCpu>,
}

impl CpuSummary {
    /// Every counted process's loop CPU added up, in seconds.
    pub fn total_s(&self) -> f64 {
        self.per_process_tick_ns * (self.processes as u64 * self.ticks) as f64 * 1e-9
    }
}

/// One role's usage per process-tick of that role.
#[derive(Debug, Clone, Serialize)]
pub struct RoleCpu {
    pub processes: usize,
    pub cpu_per_process_tick_ns: f64,
    pub system_per_process_tick_ns: f64,
    pub wakeups_per_process_tick: f64,
    /// First touches of memory (minor page faults) per process of the role, in its
    /// loop: a fixed cost that weighs on short runs.
    pub minor_faults_per_process: f64,
}

/// One role's start-up CPU per process: from the process's creation to its loop
/// (exec, loading, reading the plan, opening its ports, the handshake), the record's
/// `start` reading.
#[derive(Debug, Clone, Serialize)]
pub struct RoleStartup {
    pub processes: usize,
    pub cpu_per_process_ms: f64,
    pub system_per_process_ms: f64,
    pub minor_faults_per_process: f64,
    /// Where it went: per start-up phase (in order, then `wait` from the last phase's
    /// end to `start`), the CPU per process in ms and the page faults per process,
    /// over the processes whose records have every phase (empty if none has).
    pub phases: Vec<PhaseCpu>,
}

/// One start-up phase's CPU per process.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PhaseCpu {
    pub phase: &'static str,
    pub cpu_per_process_ms: f64,
    pub minor_faults_per_process: f64,
}

/// The usage of each start-up phase of `r` (each reading minus the one before, the
/// process's creation before the first), then of the wait until `start`; `None`
/// unless the record has every phase and a `start`.
fn phase_usages(r: &CpuRecord) -> Option<Vec<Usage>> {
    let start = r.start?;
    let marks: Vec<&Usage> = StartupPhase::ALL
        .iter()
        .map(|p| r.startup.iter().find(|m| m.phase == *p).map(|m| &m.at))
        .collect::<Option<_>>()?;
    let mut before = Usage::default();
    let mut usages = Vec::with_capacity(marks.len() + 1);
    for at in marks.into_iter().chain(std::iter::once(&start)) {
        usages.push(at.since(&before));
        before = *at;
    }
    Some(usages)
}

/// The start-up CPU of every agent role in `records` (the launcher left out: its
/// `start` is not a process start).
pub fn startup(records: &[CpuRecord]) -> BTreeMap<String, RoleStartup> {
    #[derive(Default)]
    struct Sums {
        n: usize,
        total: Usage,
        phased: usize,
        phases: Vec<Usage>,
    }
    let mut roles: BTreeMap<String, Sums> = BTreeMap::new();
    for r in records.iter().filter(|r| r.role != "launcher") {
        if let Some(start) = &r.start {
            let entry = roles.entry(r.role.clone()).or_default();
            entry.n += 1;
            entry.total = entry.total.plus(start);
            if let Some(usages) = phase_usages(r) {
                entry.phased += 1;
                entry.phases.resize(usages.len(), Usage::default());
                for (sum, u) in entry.phases.iter_mut().zip(&usages) {
                    *sum = sum.plus(u);
                }
            }
        }
    }
    let names = StartupPhase::ALL.map(StartupPhase::name);
    roles
        .into_iter()
        .map(|(role, s)| {
            let per = |x: u64, n: usize| x as f64 * 1e-6 / n as f64;
            let phases = names
                .iter()
                .copied()
                .chain(["wait"])
                .zip(&s.phases)
                .map(|(phase, u)| PhaseCpu {
                    phase,
                    cpu_per_process_ms: per(u.cpu_ns(), s.phased),
                    minor_faults_per_process: u.minor_faults as f64 / s.phased as f64,
                })
                .collect();
            let startup = RoleStartup {
                processes: s.n,
                cpu_per_process_ms: per(s.total.cpu_ns(), s.n),
                system_per_process_ms: per(s.total.system_ns, s.n),
                minor_faults_per_process: s.total.minor_faults as f64 / s.n as f64,
                phases,
            };
            (role, startup)
        })
        .collect()
}

/// Summarises `records` of a run of `agents` agent processes over `ticks` steps.
/// Fails if an agent's record is missing or lacks its loop readings.
pub fn summarise(records: &[CpuRecord], agents: usize, ticks: u64) -> anyhow::Result<CpuSummary> {
    let mut total = Usage::default();
    let mut roles: BTreeMap<String, (usize, Usage)> = BTreeMap::new();
    let mut counted_agents = 0;
    for r in records {
        let Some(run) = r.run() else {
            bail!("the CPU record of {} has no loop readings", r.id);
        };
        total = total.plus(&run);
        let entry = roles.entry(r.role.clone()).or_default();
        entry.0 += 1;
        entry.1 = entry.1.plus(&run);
        if r.role != "launcher" {
            counted_agents += 1;
        }
    }
    if counted_agents != agents || ticks == 0 {
        bail!("CPU records of {counted_agents} agents found, {agents} expected");
    }
    let process_ticks = (agents as u64 * ticks) as f64;
    let by_role = roles
        .into_iter()
        .map(|(role, (n, u))| {
            let pt = (n as u64 * ticks) as f64;
            let cpu = RoleCpu {
                processes: n,
                cpu_per_process_tick_ns: u.cpu_ns() as f64 / pt,
                system_per_process_tick_ns: u.system_ns as f64 / pt,
                wakeups_per_process_tick: u.voluntary_switches as f64 / pt,
                minor_faults_per_process: u.minor_faults as f64 / n as f64,
            };
            (role, cpu)
        })
        .collect();
    Ok(CpuSummary {
        processes: agents,
        ticks,
        per_process_tick_ns: total.cpu_ns() as f64 / process_ticks,
        system_share: total.system_ns as f64 / (total.cpu_ns().max(1)) as f64,
        wakeups_per_process_tick: total.voluntary_switches as f64 / process_ticks,
        preemptions_per_process_tick: total.involuntary_switches as f64 / process_ticks,
        by_role,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_up_cpu_is_the_start_reading_per_process_of_each_role() {
        let at = |cpu_ns: u64, faults: u64| Usage {
            user_ns: cpu_ns / 4,
            system_ns: cpu_ns - cpu_ns / 4,
            voluntary_switches: 0,
            involuntary_switches: 0,
            minor_faults: faults,
        };
        let r = |id: &str, role: &str, start: Option<Usage>| CpuRecord {
            id: id.into(),
            role: role.into(),
            pid: 1,
            start,
            loop_end: None,
            exit: Usage::default(),
            startup: Vec::new(),
            start_at_ns: None,
            loop_end_at_ns: None,
        };
        let records = [
            r("v1", "vehicle", Some(at(8_000_000, 400))),
            r("v2", "vehicle", Some(at(12_000_000, 600))),
            r("m", "monitor", Some(at(30_000_000, 9))),
            r("launcher", "launcher", Some(at(1_000_000_000, 1))),
            r("v3", "vehicle", None),
        ];
        let s = startup(&records);
        assert_eq!(s.keys().collect::<Vec<_>>(), ["monitor", "vehicle"]);
        let v = &s["vehicle"];
        assert_eq!(v.processes, 2);
        assert!((v.cpu_per_process_ms - 10.0).abs() < 1e-12);
        assert!((v.system_per_process_ms - 7.5).abs() < 1e-12);
        assert!((v.minor_faults_per_process - 500.0).abs() < 1e-12);
        assert!((s["monitor"].cpu_per_process_ms - 30.0).abs() < 1e-12);
        assert!(v.phases.is_empty(), "no record has phases: {:?}", v.phases);
    }

    #[test]
    fn start_up_phases_are_each_reading_minus_the_one_before() {
        use formation_agents::cpu::PhaseMark;
        let ms = |cpu_ms: u64, faults: u64| Usage {
            user_ns: cpu_ms * 1_000_000,
            minor_faults: faults,
            ..Usage::default()
        };
        // Cumulative readings at the end of exec, plan, ports, handshake, ready.
        let marks = |scale: u64| -> Vec<PhaseMark> {
            StartupPhase::ALL
                .iter()
                .zip([1, 3, 6, 7, 9])
                .map(|(&phase, c)| PhaseMark {
                    phase,
                    at: ms(c * scale, c * 10 * scale),
                })
                .collect()
        };
        let r = |id: &str, start_ms: u64, startup: Vec<PhaseMark>| CpuRecord {
            id: id.into(),
            role: "vehicle".into(),
            pid: 1,
            start: Some(ms(start_ms, start_ms * 10)),
            loop_end: None,
            exit: Usage::default(),
            startup,
            start_at_ns: None,
            loop_end_at_ns: None,
        };
        let mut missing_one = marks(1);
        missing_one.remove(2);
        let records = [
            r("v1", 10, marks(1)),
            r("v2", 20, marks(2)),
            // Left out of the phases (not of the total): it lacks `ports`.
            r("v3", 30, missing_one),
        ];
        let v = &startup(&records)["vehicle"];
        assert_eq!(v.processes, 3);
        assert!((v.cpu_per_process_ms - 20.0).abs() < 1e-12);
        let names: Vec<&str> = v.phases.iter().map(|p| p.phase).collect();
        assert_eq!(
            names,
            ["exec", "plan", "ports", "handshake", "ready", "wait"]
        );
        // v1: 1, 2, 3, 1, 2, then 10 - 9 = 1 waiting; v2 twice that, 20 - 18 = 2.
        let cpu: Vec<f64> = v.phases.iter().map(|p| p.cpu_per_process_ms).collect();
        assert_eq!(cpu, [1.5, 3.0, 4.5, 1.5, 3.0, 1.5]);
        let faults: Vec<f64> = v
            .phases
            .iter()
            .map(|p| p.minor_faults_per_process)
            .collect();
        assert_eq!(faults, [15.0, 30.0, 45.0, 15.0, 30.0, 15.0]);
    }

    fn record(id: &str, role: &str, cpu_ns: u64, switches: u64) -> CpuRecord {
        let start = Usage::default();
        let end = Usage {
            user_ns: cpu_ns / 2,
            system_ns: cpu_ns / 2,
            voluntary_switches: switches,
            involuntary_switches: 0,
            minor_faults: switches * 3,
        };
        CpuRecord {
            id: id.into(),
            role: role.into(),
            pid: 1,
            start: Some(start),
            loop_end: Some(end),
            exit: end,
            startup: Vec::new(),
            start_at_ns: None,
            loop_end_at_ns: None,
        }
    }

    #[test]
    fn totals_are_per_agent_process_tick_and_roles_per_their_own() {
        let records = [
            record("reference", "reference", 1000, 10),
            record("v1", "vehicle", 2000, 20),
            record("v2", "vehicle", 4000, 20),
            record("monitor", "monitor", 3000, 30),
            record("launcher", "launcher", 2000, 10),
        ];
        let s = summarise(&records, 4, 10).unwrap();
        assert_eq!(s.per_process_tick_ns, 12000.0 / 40.0);
        assert!((s.total_s() - 12000e-9).abs() < 1e-15);
        assert_eq!(s.wakeups_per_process_tick, 90.0 / 40.0);
        assert_eq!(s.system_share, 0.5);
        assert_eq!(s.by_role["vehicle"].cpu_per_process_tick_ns, 6000.0 / 20.0);
        assert_eq!(s.by_role["vehicle"].processes, 2);
        assert_eq!(s.by_role["vehicle"].minor_faults_per_process, 60.0);
        assert_eq!(s.by_role["launcher"].cpu_per_process_tick_ns, 200.0);
    }

    #[test]
    fn a_missing_agent_is_an_error() {
        let records = [record("v1", "vehicle", 1, 1)];
        assert!(summarise(&records, 2, 10).is_err());
        let mut unfinished = record("v1", "vehicle", 1, 1);
        unfinished.loop_end = None;
        assert!(summarise(&[unfinished], 1, 10).is_err());
    }
}
