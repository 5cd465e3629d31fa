//! `FORMATION_NO_PIE=1` links the `formation` binary as a position-dependent
//! executable (`-no-pie`): no relocations for the loader to apply at each of a run's
//! process starts, at the price of ASLR for the binary's own image (its libraries,
//! stack and heap stay randomised). Off by default; `benches/startup_pie.sh` measures
//! what it saves (BENCHMARKS "Start-up").

fn main() {
    println!("cargo:rerun-if-env-changed=FORMATION_NO_PIE");
    if std::env::var_os("FORMATION_NO_PIE").is_some_and(|v| v == "1") {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
