//! Reading another agent's journal, which may not exist yet and may grow meanwhile.

use super::slots::{read_records, records, slots_in};
use super::{StateSample, TransportError, io_error, record};
use std::fs::File;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

/// Reads another agent's journal, which may not exist yet and may grow meanwhile.
#[derive(Debug)]
pub struct JournalReader<M: StateSample> {
    path: PathBuf,
    file: Option<File>,
    /// Records seen so far (a journal only grows: the search starts there).
    known: u64,
    _states: PhantomData<M>,
}

impl<M: StateSample> JournalReader<M> {
    pub fn new(path: &Path) -> Self {
        JournalReader {
            path: path.to_path_buf(),
            file: None,
            known: 0,
            _states: PhantomData,
        }
    }

    /// The file, opened on first use (the journal may not exist yet).
    fn file<'a>(file: &'a mut Option<File>, path: &Path) -> Option<&'a File> {
        if file.is_none() {
            *file = File::open(path).ok();
        }
        file.as_ref()
    }

    /// Records in the journal now (its written slots from slot 0); those known so far
    /// if it cannot be read (none if it does not exist yet).
    pub fn records(&mut self) -> u64 {
        self.try_records().unwrap_or(self.known)
    }

    fn try_records(&mut self) -> Result<u64, TransportError> {
        let Some(file) = Self::file(&mut self.file, &self.path) else {
            return Ok(0);
        };
        let slots = slots_in::<M>(file, &self.path)?;
        self.known = records(file, record::<M>(), self.known, slots)
            .map_err(|e| io_error(&self.path, "read", e))?;
        Ok(self.known)
    }

    /// Up to `max` states from step `from` (fewer if the journal is shorter).
    pub fn read(&mut self, from: u64, max: usize) -> Result<Vec<M>, TransportError> {
        let available = self.try_records()?.saturating_sub(from).min(max as u64);
        match Self::file(&mut self.file, &self.path) {
            Some(f) if available > 0 => read_records(f, &self.path, from, available as usize),
            _ => Ok(Vec::new()),
        }
    }
}
