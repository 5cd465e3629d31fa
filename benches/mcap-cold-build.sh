#!/usr/bin/env bash
# What the MCAP records (foxglove 0.30 and mcap 0.26, as this workspace takes them:
# default features off) add to a cold release build: builds a throwaway crate that
# depends on them alone, in a fresh target folder, and prints the packages it pulls in
# and the time taken. Leaves nothing behind.
set -euo pipefail
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
cat > "$dir/Cargo.toml" <<'TOML'
[package]
name = "mcap-cold-build"
version = "0.1.0"
edition = "2024"
[dependencies]
foxglove = { version = "0.30", default-features = false }
mcap = { version = "0.26", default-features = false }
[profile.release]
debug = "line-tables-only"
TOML
cat > "$dir/src/main.rs" <<'RS'
use foxglove::Encode;
fn main() {
    let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new())).expect("writer");
    let schema = foxglove::messages::PoseInFrame::get_schema().expect("schema");
    w.add_schema(&schema.name, &schema.encoding, &schema.data).expect("schema");
    w.finish().expect("finish");
}
RS
cd "$dir"
cargo generate-lockfile -q
echo "packages: $(grep -c '^name = ' Cargo.lock)"
time cargo build --release -q
