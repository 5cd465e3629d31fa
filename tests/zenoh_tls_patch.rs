//! Zenoh's TLS link, the transport between hosts by default, is the patched one in
//! `patches/zenoh-link-tls` (README there): the build resolves the crate to that
//! folder, and the folder shares no stream through `unsafe` code. Every multi-host
//! test over TLS (`multi_host.rs`, `multi_host_netns.rs`, `security_netns.rs`, the
//! bench's two-host runs) runs through it.

mod common;

use common::repo;
use std::process::Command;

#[test]
fn the_build_takes_zenoh_link_tls_from_the_patched_folder() {
    // This machine's platform only: the others' dependencies are never fetched.
    let rustc = Command::new("rustc")
        .arg("-vV")
        .output()
        .expect("rustc runs");
    let host = String::from_utf8_lossy(&rustc.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_owned))
        .expect("rustc -vV names the host");
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--offline"])
        .args(["--filter-platform", &host])
        .current_dir(repo())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages = meta["packages"].as_array().unwrap();
    let links: Vec<&serde_json::Value> = packages
        .iter()
        .filter(|p| p["name"] == "zenoh-link-tls")
        .collect();
    assert_eq!(links.len(), 1, "one zenoh-link-tls in the build: {links:?}");
    let link = links[0];
    assert!(
        link["source"].is_null(),
        "zenoh-link-tls comes from a registry, not the patch: {}",
        link["source"]
    );
    let manifest = std::path::PathBuf::from(link["manifest_path"].as_str().unwrap());
    assert_eq!(
        manifest,
        repo().join("patches/zenoh-link-tls/Cargo.toml"),
        "zenoh-link-tls is taken from elsewhere"
    );
    // The version zenoh asks for (`=1.10.2` in zenoh-links), so the patch applies.
    let zenoh = packages
        .iter()
        .find(|p| p["name"] == "zenoh")
        .expect("zenoh in the build");
    assert_eq!(link["version"], zenoh["version"]);
}

#[test]
fn the_patched_link_shares_its_stream_through_no_unsafe_code() {
    let src = repo().join("patches/zenoh-link-tls/src");
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            assert!(
                !code.contains("unsafe") && !code.contains("UnsafeCell"),
                "{}:{}: {line}",
                path.display(),
                i + 1
            );
        }
    }
    let unicast = std::fs::read_to_string(src.join("unicast.rs")).unwrap();
    assert!(
        unicast.contains("inner: Mutex<TlsStream<TcpStream>>"),
        "the link's stream is no longer behind its mutex"
    );
}
