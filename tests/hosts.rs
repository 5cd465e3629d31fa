//! Scenarios with `host` keys through the real binary (issue 9): `check` prints the
//! placement, `simulate` ignores it bit for bit, `launch` refuses flags that make no
//! sense for the scenario (exit 2), and a bad host name is exit 2 from every command
//! with its file, line and column. Multi-host runs themselves: tests/multi_host.rs.

mod common;

use common::*;

/// scenarios/two-hosts.toml without its `host` lines.
fn stripped(text: &str) -> String {
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("host ="))
        .collect();
    kept.join("\n") + "\n"
}

#[test]
fn check_prints_the_placement_of_two_hosts() {
    let file = scenario("two-hosts.toml");
    let out = formation(&["check", file.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let printed = stdout(&out);
    assert!(
        printed.lines().any(|l| l
            == "  hosts: alpha (reference, v1, v4, monitor), bravo (v2, v3); \
                5 edges cross hosts: v1->v2, v1->v3, v3->v4, v2->monitor, v3->monitor"),
        "{printed}"
    );
    // Without host keys there is nothing to print.
    let out = formation(&["check", scenario("paper-example-3.toml").to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(!stdout(&out).contains("hosts:"), "{}", stdout(&out));
}

#[test]
fn simulate_ignores_placement_bit_for_bit() {
    let dir = TestDir::new("hosts-simulate");
    let text = std::fs::read_to_string(scenario("two-hosts.toml")).unwrap();
    let plain = stripped(&text);
    assert_eq!(text.matches("host = ").count(), 4, "the file changed");
    assert!(!plain.contains("host ="));
    let plain_file = dir.path("no-hosts.toml");
    std::fs::write(&plain_file, &plain).unwrap();
    let out = formation(&["check", plain_file.to_str().unwrap()]);
    assert!(!stdout(&out).contains("hosts:"), "{}", stdout(&out));

    let mut csv = Vec::new();
    for (file, out_name) in [
        (scenario("two-hosts.toml"), "with"),
        (plain_file, "without"),
    ] {
        let out_dir = dir.path(out_name);
        let out = formation(&[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let bytes = std::fs::read(out_dir.join("trajectory.csv")).unwrap();
        assert!(bytes.len() > 1000, "a trajectory of 1001 steps");
        csv.push((bytes, report_numbers(&out_dir.join("report.json"))));
    }
    assert!(
        csv[0].0 == csv[1].0,
        "trajectory.csv differs with host keys"
    );
    assert_eq!(csv[0].1, csv[1].1);
}

#[test]
fn launch_flags_that_make_no_sense_exit_2_and_change_nothing() {
    let dir = TestDir::new("hosts-launch");
    let two = scenario("two-hosts.toml");
    let plain = scenario("paper-example-3.toml");
    let out_dir = dir.path("out");
    let cases: [(&std::path::Path, &[&str], &str); 6] = [
        (&two, &["--host", "charlie"], "--host charlie: "),
        (
            &two,
            &["--host", "alpha", "--join-timeout", "1e20"],
            "--join-timeout",
        ),
        (
            &plain,
            &["--mode", "realtime", "--speed", "1e-300"],
            "expected a speed from",
        ),
        (&two, &["--listen", "tcp/127.0.0.1:1"], "need --host NAME"),
        (&plain, &["--host", "alpha"], "more than one host"),
        (
            &two,
            &["--host", "alpha", "--run", "a/b"],
            "run name \"a/b\"",
        ),
    ];
    for (file, flags, says) in cases {
        let mut args = vec![
            "launch",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ];
        args.extend_from_slice(flags);
        let out = formation(&args);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{flags:?}: {err}");
        assert!(err.contains(says), "{flags:?}: {err}");
        assert!(!out_dir.exists(), "{flags:?}: launch wrote outputs");
    }
}

#[test]
fn a_host_launch_without_mutual_tls_or_with_wrong_files_exits_2_and_changes_nothing() {
    let dir = TestDir::new("hosts-tls");
    let two = scenario("two-hosts.toml");
    let out_dir = dir.path("out");
    let certs = dir.path("certs");
    let made = formation(&[
        "certs",
        "--hosts",
        "alpha,bravo",
        "--out",
        certs.to_str().unwrap(),
    ]);
    assert_eq!(code(&made), 0, "{}", stderr(&made));
    let only_bravo = dir.path("only-bravo");
    let made = formation(&[
        "certs",
        "--hosts",
        "bravo",
        "--out",
        only_bravo.to_str().unwrap(),
    ]);
    assert_eq!(code(&made), 0, "{}", stderr(&made));
    let (c, b) = (certs.to_str().unwrap(), only_bravo.to_str().unwrap());
    let bravo_pem = certs.join("bravo.pem");
    let bravo_pem = bravo_pem.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--listen", "tcp/127.0.0.1:1"], "needs --tls DIR"),
        (
            vec!["--listen", "tcp/127.0.0.1:1", "--tls", c],
            "a plain TCP endpoint",
        ),
        (
            vec!["--listen", "tls/127.0.0.1:1", "--insecure"],
            "needs certificates",
        ),
        (
            vec!["--listen", "udp/127.0.0.1:1", "--insecure"],
            "speaks tcp/ and tls/ only",
        ),
        (
            vec!["--listen", "quic/127.0.0.1:1", "--tls", c],
            "speaks tcp/ and tls/ only",
        ),
        (
            vec!["--listen", "tls/127.0.0.1:1", "--tls", b],
            "alpha.pem: cannot read",
        ),
        (
            vec![
                "--listen",
                "tls/127.0.0.1:1",
                "--tls",
                c,
                "--tls-cert",
                bravo_pem,
            ],
            "not of host \"alpha\"",
        ),
        (vec!["--insecure", "--tls", c], "cannot be used with"),
    ];
    for (flags, says) in cases {
        let mut args = vec![
            "launch",
            two.to_str().unwrap(),
            "--host",
            "alpha",
            "--out",
            out_dir.to_str().unwrap(),
        ];
        args.extend_from_slice(&flags);
        let out = formation(&args);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{flags:?}: {err}");
        assert!(err.contains(says), "{flags:?}: {err}");
        assert!(!out_dir.exists(), "{flags:?}: launch wrote outputs");
    }
}

#[test]
fn certs_are_made_private_and_new_and_bad_requests_exit_2() {
    use std::os::unix::fs::PermissionsExt;
    let dir = TestDir::new("hosts-certs");
    let certs = dir.path("certs");
    let c = certs.to_str().unwrap();
    let made = formation(&[
        "certs",
        "--hosts",
        "alpha,bravo",
        "--ip",
        "alpha=10.1.2.3",
        "--out",
        c,
    ]);
    assert_eq!(code(&made), 0, "{}", stderr(&made));
    // Keys are the owner's only; certificates are public (0644 under the process's
    // umask, which formation sets to 077).
    for name in ["ca.key", "alpha.key", "bravo.key"] {
        let m = std::fs::metadata(certs.join(name))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(m & 0o777, 0o600, "{name}");
    }
    for name in ["ca.pem", "alpha.pem", "bravo.pem"] {
        let m = std::fs::metadata(certs.join(name))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(m & 0o700, 0o600, "{name}");
    }
    let before = std::fs::read(certs.join("alpha.key")).unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--hosts", "alpha", "--out", c], "exists already"),
        (&["--hosts", "a/b", "--out", c], "host name \"a/b\""),
        (
            &["--hosts", "alpha", "--ip", "charlie=10.0.0.1", "--out", c],
            "not one of the hosts",
        ),
        (
            &["--hosts", "alpha", "--ip", "alpha=ten", "--out", c],
            "not an IP address",
        ),
        (&["--hosts", "alpha", "--days", "0", "--out", c], "--days"),
    ];
    for (flags, says) in cases {
        let mut args = vec!["certs"];
        args.extend_from_slice(flags);
        let out = formation(&args);
        assert_eq!(code(&out), 2, "{flags:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{flags:?}: {}", stderr(&out));
    }
    assert_eq!(std::fs::read(certs.join("alpha.key")).unwrap(), before);
}

#[test]
fn one_host_named_runs_as_a_single_host_launch() {
    let dir = TestDir::new("hosts-one");
    let text = std::fs::read_to_string(scenario("paper-example-3.toml")).unwrap();
    let one = dir.path("one-host.toml");
    std::fs::write(
        &one,
        text.replacen("[reference]\n", "[reference]\nhost = \"alpha\"\n", 1),
    )
    .unwrap();
    let out_dir = dir.path("out");
    let out = formation(&[
        "launch",
        one.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(!out_dir.join("hosts").exists());
    assert!(!stdout(&out).contains("gateway"), "{}", stdout(&out));
    assert_nothing_left(&out_dir);
}

#[test]
fn bad_host_names_and_gateway_ids_exit_2_with_their_place() {
    let dir = TestDir::new("hosts-bad");
    let good = std::fs::read_to_string(scenario("two-hosts.toml")).unwrap();
    // (text to replace, its replacement, the bad value, what the message says)
    let cases = [
        (
            "host = \"bravo\"\n\n[[vehicles]]\nid = \"v3\"",
            "host = \"Bravo\"\n\n[[vehicles]]\nid = \"v3\"",
            "\"Bravo\"",
            "vehicle \"v2\": host = \"Bravo\" is not a host name: it contains 'B'",
        ),
        (
            "host = \"alpha\"\n\n[[vehicles]]\nid = \"v1\"",
            "host = \"al_pha\"\n\n[[vehicles]]\nid = \"v1\"",
            "\"al_pha\"",
            "reference.host = \"al_pha\" is not a host name: it contains '_'",
        ),
        (
            "tolerance = 1e-3",
            "tolerance = 1e-3\nhost = \"-m\"",
            "\"-m\"",
            "monitor.host = \"-m\" is not a host name: it starts with '-'",
        ),
        (
            "id = \"v4\"",
            "id = \"gateway-v4\"",
            "\"gateway-v4\"",
            "reserved for the per-host gateway agents",
        ),
    ];
    for (i, (from, to, value, named)) in cases.iter().enumerate() {
        assert_eq!(
            good.matches(from).count(),
            1,
            "the file no longer has {from:?}"
        );
        let text = good.replacen(from, to, 1);
        let at = text.find(value).unwrap();
        let line_start = text[..at].rfind('\n').map_or(0, |n| n + 1);
        let line = 1 + text[..at].matches('\n').count();
        let column = 1 + at - line_start;
        let file = dir.path(&format!("bad{i}.toml"));
        std::fs::write(&file, &text).unwrap();
        let out_dir = dir.path(&format!("out{i}"));
        for command in ["check", "simulate", "launch"] {
            let mut args = vec![command, file.to_str().unwrap()];
            if command != "check" {
                args.extend(["--out", out_dir.to_str().unwrap()]);
            }
            let out = formation(&args);
            let err = stderr(&out);
            assert_eq!(code(&out), 2, "{command} {to}: {err}");
            let place = format!("{}:{line}:{column}: ", file.display());
            assert!(
                err.lines().any(|l| l.contains(&place) && l.contains(named)),
                "{command}: expected {place}... {named} in: {err}"
            );
            assert!(!err.contains("panicked"), "{err}");
            assert!(!out_dir.exists(), "{command} wrote outputs");
        }
    }
}
