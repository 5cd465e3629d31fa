//! The access rules of a mutually authenticated run, derived from the scenario's
//! placement: each host of the scenario is a subject, known by its certificate's
//! common name, that may read anything of the run but may put, answer, offer a
//! queryable or declare a token only under its own name (`formation/<run>/*/<host>`
//! and below: see `RunKeys::spoken_by`), so that with a valid certificate a host
//! speaks for its own agents and its own role only. Anything else, and anything from
//! a peer that is not one of the hosts, is denied. Every session of the run (each
//! host's launcher and gateway) enforces them on what it receives.

use formation_runtime::transport::RunKeys;
use serde_json::{Value, json};

/// What a host may receive from any host of the run (reading, asking).
const READ: [&str; 4] = [
    "declare_subscriber",
    "query",
    "declare_liveliness_subscriber",
    "liveliness_query",
];
/// What a host may say only under its own name.
const SPEAK: [&str; 4] = ["put", "reply", "declare_queryable", "liveliness_token"];

/// Zenoh's `access_control` configuration for run `keys` between `hosts`.
pub fn rules(keys: &RunKeys, hosts: &[String]) -> Value {
    let run = [keys.all()];
    let mut rules = vec![
        json!({
            "id": "read-the-run",
            "permission": "allow",
            "flows": ["ingress", "egress"],
            "messages": READ,
            "key_exprs": run,
        }),
        json!({
            "id": "send-to-the-run",
            "permission": "allow",
            "flows": ["egress"],
            "messages": SPEAK,
            "key_exprs": run,
        }),
    ];
    let mut subjects = Vec::new();
    let mut policies = Vec::new();
    for (i, host) in hosts.iter().enumerate() {
        rules.push(json!({
            "id": format!("speak-as-{i}"),
            "permission": "allow",
            "flows": ["ingress"],
            "messages": SPEAK,
            "key_exprs": keys.spoken_by(host),
        }));
        subjects.push(json!({
            "id": format!("host-{i}"),
            "cert_common_names": [host],
        }));
        policies.push(json!({
            "rules": ["read-the-run", "send-to-the-run", format!("speak-as-{i}")],
            "subjects": [format!("host-{i}")],
        }));
    }
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use zenoh::key_expr::KeyExpr;

    fn includes(expr: &str, key: &str) -> bool {
        let e = KeyExpr::new(expr.to_owned()).unwrap();
        let k = KeyExpr::new(key.to_owned()).unwrap();
        e.includes(&k)
    }

    #[test]
    fn a_host_may_speak_under_its_own_name_only() {
        let keys = RunKeys::new("r").unwrap();
        let spoken = [
            keys.state("alpha", "v1"),
            keys.journal("alpha", "v1"),
            keys.host("alpha", 7),
            keys.gateway("alpha"),
            keys.ready("alpha"),
            keys.start("alpha", 5),
            keys.released("alpha"),
            keys.verdict("alpha", 0),
            keys.abort("alpha"),
            keys.fault("alpha", 2),
            keys.faults("alpha"),
            keys.clock("alpha"),
            keys.record("alpha"),
            keys.endpoints("alpha"),
        ];
        let [one, below] = keys.spoken_by("alpha");
        let [b_one, b_below] = keys.spoken_by("bravo");
        for key in &spoken {
            assert!(includes(&one, key) || includes(&below, key), "{key}");
            assert!(!includes(&b_one, key) && !includes(&b_below, key), "{key}");
            assert!(includes(&keys.all(), key), "{key}");
        }
        // Another run's keys are no host's.
        let other = RunKeys::new("r2").unwrap();
        assert!(!includes(&one, &other.state("alpha", "v1")));
        assert!(!includes(&keys.all(), &other.state("alpha", "v1")));
    }

    #[test]
    fn the_rules_are_a_configuration_zenoh_takes() {
        let keys = RunKeys::new("r").unwrap();
        let hosts = ["alpha".to_string(), "bravo".to_string()];
        let mut config = zenoh::Config::default();
        let text = rules(&keys, &hosts).to_string();
        config.insert_json5("access_control", &text).unwrap();
        let back: Value =
            serde_json::from_str(&config.get_json("access_control").unwrap()).unwrap();
        assert_eq!(back["enabled"], true);
        assert_eq!(back["default_permission"], "deny");
        assert_eq!(back["subjects"][1]["cert_common_names"][0], "bravo");
    }
}
