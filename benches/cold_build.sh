#!/usr/bin/env bash
# What some dependencies add to a cold release build: builds a throwaway crate that
# depends on them alone, in a fresh target folder, and prints the packages it pulls in
# and the time taken. Leaves nothing behind. The three callers name what they measure:
# zenoh-cold-build.sh, mcap-cold-build.sh, ratatui-cold-build.sh.
#
#   benches/cold_build.sh NAME MAIN_RS 'DEPENDENCY LINE' ['DEPENDENCY LINE' ...]
#
# NAME the throwaway crate's name, MAIN_RS its src/main.rs (what it uses of them), each
# DEPENDENCY LINE one line of its [dependencies] as Cargo.toml would have it.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 NAME MAIN_RS 'DEPENDENCY LINE' ..." >&2; exit 2; }
name=$1
main=$2
shift 2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
{
    printf '[package]\nname = "%s"\nversion = "0.1.0"\nedition = "2024"\n[dependencies]\n' "$name"
    printf '%s\n' "$@"
    printf '[profile.release]\ndebug = "line-tables-only"\n'
} > "$dir/Cargo.toml"
printf '%s\n' "$main" > "$dir/src/main.rs"
cd "$dir"
cargo generate-lockfile -q
echo "packages: $(grep -c '^name = ' Cargo.lock)"
time cargo build --release -q
