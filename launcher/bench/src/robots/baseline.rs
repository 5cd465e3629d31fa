//! `zenoh-raw`: the messages of the robots' commands (a Twist's CDR and rmw_zenoh's
//! 33-byte attachment) on `n` keys at `rate`, from one plain Zenoh session to another
//! of this process over loopback TCP: each one's receipt (CLOCK_REALTIME) minus the
//! timestamp in its attachment, as the robots measure the formation's.

use formation_agents::ros2::Ros2Net;
use formation_agents::ros2::node::realtime_ns;
use formation_runtime::ros2::{Attachment, Message, Twist};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::Wait as _;

pub fn zenoh_raw(n: usize, rate: f64, seconds: f64) -> anyhow::Result<Vec<i64>> {
    let port = formation_launcher::hosts::ports::free_loopback_ports(1)?[0];
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let listening = Ros2Net {
        connect: Vec::new(),
        listen: vec![endpoint.clone()],
        zenoh_config: None,
    }
    .open()?;
    let connecting = Ros2Net {
        connect: vec![endpoint],
        listen: Vec::new(),
        zenoh_config: None,
    }
    .open()?;
    let latencies: Arc<Mutex<Vec<i64>>> = Arc::default();
    let mut subscribers = Vec::new();
    let mut publishers = Vec::new();
    for k in 0..n {
        let key = format!("bench/robots/{k}");
        let l = latencies.clone();
        subscribers.push(
            listening
                .declare_subscriber(key.clone())
                .callback(move |sample| {
                    let now = realtime_ns();
                    if let Some(a) = sample
                        .attachment()
                        .and_then(|a| Attachment::decode(&a.to_bytes()).ok())
                    {
                        l.lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .push(now - a.source_timestamp);
                    }
                })
                .wait()
                .map_err(|e| anyhow::anyhow!("subscribing: {e}"))?,
        );
        publishers.push(
            connecting
                .declare_publisher(key)
                .congestion_control(zenoh::qos::CongestionControl::Drop)
                .express(true)
                .wait()
                .map_err(|e| anyhow::anyhow!("publishing: {e}"))?,
        );
    }
    // The routes settle before anything is measured.
    std::thread::sleep(Duration::from_millis(500));
    let payload = Twist::default().to_cdr();
    let period = Duration::from_secs_f64(1.0 / rate);
    let steps = (seconds * rate) as u64;
    let start = std::time::Instant::now();
    for i in 0..steps {
        let due = start + period * i as u32;
        if let Some(wait) = due.checked_duration_since(std::time::Instant::now()) {
            std::thread::sleep(wait);
        }
        for (k, p) in publishers.iter().enumerate() {
            let a = Attachment {
                sequence_number: i as i64 + 1,
                source_timestamp: realtime_ns(),
                source_gid: [k as u8; 16],
            };
            p.put(payload.clone())
                .attachment(a.encode())
                .wait()
                .map_err(|e| anyhow::anyhow!("put: {e}"))?;
        }
    }
    std::thread::sleep(Duration::from_millis(200));
    drop(subscribers);
    drop(publishers);
    let _ = connecting.close().wait();
    let _ = listening.close().wait();
    let out = latencies.lock().unwrap_or_else(|e| e.into_inner()).clone();
    Ok(out)
}
