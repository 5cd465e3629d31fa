//! What the kernel says of a process (`/proc/<pid>/stat`, proc(5)), for tests that
//! signal the agents of a run: one parser for every test.

/// The fields of `/proc/<pid>/stat` after the command name, so that `fields[0]` is
/// field 3 (the state) and `fields[n - 3]` field n; `None` if there is no such
/// process (the command name may hold spaces and parentheses: the last `)` ends it).
pub fn stat_fields(pid: i32) -> Option<Vec<String>> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let (_, after) = stat.rsplit_once(')')?;
    Some(after.split_whitespace().map(str::to_owned).collect())
}

/// The process's state letter (`R`, `S`, `T` stopped, `Z` zombie, ...), `None` if
/// there is no such process.
pub fn state(pid: i32) -> Option<char> {
    stat_fields(pid)?.first()?.chars().next()
}

/// The process exists and has not died: a zombie is as good as gone.
pub fn alive(pid: i32) -> bool {
    state(pid).is_some_and(|s| s != 'Z')
}

/// The process is stopped (SIGSTOP): state `T`.
pub fn stopped(pid: i32) -> bool {
    state(pid) == Some('T')
}

/// The pid of agent `id` in a run's `agents.json`.
pub fn pid_of(agents: &[serde_json::Value], id: &str) -> i32 {
    let agent = agents
        .iter()
        .find(|a| a["id"] == id)
        .unwrap_or_else(|| panic!("no agent {id} in agents.json"));
    agent["pid"].as_i64().expect("a pid") as i32
}
