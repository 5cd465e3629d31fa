//! The names of everything a multi-host run puts on the network (Zenoh key
//! expressions), all under `formation/<run>/`, so that two runs never see each other.
//! The chunk after the kind is always the host that speaks (`<host>`): the host whose
//! agent's state it is, whose journal answers, whose launcher declares the token or
//! answers the query. So one access rule per host (it may speak only under its own
//! name: `formation/<run>/*/<host>/**`) binds every message to the certificate of the
//! host it claims to come from, and a receiver checks that the host named is the one
//! the scenario gives that role to (the agent's host, the monitor's host, ...):
//!
//! | key | what |
//! |---|---|
//! | `formation/<run>/state/<host>/<agent>` | batches of an agent's states ([`super::wire`]) |
//! | `formation/<run>/journal/<host>/<agent>` | queryable: a step range of an agent's journal |
//! | `formation/<run>/host/<host>/<hash>` | liveliness: a host's launcher, with its scenario's hash |
//! | `formation/<run>/gateway/<host>` | liveliness: a host's gateway |
//! | `formation/<run>/ready/<host>` | liveliness: every agent of the host is connected |
//! | `formation/<run>/start/<host>/<ns>` | liveliness: the start instant (CLOCK_REALTIME ns), from the reference's host |
//! | `formation/<run>/released/<host>` | liveliness: the monitor has every state (the monitor's host) |
//! | `formation/<run>/verdict/<host>/<code>` | liveliness: the run's exit code (the monitor's host) |
//! | `formation/<run>/abort/<host>` | liveliness: a host gave up |
//! | `formation/<run>/fault/<host>/<index>` | liveliness: the planned fault of that index was injected by that host |
//! | `formation/<run>/faults/<host>` | queryable: the faults given on that host's command line |
//! | `formation/<run>/clock/<host>` | queryable: the host's CLOCK_REALTIME |
//! | `formation/<run>/record/<host>` | queryable: the host's supervision record, once its agents are done |

/// The longest run name.
pub const MAX_RUN_NAME_LEN: usize = 64;

/// Why a string cannot name a run on the network.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunNameError {
    #[error("it is empty")]
    Empty,
    #[error("it is longer than {MAX_RUN_NAME_LEN} characters")]
    TooLong,
    #[error("it contains {0:?} (allowed: a-z, A-Z, 0-9, '-', '_', '.')")]
    Character(char),
}

/// Checks a run name (`--run`, or the scenario's name): it becomes one chunk of every
/// key expression, so no `/`, `*`, `$`, `?` or `#`.
pub fn check_run_name(name: &str) -> Result<(), RunNameError> {
    if name.is_empty() {
        return Err(RunNameError::Empty);
    }
    if name.chars().count() > MAX_RUN_NAME_LEN {
        return Err(RunNameError::TooLong);
    }
    match name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')))
    {
        Some(c) => Err(RunNameError::Character(c)),
        None => Ok(()),
    }
}

/// The key expressions of run `run` (a checked name).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunKeys {
    root: String,
}

impl RunKeys {
    pub fn new(run: &str) -> Result<RunKeys, RunNameError> {
        check_run_name(run)?;
        Ok(RunKeys {
            root: format!("formation/{run}"),
        })
    }

    /// The states of `agent`, which lives on `host`.
    pub fn state(&self, host: &str, agent: &str) -> String {
        format!("{}/state/{host}/{agent}", self.root)
    }

    /// The states of `agent` from whichever host puts them (a receiver subscribes to
    /// this and refuses, with [`RunKeys::speaker`], a host that is not the agent's).
    pub fn state_any(&self, agent: &str) -> String {
        format!("{}/state/*/{agent}", self.root)
    }

    /// The journal of `agent`, which lives on `host`.
    pub fn journal(&self, host: &str, agent: &str) -> String {
        format!("{}/journal/{host}/{agent}", self.root)
    }

    /// The journal of `agent`, asked of whichever host answers (the asker refuses,
    /// with [`RunKeys::speaker`], an answer from a host that is not the agent's).
    pub fn journal_any(&self, agent: &str) -> String {
        format!("{}/journal/*/{agent}", self.root)
    }

    pub fn host(&self, host: &str, scenario_hash: u64) -> String {
        format!("{}/host/{host}/{scenario_hash:016x}", self.root)
    }

    pub fn hosts(&self) -> String {
        format!("{}/host/**", self.root)
    }

    pub fn gateway(&self, host: &str) -> String {
        format!("{}/gateway/{host}", self.root)
    }

    pub fn ready(&self, host: &str) -> String {
        format!("{}/ready/{host}", self.root)
    }

    pub fn start(&self, host: &str, realtime_ns: u64) -> String {
        format!("{}/start/{host}/{realtime_ns}", self.root)
    }

    pub fn released(&self, host: &str) -> String {
        format!("{}/released/{host}", self.root)
    }

    pub fn verdict(&self, host: &str, code: i32) -> String {
        format!("{}/verdict/{host}/{code}", self.root)
    }

    pub fn abort(&self, host: &str) -> String {
        format!("{}/abort/{host}", self.root)
    }

    pub fn clock(&self, host: &str) -> String {
        format!("{}/clock/{host}", self.root)
    }

    pub fn fault(&self, host: &str, index: usize) -> String {
        format!("{}/fault/{host}/{index}", self.root)
    }

    pub fn faults(&self, host: &str) -> String {
        format!("{}/faults/{host}", self.root)
    }

    pub fn record(&self, host: &str) -> String {
        format!("{}/record/{host}", self.root)
    }

    /// Where host `host`'s gateway listens (a queryable of its launcher).
    pub fn endpoints(&self, host: &str) -> String {
        format!("{}/endpoints/{host}", self.root)
    }

    /// Every key of the run (its tokens: hosts, gateways, barrier, verdict).
    pub fn all(&self) -> String {
        format!("{}/**", self.root)
    }

    /// What host `host` may say: every key whose speaker is `host` (the access rule
    /// of its certificate).
    pub fn spoken_by(&self, host: &str) -> [String; 2] {
        [
            format!("{}/*/{host}", self.root),
            format!("{}/*/{host}/**", self.root),
        ]
    }

    /// The host that speaks on `key` (a key of this run), and what follows it.
    pub fn speaker<'k>(&self, key: &'k str) -> Option<(&'k str, &'k str)> {
        let rest = key.strip_prefix(self.root.as_str())?.strip_prefix('/')?;
        let (_kind, rest) = rest.split_once('/')?;
        Some(rest.split_once('/').unwrap_or((rest, "")))
    }

    /// What a token of this run says, and which host says it.
    pub fn parse(&self, key: &str) -> Option<Said> {
        let rest = key.strip_prefix(&self.root)?.strip_prefix('/')?;
        let parts: Vec<&str> = rest.split('/').collect();
        let (host, token) = match parts.as_slice() {
            ["host", host, hash] => (
                host,
                Token::Host {
                    scenario_hash: u64::from_str_radix(hash, 16).ok()?,
                },
            ),
            ["gateway", host] => (host, Token::Gateway),
            ["ready", host] => (host, Token::Ready),
            ["start", host, ns] => (host, Token::Start(ns.parse().ok()?)),
            ["released", host] => (host, Token::Released),
            ["verdict", host, code] => (host, Token::Verdict(code.parse().ok()?)),
            ["abort", host] => (host, Token::Abort),
            ["fault", host, index] => (host, Token::Fault(index.parse().ok()?)),
            _ => return None,
        };
        Some(Said {
            host: (*host).to_owned(),
            token,
        })
    }
}

/// A token of a run and the host that declared it (the key's speaker).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Said {
    pub host: String,
    pub token: Token,
}

/// A liveliness token of a run, parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Token {
    /// The host's launcher has joined, with its scenario's hash.
    Host {
        scenario_hash: u64,
    },
    Gateway,
    Ready,
    Start(u64),
    Released,
    Verdict(i32),
    Abort,
    Fault(usize),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_names_are_one_chunk_of_a_key() {
        assert_eq!(check_run_name("two-hosts_1.b"), Ok(()));
        assert_eq!(check_run_name(""), Err(RunNameError::Empty));
        assert_eq!(check_run_name("a/b"), Err(RunNameError::Character('/')));
        assert_eq!(check_run_name("a*"), Err(RunNameError::Character('*')));
        assert_eq!(check_run_name(&"x".repeat(65)), Err(RunNameError::TooLong));
    }

    #[test]
    fn every_token_reads_back_with_its_speaker() {
        let keys = RunKeys::new("r").unwrap_or_else(|e| panic!("{e}"));
        let said = |host: &str, token| {
            Some(Said {
                host: host.into(),
                token,
            })
        };
        let cases = [
            (
                keys.host("alpha", 0xabc),
                said(
                    "alpha",
                    Token::Host {
                        scenario_hash: 0xabc,
                    },
                ),
            ),
            (keys.gateway("b"), said("b", Token::Gateway)),
            (keys.ready("b"), said("b", Token::Ready)),
            (keys.start("a", 17), said("a", Token::Start(17))),
            (keys.released("m"), said("m", Token::Released)),
            (keys.verdict("m", 1), said("m", Token::Verdict(1))),
            (keys.abort("c"), said("c", Token::Abort)),
            (keys.fault("c", 3), said("c", Token::Fault(3))),
        ];
        for (key, token) in cases {
            assert_eq!(keys.parse(&key), token, "{key}");
        }
        assert_eq!(keys.parse("formation/other/ready/b"), None);
        assert_eq!(keys.parse("formation/r/state/a/v1"), None);
        assert_eq!(keys.parse("formation/r/verdict/0"), None);
    }

    #[test]
    fn every_key_names_its_speaker() {
        let keys = RunKeys::new("r").unwrap_or_else(|e| panic!("{e}"));
        let all = [
            keys.state("a", "v1"),
            keys.journal("a", "v1"),
            keys.host("a", 1),
            keys.gateway("a"),
            keys.ready("a"),
            keys.start("a", 5),
            keys.released("a"),
            keys.verdict("a", 0),
            keys.abort("a"),
            keys.fault("a", 2),
            keys.faults("a"),
            keys.clock("a"),
            keys.record("a"),
            keys.endpoints("a"),
        ];
        for key in &all {
            assert_eq!(keys.speaker(key).map(|s| s.0), Some("a"), "{key}");
        }
        assert_eq!(keys.speaker(&keys.state("a", "v1")), Some(("a", "v1")));
        assert_eq!(keys.speaker(&keys.ready("a")), Some(("a", "")));
        assert_eq!(keys.speaker("formation/other/state/a/v1"), None);
    }
}
