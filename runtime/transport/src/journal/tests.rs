use super::*;
use crate::{StateMsg, TransportError};
use formation_lie::{Se2, Twist};
use std::os::unix::fs::FileExt;

fn state(step: u64) -> StateMsg {
    StateMsg::new(
        step,
        step as f64 * 0.01,
        Se2::new(step as f64, -(step as f64), 0.1 * step as f64),
        Twist {
            vx: 1.0,
            vy: 0.5,
            omega: step as f64,
        },
    )
}

fn states(from: u64, to: u64) -> Vec<StateMsg> {
    (from..to).map(state).collect()
}

fn same(a: &[StateMsg], b: &[StateMsg]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.bit_eq(y))
}

const SIZE: u64 = std::mem::size_of::<StateMsg>() as u64;

/// A folder of its own and the path of a journal in it (the folder lives as long as
/// the first value).
fn journal() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = journal_path(dir.path(), "v1");
    (dir, path)
}

/// Words as the bytes a journal holds them in.
fn bytes(words: &[u64]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_ne_bytes()).collect()
}

fn file_len(path: &Path) -> u64 {
    std::fs::metadata(path).unwrap().len()
}

#[test]
fn appended_states_read_back_while_open_and_after_close() {
    let (_dir, path) = journal();
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    assert!(w.is_mapped());
    w.append(&states(0, 3)).unwrap();
    w.append(&states(3, 10)).unwrap();
    assert_eq!(w.len(), 10);
    assert!(w.last().unwrap().unwrap().bit_eq(&state(9)));
    assert!(same(&w.all().unwrap(), &states(0, 10)));
    // While it is open the file holds room beyond the records; a reader sees the
    // records only.
    assert!(file_len(&path) > 10 * SIZE);
    let mut r = JournalReader::<StateMsg>::new(&path);
    assert_eq!(r.records(), 10);
    assert!(same(&r.read(4, 3).unwrap(), &states(4, 7)));
    assert!(same(&r.read(8, 100).unwrap(), &states(8, 10)));
    assert!(r.read(10, 5).unwrap().is_empty());
    drop(w);
    // Closed by its writer, the journal is exactly its records.
    assert_eq!(file_len(&path), 10 * SIZE);
    let w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    assert_eq!(w.len(), 10);
    assert!(same(&w.all().unwrap(), &states(0, 10)));
}

#[test]
fn a_killed_writers_room_and_torn_record_are_not_records() {
    let (_dir, path) = journal();
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    w.append(&states(0, 5)).unwrap();
    // Killed: no trim; and killed in the middle of slot 5, its first word not yet
    // stored (everything else of the state is there).
    std::mem::forget(w);
    let file = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    let torn = state(5);
    file.write_all_at(&bytes(&torn.words()[1..]), 5 * SIZE + 8)
        .unwrap();
    assert!(file_len(&path) > 6 * SIZE);
    assert_eq!(JournalReader::<StateMsg>::new(&path).records(), 5);
    // The restarted writer goes on after the 5 records, over the torn one.
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    assert_eq!(w.len(), 5);
    assert!(w.last().unwrap().unwrap().bit_eq(&state(4)));
    w.append(&states(5, 8)).unwrap();
    drop(w);
    let mut r = JournalReader::<StateMsg>::new(&path);
    assert_eq!(r.records(), 8);
    assert!(same(&r.read(0, 8).unwrap(), &states(0, 8)));
}

#[test]
fn a_journal_of_plain_whole_records_reads_as_before() {
    // A file of records and nothing else (what a closed journal is): its length
    // over the record size, as a torn tail is not a record.
    let (_dir, path) = journal();
    let words: Vec<u64> = states(0, 4).iter().flat_map(|m| m.words()).collect();
    let mut plain = bytes(&words);
    plain.extend_from_slice(&[7u8; 20]);
    std::fs::write(&path, &plain).unwrap();
    assert_eq!(JournalReader::<StateMsg>::new(&path).records(), 4);
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    assert_eq!(w.len(), 4);
    w.append(&states(4, 6)).unwrap();
    assert!(same(&w.all().unwrap(), &states(0, 6)));
}

#[test]
fn the_room_grows_past_its_first_mapping() {
    let (_dir, path) = journal();
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    let total = 3 * 4096 + 17;
    let all = states(0, total);
    for chunk in all.chunks(1000) {
        w.append(chunk).unwrap();
    }
    assert_eq!(w.len(), total);
    assert!(same(&w.all().unwrap(), &all));
    let mut r = JournalReader::<StateMsg>::new(&path);
    assert_eq!(r.records(), total);
    assert!(same(&r.read(total - 3, 10).unwrap(), &all[all.len() - 3..]));
}

#[test]
fn reserved_room_is_not_a_record() {
    let (_dir, path) = journal();
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    w.append(&states(0, 2)).unwrap();
    w.reserve(10_000).unwrap();
    assert_eq!(w.len(), 2);
    assert_eq!(JournalReader::<StateMsg>::new(&path).records(), 2);
    w.append(&states(2, 9000)).unwrap();
    assert!(same(&w.all().unwrap(), &states(0, 9000)));
}

#[test]
fn appends_that_break_the_journal_are_refused_and_change_nothing() {
    let (_dir, path) = journal();
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    w.append(&states(0, 3)).unwrap();
    let gap = w.append(&states(4, 5)).unwrap_err();
    assert!(
        matches!(
            gap,
            TransportError::JournalGap {
                step: 4,
                records: 3,
                ..
            }
        ),
        "{gap}"
    );
    let mut unmarked = states(3, 6);
    unmarked[1].layout = 0;
    let e = w.append(&unmarked).unwrap_err();
    assert!(
        matches!(e, TransportError::JournalUnmarked { step: 4, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("step 4"), "{e}");
    assert_eq!(w.len(), 3);
    assert_eq!(JournalReader::<StateMsg>::new(&path).records(), 3);
    // A spoiled layout word is still a record (receivers reject it on reading).
    let mut spoiled = states(3, 4);
    spoiled[0].layout ^= 0xdead;
    w.append(&spoiled).unwrap();
    assert_eq!(JournalReader::<StateMsg>::new(&path).records(), 4);
}

#[test]
fn a_journal_path_that_is_a_link_or_not_a_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("elsewhere");
    std::fs::write(&target, b"").unwrap();
    let link = journal_path(dir.path(), "v1");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let e = JournalWriter::<StateMsg>::open(&link, Appends::Mapped).unwrap_err();
    assert!(e.to_string().contains("v1.states"), "{e}");
    let folder = journal_path(dir.path(), "v2");
    std::fs::create_dir(&folder).unwrap();
    assert!(JournalWriter::<StateMsg>::open(&folder, Appends::Mapped).is_err());
}

#[test]
fn a_journal_the_file_system_cannot_map_is_written_in_the_same_format() {
    let (_dir, path) = journal();
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Written).unwrap();
    assert!(!w.is_mapped());
    w.append(&states(0, 5)).unwrap();
    w.reserve(100).unwrap();
    w.append(&states(5, 9)).unwrap();
    assert!(w.append(&states(10, 11)).is_err());
    assert!(same(&w.all().unwrap(), &states(0, 9)));
    assert!(w.last().unwrap().unwrap().bit_eq(&state(8)));
    // Exactly its records, no room.
    assert_eq!(file_len(&path), 9 * SIZE);
    let mut r = JournalReader::<StateMsg>::new(&path);
    assert_eq!(r.records(), 9);
    assert!(same(&r.read(2, 3).unwrap(), &states(2, 5)));
    drop(w);
    // Killed in the middle of a write: a partial record at the end is not one.
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    std::io::Write::write_all(&mut &file, &bytes(&state(9).words()[..6])).unwrap();
    assert_eq!(JournalReader::<StateMsg>::new(&path).records(), 9);
    // A mapped writer goes on from it.
    let mut w = JournalWriter::<StateMsg>::open(&path, Appends::Mapped).unwrap();
    assert!(w.is_mapped());
    assert_eq!(w.len(), 9);
    w.append(&states(9, 12)).unwrap();
    assert!(same(&w.all().unwrap(), &states(0, 12)));
}
