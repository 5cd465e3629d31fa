#!/usr/bin/env bash
# What the MCAP records (foxglove 0.30 and mcap 0.26, as this workspace takes them:
# default features off) add to a cold release build (benches/cold_build.sh: a
# throwaway crate that depends on them alone).
exec "$(dirname "$0")/cold_build.sh" mcap-cold-build '
use foxglove::Encode;
fn main() {
    let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new())).expect("writer");
    let schema = foxglove::messages::PoseInFrame::get_schema().expect("schema");
    w.add_schema(&schema.name, &schema.encoding, &schema.data).expect("schema");
    w.finish().expect("finish");
}' \
    'foxglove = { version = "0.30", default-features = false }' \
    'mcap = { version = "0.26", default-features = false }'
