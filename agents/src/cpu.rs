//! The CPU time and wake-ups of this process, for `formation bench tree`.
//!
//! Every agent (and every `bench-floor-agent`) takes three readings of
//! getrusage(RUSAGE_SELF), which covers all of its threads: when the common start
//! instant arrives ([`mark_start`]; a deterministic vehicle, which is sent none, when
//! its first input arrives), when its loop has published its last state or,
//! for the monitor, recorded the last one ([`mark_loop_end`]), and just before it
//! exits. It writes them to `<out>/cpu/<id>.json`:
//!
//! ```json
//! {"id": "v1", "role": "vehicle", "pid": 1234,
//!  "start":    {"user_ns": 0, "system_ns": 0, "voluntary_switches": 0, "involuntary_switches": 0},
//!  "loop_end": {...}, "exit": {...},
//!  "startup": [{"phase": "exec", "at": {...}}, {"phase": "plan", "at": {...}}, ...],
//!  "start_at_ns": 48164452330407, "loop_end_at_ns": 48164463561288}
//! ```
//!
//! `start_at_ns` and `loop_end_at_ns` are the CLOCK_MONOTONIC instants of the `start`
//! and `loop_end` readings: the loop's window.
//!
//! `startup` holds the readings at the end of each step of the agent's start-up
//! ([`mark_phase`], [`StartupPhase`]), so that where a start-up's CPU goes can be
//! told apart (`bench throughput` prints it per role).
//! `start` and `loop_end` are `null` if the process never got there. The run's CPU of a
//! process is `loop_end - start` (start-up, output writing and lingering left out);
//! voluntary context switches are its wake-ups (each is a sleep that ended). User +
//! system is exact (the scheduler's runtime); the kernel splits it between the two by
//! timer-tick sampling, so the split of a process using a few microseconds per tick
//! is only indicative. A restarted agent writes the file again: only its last process
//! is in it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::AgentError;
use formation_runtime::record::bounded_read::{bounds, read_bytes};
use formation_runtime::transport::monotonic_ns;

/// One getrusage(RUSAGE_SELF) reading (user and system time in ns, context switches).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Usage {
    pub user_ns: u64,
    pub system_ns: u64,
    /// Sleeps that ended (`ru_nvcsw`): the process's wake-ups.
    pub voluntary_switches: u64,
    /// Preemptions (`ru_nivcsw`).
    pub involuntary_switches: u64,
    /// Page faults served without I/O (`ru_minflt`): first touches of memory.
    #[serde(default)]
    pub minor_faults: u64,
}

impl Usage {
    /// This process's usage so far (all threads). Zero if getrusage fails, which it
    /// cannot with RUSAGE_SELF and a valid buffer.
    pub fn now() -> Usage {
        let mut ru = std::mem::MaybeUninit::<libc::rusage>::zeroed();
        // SAFETY: getrusage writes one `struct rusage` into the buffer, which is valid,
        // writable and of that type; RUSAGE_SELF is a valid `who`. rustix has no getrusage.
        let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, ru.as_mut_ptr()) };
        if rc != 0 {
            return Usage::default();
        }
        // SAFETY: zero-initialised, then filled by the successful call above; every bit
        // pattern is a valid `rusage` (plain integers).
        let ru = unsafe { ru.assume_init() };
        let ns = |tv: libc::timeval| tv.tv_sec as u64 * 1_000_000_000 + tv.tv_usec as u64 * 1_000;
        Usage {
            user_ns: ns(ru.ru_utime),
            system_ns: ns(ru.ru_stime),
            voluntary_switches: ru.ru_nvcsw as u64,
            involuntary_switches: ru.ru_nivcsw as u64,
            minor_faults: ru.ru_minflt as u64,
        }
    }

    /// User plus system time.
    pub fn cpu_ns(&self) -> u64 {
        self.user_ns + self.system_ns
    }

    /// What was used between `earlier` and `self`.
    pub fn since(&self, earlier: &Usage) -> Usage {
        Usage {
            user_ns: self.user_ns.saturating_sub(earlier.user_ns),
            system_ns: self.system_ns.saturating_sub(earlier.system_ns),
            voluntary_switches: self
                .voluntary_switches
                .saturating_sub(earlier.voluntary_switches),
            involuntary_switches: self
                .involuntary_switches
                .saturating_sub(earlier.involuntary_switches),
            minor_faults: self.minor_faults.saturating_sub(earlier.minor_faults),
        }
    }

    /// The sum of two usages.
    pub fn plus(&self, other: &Usage) -> Usage {
        Usage {
            user_ns: self.user_ns + other.user_ns,
            system_ns: self.system_ns + other.system_ns,
            voluntary_switches: self.voluntary_switches + other.voluntary_switches,
            involuntary_switches: self.involuntary_switches + other.involuntary_switches,
            minor_faults: self.minor_faults + other.minor_faults,
        }
    }
}

/// The steps of an agent's start-up, each reading taken when it ends (`start`, when
/// the common start instant arrives, ends the last: the wait for the others).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartupPhase {
    /// The process is running the agent's code: the exec, the dynamic loader's
    /// relocations, the runtime's and the arguments' set-up.
    Exec,
    /// The run plan is read (the scenario the agent runs).
    Plan,
    /// Its iceoryx2 node, services and ports are open.
    Ports,
    /// Every subscriber it waits for is connected, and it is to its parent.
    Handshake,
    /// Its ports are warm and its journal open: it says it is ready.
    Ready,
}

impl StartupPhase {
    /// Every phase, in start-up order.
    pub const ALL: [StartupPhase; 5] = [
        StartupPhase::Exec,
        StartupPhase::Plan,
        StartupPhase::Ports,
        StartupPhase::Handshake,
        StartupPhase::Ready,
    ];

    /// The name used in records and tables.
    pub fn name(self) -> &'static str {
        match self {
            StartupPhase::Exec => "exec",
            StartupPhase::Plan => "plan",
            StartupPhase::Ports => "ports",
            StartupPhase::Handshake => "handshake",
            StartupPhase::Ready => "ready",
        }
    }
}

/// The reading at the end of one start-up phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PhaseMark {
    pub phase: StartupPhase,
    pub at: Usage,
}

static PHASES: std::sync::Mutex<Vec<PhaseMark>> = std::sync::Mutex::new(Vec::new());

/// Takes the reading at the end of `phase` (only the first of each phase counts).
pub fn mark_phase(phase: StartupPhase) {
    let at = Usage::now();
    let mut phases = PHASES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if phases.iter().all(|m| m.phase != phase) {
        phases.push(PhaseMark { phase, at });
    }
}

static START: OnceLock<(Usage, u64)> = OnceLock::new();
static LOOP_END: OnceLock<(Usage, u64)> = OnceLock::new();

/// Takes the `start` reading and its instant (the first call counts).
pub fn mark_start() {
    let _ = START.set((Usage::now(), monotonic_ns()));
}

/// Takes the `loop_end` reading and its instant (the first call counts).
pub fn mark_loop_end() {
    let _ = LOOP_END.set((Usage::now(), monotonic_ns()));
}

/// The content of `<out>/cpu/<id>.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CpuRecord {
    pub id: String,
    pub role: String,
    pub pid: u32,
    pub start: Option<Usage>,
    pub loop_end: Option<Usage>,
    pub exit: Usage,
    /// The readings at the end of each start-up phase the process went through, in
    /// order (none in a record of a build before them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub startup: Vec<PhaseMark>,
    /// CLOCK_MONOTONIC in ns when `start` and `loop_end` were read (none in a record
    /// of a build before them): the loop's window, for a profile of the loop alone
    /// (`benches/pipeline_perf.sh`, whose `perf record -k mono` samples carry the same
    /// clock).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_at_ns: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loop_end_at_ns: Option<u64>,
}

impl CpuRecord {
    /// The loop's usage, `loop_end - start`, if both readings were taken.
    pub fn run(&self) -> Option<Usage> {
        Some(self.loop_end?.since(&self.start?))
    }
}

/// The folder of a run's CPU records.
pub fn cpu_dir(out: &Path) -> PathBuf {
    out.join("cpu")
}

/// Writes this process's record (with the `exit` reading taken now) to
/// `<out>/cpu/<id>.json`.
pub fn write_record(out: &Path, id: &str, role: &str) -> Result<(), AgentError> {
    let record = CpuRecord {
        id: id.to_string(),
        role: role.to_string(),
        pid: std::process::id(),
        start: START.get().map(|s| s.0),
        loop_end: LOOP_END.get().map(|s| s.0),
        exit: Usage::now(),
        startup: PHASES
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone(),
        start_at_ns: START.get().map(|s| s.1),
        loop_end_at_ns: LOOP_END.get().map(|s| s.1),
    };
    let dir = cpu_dir(out);
    let path = dir.join(format!("{id}.json"));
    let failed = |source: std::io::Error| AgentError::CpuRecord {
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(&dir).map_err(failed)?;
    let text = serde_json::to_string(&record).map_err(|e| failed(e.into()))?;
    std::fs::write(&path, text + "\n").map_err(failed)
}

/// Reads every record of `<out>/cpu/` (none if the folder does not exist).
pub fn read_records(out: &Path) -> Result<Vec<CpuRecord>, AgentError> {
    let dir = cpu_dir(out);
    let entries = match std::fs::read_dir(&dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => {
            return Err(AgentError::CpuRecord {
                path: dir,
                source: e,
            });
        }
    };
    let mut records = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|e| AgentError::CpuRecord {
                path: dir.clone(),
                source: e,
            })?
            .path();
        if path.extension().is_none_or(|x| x != "json") {
            continue;
        }
        let bad = |source: std::io::Error| AgentError::CpuRecord {
            path: path.clone(),
            source,
        };
        let text =
            read_bytes(&path, &bounds::SMALL_RECORD).map_err(|e| bad(std::io::Error::other(e)))?;
        records.push(serde_json::from_slice(&text).map_err(|e| bad(e.into()))?);
    }
    records.sort_by(|a: &CpuRecord, b| a.id.cmp(&b.id));
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// This process's CPU time by the clock the kernel keeps per process.
    fn process_cpu_ns() -> u64 {
        let t = rustix::time::clock_gettime(rustix::time::ClockId::ProcessCPUTime);
        t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
    }

    #[test]
    fn usage_counts_the_cpu_spent_and_the_sleeps_that_ended() {
        const SPIN_NS: u64 = 30_000_000;
        // getrusage reads the same runtime as the process clock, its user and system
        // parts each truncated to microseconds.
        const ROUNDING_NS: u64 = 4_000;
        let clock_a = process_cpu_ns();
        let a = Usage::now();
        let spun_from = process_cpu_ns();
        let mut x = 0u64;
        while process_cpu_ns() - spun_from < SPIN_NS {
            for i in 0..10_000u64 {
                x = x.wrapping_mul(31).wrapping_add(i);
            }
        }
        std::hint::black_box(x);
        std::thread::sleep(std::time::Duration::from_millis(2));
        let b = Usage::now();
        let clock_b = process_cpu_ns();
        let used = b.since(&a).cpu_ns();
        assert!(
            used + ROUNDING_NS >= SPIN_NS,
            "30 ms of CPU spun, getrusage says {used} ns"
        );
        assert!(
            used <= clock_b - clock_a + ROUNDING_NS,
            "getrusage says {used} ns, the process clock around it {} ns",
            clock_b - clock_a
        );
        assert!(
            b.voluntary_switches > a.voluntary_switches,
            "a sleep that ended is a voluntary switch: {a:?} then {b:?}"
        );
    }

    #[test]
    fn since_saturates_and_plus_adds_it_back() {
        let a = Usage {
            user_ns: 5,
            system_ns: 7,
            voluntary_switches: 1,
            involuntary_switches: 9,
            minor_faults: 100,
        };
        let b = Usage {
            user_ns: 15,
            system_ns: 8,
            voluntary_switches: 4,
            involuntary_switches: 9,
            minor_faults: 130,
        };
        let d = b.since(&a);
        assert_eq!((d.user_ns, d.system_ns, d.cpu_ns()), (10, 1, 11));
        assert_eq!((d.voluntary_switches, d.involuntary_switches), (3, 0));
        assert_eq!(d.minor_faults, 30);
        assert_eq!(d.plus(&a), b);
        assert_eq!(a.since(&b), Usage::default());
    }

    #[test]
    fn a_record_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        mark_start();
        mark_loop_end();
        write_record(dir.path(), "v1", "vehicle").unwrap();
        let records = read_records(dir.path()).unwrap();
        assert_eq!(records.len(), 1);
        assert_eq!(records[0].id, "v1");
        assert_eq!(records[0].role, "vehicle");
        assert_eq!(records[0].pid, std::process::id());
        assert!(records[0].run().is_some());
        let (start, end) = (records[0].start_at_ns, records[0].loop_end_at_ns);
        assert!(
            matches!((start, end), (Some(a), Some(b)) if a <= b),
            "the loop's window is read in order: {start:?} then {end:?}"
        );
    }

    #[test]
    fn no_folder_means_no_records() {
        assert!(
            read_records(Path::new("/nonexistent/formation"))
                .unwrap()
                .is_empty()
        );
    }
}
