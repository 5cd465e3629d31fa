//! The names of everything a multi-host run puts on the network (Zenoh key
//! expressions), all under `formation/<run>/`, so that two runs never see each other:
//!
//! | key | what |
//! |---|---|
//! | `formation/<run>/state/<agent>` | batches of an agent's states ([`super::wire`]) |
//! | `formation/<run>/journal/<agent>` | queryable: a step range of an agent's journal |
//! | `formation/<run>/host/<host>/<hash>` | liveliness: a host's launcher, with its scenario's hash |
//! | `formation/<run>/gateway/<host>` | liveliness: a host's gateway |
//! | `formation/<run>/ready/<host>` | liveliness: every agent of the host is connected |
//! | `formation/<run>/start/<ns>` | liveliness: the start instant (CLOCK_REALTIME ns) |
//! | `formation/<run>/released` | liveliness: the monitor has every state |
//! | `formation/<run>/verdict/<code>` | liveliness: the run's exit code |
//! | `formation/<run>/abort/<host>` | liveliness: a host gave up |
//! | `formation/<run>/fault/<index>` | liveliness: the planned fault of that index was injected |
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

    pub fn state(&self, agent: &str) -> String {
        format!("{}/state/{agent}", self.root)
    }

    pub fn journal(&self, agent: &str) -> String {
        format!("{}/journal/{agent}", self.root)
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

    pub fn start(&self, realtime_ns: u64) -> String {
        format!("{}/start/{realtime_ns}", self.root)
    }

    pub fn released(&self) -> String {
        format!("{}/released", self.root)
    }

    pub fn verdict(&self, code: i32) -> String {
        format!("{}/verdict/{code}", self.root)
    }

    pub fn abort(&self, host: &str) -> String {
        format!("{}/abort/{host}", self.root)
    }

    pub fn clock(&self, host: &str) -> String {
        format!("{}/clock/{host}", self.root)
    }

    pub fn fault(&self, index: usize) -> String {
        format!("{}/fault/{index}", self.root)
    }

    pub fn faults(&self, host: &str) -> String {
        format!("{}/faults/{host}", self.root)
    }

    pub fn record(&self, host: &str) -> String {
        format!("{}/record/{host}", self.root)
    }

    /// Every liveliness token of the run (hosts, gateways, barrier, verdict).
    pub fn all(&self) -> String {
        format!("{}/**", self.root)
    }

    /// What a token of this run says, from its key expression.
    pub fn parse(&self, key: &str) -> Option<Token> {
        let rest = key.strip_prefix(&self.root)?.strip_prefix('/')?;
        let parts: Vec<&str> = rest.split('/').collect();
        Some(match parts.as_slice() {
            ["host", host, hash] => Token::Host {
                host: (*host).to_owned(),
                scenario_hash: u64::from_str_radix(hash, 16).ok()?,
            },
            ["gateway", host] => Token::Gateway((*host).to_owned()),
            ["ready", host] => Token::Ready((*host).to_owned()),
            ["start", ns] => Token::Start(ns.parse().ok()?),
            ["released"] => Token::Released,
            ["verdict", code] => Token::Verdict(code.parse().ok()?),
            ["abort", host] => Token::Abort((*host).to_owned()),
            ["fault", index] => Token::Fault(index.parse().ok()?),
            _ => return None,
        })
    }
}

/// A liveliness token of a run, parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Token {
    Host { host: String, scenario_hash: u64 },
    Gateway(String),
    Ready(String),
    Start(u64),
    Released,
    Verdict(i32),
    Abort(String),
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
    fn every_token_reads_back() {
        let keys = RunKeys::new("r").unwrap_or_else(|e| panic!("{e}"));
        let cases = [
            (
                keys.host("alpha", 0xabc),
                Token::Host {
                    host: "alpha".into(),
                    scenario_hash: 0xabc,
                },
            ),
            (keys.gateway("b"), Token::Gateway("b".into())),
            (keys.ready("b"), Token::Ready("b".into())),
            (keys.start(17), Token::Start(17)),
            (keys.released(), Token::Released),
            (keys.verdict(1), Token::Verdict(1)),
            (keys.abort("c"), Token::Abort("c".into())),
            (keys.fault(3), Token::Fault(3)),
        ];
        for (key, token) in cases {
            assert_eq!(keys.parse(&key), Some(token), "{key}");
        }
        assert_eq!(keys.parse("formation/other/ready/b"), None);
        assert_eq!(keys.parse("formation/r/state/v1"), None);
    }
}
