#!/usr/bin/env bash
# What zenoh (as this workspace takes it: 1.10, TCP only) adds to a cold release build:
# builds a throwaway crate that depends on zenoh alone, in a fresh target folder, and
# prints the packages it pulls in and the time taken. Leaves nothing behind.
set -euo pipefail
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
cat > "$dir/Cargo.toml" <<'TOML'
[package]
name = "zenoh-cold-build"
version = "0.1.0"
edition = "2024"
[dependencies]
zenoh = { version = "1.10", default-features = false, features = ["transport_tcp"] }
[profile.release]
debug = "line-tables-only"
TOML
echo 'fn main() { let _ = zenoh::Config::default(); }' > "$dir/src/main.rs"
cd "$dir"
cargo generate-lockfile -q
echo "packages: $(grep -c '^name = ' Cargo.lock)"
time cargo build --release -q
