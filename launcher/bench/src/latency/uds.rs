//! Ping-pong over a Unix domain stream socket: blocking reads, or non-blocking spinning.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_runtime::transport::{RunNamespace, monotonic_ns};

use super::peer::{Deadline, Peer};
use super::{Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};

const MSG: usize = 88;

/// The socket lives in the run's root path, so the run's wipe removes it.
fn socket_path(ns: &RunNamespace) -> PathBuf {
    ns.root().join("uds.sock")
}

fn configure(stream: &UnixStream, wait: Wait) -> anyhow::Result<()> {
    match wait {
        Wait::Blocking => {
            stream.set_nonblocking(false)?;
            stream.set_read_timeout(Some(ROUND_TRIP_TIMEOUT))?;
            stream.set_write_timeout(Some(ROUND_TRIP_TIMEOUT))?;
        }
        Wait::Busy => stream.set_nonblocking(true)?,
        _ => bail!("uds supports only the blocking and busy strategies"),
    }
    Ok(())
}

fn send(stream: &mut UnixStream, buf: &[u8; MSG]) -> anyhow::Result<()> {
    let mut deadline = Deadline::after(ROUND_TRIP_TIMEOUT);
    let mut done = 0;
    while done < MSG {
        match stream.write(&buf[done..]) {
            Ok(0) => bail!("peer closed the socket"),
            Ok(n) => done += n,
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => {
                deadline.check("socket space")?
            }
            Err(e) => return Err(e).context("socket write"),
        }
    }
    Ok(())
}

fn recv(stream: &mut UnixStream, buf: &mut [u8; MSG]) -> anyhow::Result<()> {
    let mut deadline = Deadline::after(ROUND_TRIP_TIMEOUT);
    let mut done = 0;
    while done < MSG {
        match stream.read(&mut buf[done..]) {
            Ok(0) => bail!("peer closed the socket"),
            Ok(n) => done += n,
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => {
                deadline.check("message")?
            }
            Err(e) => return Err(e).context("socket read"),
        }
    }
    Ok(())
}

pub fn ping(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<Vec<u64>> {
    configure_check(wait)?;
    std::fs::create_dir_all(ns.root()).context("creating the run directory")?;
    let path = socket_path(ns);
    let listener =
        UnixListener::bind(&path).with_context(|| format!("binding {}", path.display()))?;
    listener.set_nonblocking(true)?;
    let mut peer = Peer::spawn(ns, Transport::Uds, wait, plan)?;
    let start = Instant::now();
    let mut stream = loop {
        match listener.accept() {
            Ok((s, _)) => break s,
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                peer.check_alive()?;
                if start.elapsed() > Duration::from_secs(20) {
                    bail!("the peer never connected");
                }
                std::thread::sleep(Duration::from_micros(100));
            }
            Err(e) => return Err(e).context("accept"),
        }
    };
    configure(&stream, wait)?;
    let mut one_way = Vec::with_capacity(plan.samples);
    let mut buf = [0u8; MSG];
    let mut back = [0u8; MSG];
    for i in 0..plan.count() as u64 {
        buf[..8].copy_from_slice(&i.to_le_bytes());
        let t0 = monotonic_ns();
        send(&mut stream, &buf)?;
        recv(&mut stream, &mut back)?;
        let t1 = monotonic_ns();
        if back[..8] != buf[..8] {
            bail!("expected echo of {i}");
        }
        if i as usize >= plan.warmup {
            one_way.push((t1 - t0) / 2);
        }
    }
    drop(stream);
    peer.finish(Duration::from_secs(20))?;
    Ok(one_way)
}

fn configure_check(wait: Wait) -> anyhow::Result<()> {
    match wait {
        Wait::Blocking | Wait::Busy => Ok(()),
        _ => bail!("uds supports only the blocking and busy strategies"),
    }
}

pub fn pong(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<()> {
    configure_check(wait)?;
    let path = socket_path(ns);
    let mut stream =
        UnixStream::connect(&path).with_context(|| format!("connecting {}", path.display()))?;
    configure(&stream, wait)?;
    let mut buf = [0u8; MSG];
    for _ in 0..plan.count() {
        recv(&mut stream, &mut buf)?;
        send(&mut stream, &buf)?;
    }
    Ok(())
}
