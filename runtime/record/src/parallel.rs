//! A long file formatted by several threads and written in order: chunk `i` is
//! formatted by whichever thread is free, and written once chunks `0..i` are.

use std::collections::BTreeMap;
use std::io::{self, Write};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::sync_channel;
use std::sync::{Condvar, Mutex};

/// How many chunks may be formatted ahead of the one the writer waits for, per
/// formatting thread (the memory a slow thread can make the others hold).
const AHEAD_PER_THREAD: usize = 2;

/// The most formatting threads (beside the writing one).
const MAX_FORMATTERS: usize = 4;

/// Writes `chunks` chunks to `out`, chunk `i` being `format(i)`: on one thread
/// when there are few, else on up to as many threads as the machine has cores
/// (at most [`MAX_FORMATTERS`]) while this thread writes.
pub fn write_chunks<F>(chunks: usize, out: &mut impl Write, format: F) -> io::Result<()>
where
    F: Fn(usize) -> Vec<u8> + Sync,
{
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let formatters = cores.min(MAX_FORMATTERS).min(chunks / 2);
    if formatters <= 1 {
        for i in 0..chunks {
            out.write_all(&format(i))?;
        }
        return Ok(());
    }
    let next = AtomicUsize::new(0);
    // How many chunks are written; a thread waits before formatting one too far ahead.
    let written = (Mutex::new(0usize), Condvar::new());
    let ahead = AHEAD_PER_THREAD * formatters;
    std::thread::scope(|scope| {
        let (tx, rx) = sync_channel::<(usize, Vec<u8>)>(ahead);
        for _ in 0..formatters {
            let (tx, next, written, format) = (tx.clone(), &next, &written, &format);
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= chunks {
                        return;
                    }
                    {
                        let (count, wake) = written;
                        let mut done = count.lock().unwrap_or_else(|p| p.into_inner());
                        while *done != usize::MAX && i >= *done + ahead {
                            done = wake.wait(done).unwrap_or_else(|p| p.into_inner());
                        }
                        if *done == usize::MAX {
                            return;
                        }
                    }
                    if tx.send((i, format(i))).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let result = write_in_order(rx.iter(), out, &written);
        // On an error, tell waiting threads to stop (the receiver is dropped on
        // return, so that a thread sending stops too).
        if result.is_err() {
            *written.0.lock().unwrap_or_else(|p| p.into_inner()) = usize::MAX;
            written.1.notify_all();
        }
        result
    })
}

/// Writes the chunks that arrive (in any order) in the order of their index.
fn write_in_order(
    arriving: impl Iterator<Item = (usize, Vec<u8>)>,
    out: &mut impl Write,
    written: &(Mutex<usize>, Condvar),
) -> io::Result<()> {
    let mut waiting = BTreeMap::new();
    let mut want = 0;
    for (i, text) in arriving {
        waiting.insert(i, text);
        while let Some(text) = waiting.remove(&want) {
            out.write_all(&text)?;
            want += 1;
            *written.0.lock().unwrap_or_else(|p| p.into_inner()) = want;
            written.1.notify_all();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chunk(i: usize) -> Vec<u8> {
        // Uneven work, so that chunks finish out of order.
        let n = (i * 7919) % 13;
        (0..=n)
            .flat_map(|k| format!("{i}:{k};").into_bytes())
            .collect()
    }

    #[test]
    fn the_chunks_are_written_in_order_whichever_thread_formats_them() {
        for chunks in [0, 1, 2, 3, 5, 64, 1000] {
            let mut out = Vec::new();
            write_chunks(chunks, &mut out, chunk).unwrap();
            let want: Vec<u8> = (0..chunks).flat_map(chunk).collect();
            assert_eq!(out, want, "{chunks} chunks");
        }
    }

    /// A writer that fails after `left` bytes.
    struct Failing {
        left: usize,
    }

    impl Write for Failing {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.left < buf.len() {
                return Err(io::Error::other("disk full"));
            }
            self.left -= buf.len();
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_write_that_fails_stops_every_thread_and_is_the_error() {
        let mut out = Failing { left: 500 };
        let e = write_chunks(10_000, &mut out, chunk).unwrap_err();
        assert_eq!(e.to_string(), "disk full");
    }
}
