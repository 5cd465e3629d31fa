//! Reading a scenario file: text to raw TOML (syntax and type errors) to a validated scenario.

use super::error::{Diagnostic, Diagnostics, ScenarioError};
use super::location::Position;
use super::model::{AnyScenario, Scenario};
use super::raw::RawScenario;
use super::validate::validate;
use crate::bounded_read::{bounds, read_bytes};
use formation_lie::GroupKind;
use formation_lie::Se2;
use std::ops::Range;
use std::path::Path;

/// Reads and validates the SE(2) scenario file at `path` (see [`parse`]).
///
/// An unreadable file, one that is not a regular file, one larger than
/// [`MAX_SCENARIO_BYTES`](super::MAX_SCENARIO_BYTES), or one that is not UTF-8 is an
/// error naming `path`.
pub fn load(path: &Path) -> Result<Scenario<Se2>, ScenarioError> {
    let text = read_text(path)?;
    parse(&text, path)
}

/// Reads and validates the scenario file at `path` on the group it names (see
/// [`parse_any`]).
pub fn load_any(path: &Path) -> Result<AnyScenario, ScenarioError> {
    let text = read_text(path)?;
    parse_any(&text, path)
}

/// The text of the scenario file at `path`, read as [`load`] reads it (bounded,
/// regular files only, UTF-8), for a caller that keeps the exact text it validated.
pub fn read_text(path: &Path) -> Result<String, ScenarioError> {
    let bytes = read_bytes(path, &bounds::SCENARIO)?;
    match String::from_utf8(bytes) {
        Ok(text) => Ok(text),
        Err(e) => {
            let bytes = e.as_bytes();
            let e = e.utf8_error();
            let valid = bytes.get(..e.valid_up_to()).unwrap_or_default();
            // The valid prefix is UTF-8 by construction; without it, no position.
            let position = std::str::from_utf8(valid)
                .ok()
                .map(|prefix| Position::of_offset(prefix, prefix.len()));
            Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                diagnostics: vec![Diagnostic::new(
                    position,
                    format!("the file is not valid UTF-8 (at byte {})", e.valid_up_to()),
                )],
            })
        }
    }
}

/// Parses and validates SE(2) scenario text; `source` names the file in messages and
/// in [`Scenario::source`].
///
/// A valid `group = "SE3"` file is an error at its `group` key, for the commands
/// that take SE(2) scenarios only (the benchmarks); use [`parse_any`] for
/// either group, as `check`, `simulate`, `launch`, `export`, `replay` and `top` do.
pub fn parse(text: &str, source: &Path) -> Result<Scenario<Se2>, ScenarioError> {
    let raw = parse_raw(text, source)?;
    let group = raw.group.as_ref().map(|g| g.span());
    match validate_any(raw, text, source)? {
        AnyScenario::Se2(s) => Ok(s),
        AnyScenario::Se3(_) => {
            let mut d = Diagnostics::new(text);
            let message = "group = \"SE3\": this command runs SE(2) scenarios only (formation check, simulate, launch, export, replay and top take SE(3) files)";
            match group {
                Some(span) => d.at(span, message),
                None => d.general(message),
            }
            Err(d.into_error(source))
        }
    }
}

/// Parses and validates scenario text on the group its `group` key names (SE(2) when
/// it has none).
pub fn parse_any(text: &str, source: &Path) -> Result<AnyScenario, ScenarioError> {
    let raw = parse_raw(text, source)?;
    validate_any(raw, text, source)
}

fn validate_any(raw: RawScenario, text: &str, source: &Path) -> Result<AnyScenario, ScenarioError> {
    match raw.group.as_ref().map(|g| *g.get_ref()) {
        None | Some(GroupKind::Se2) => validate(raw, text, source).map(AnyScenario::Se2),
        Some(GroupKind::Se3) => validate(raw, text, source).map(AnyScenario::Se3),
    }
}

/// The file's TOML in the raw model: syntax, type and unknown-key errors.
fn parse_raw(text: &str, source: &Path) -> Result<RawScenario, ScenarioError> {
    toml::from_str::<RawScenario>(text).map_err(|e| {
        let mut d = Diagnostics::new(text);
        let span = e.span();
        let message = explain(text, span.clone(), e.message());
        match span {
            // An empty span at the start is the document itself (a missing top-level key).
            Some(span) if span != (0..0) => d.at(span, message),
            _ => d.general(message),
        }
        d.into_error(source)
    })
}

/// toml's message, in this file format's words and with the key it concerns.
fn explain(text: &str, span: Option<Range<usize>>, message: &str) -> String {
    let message = message
        .replace("missing field", "missing key")
        .replace("unknown field", "unknown key")
        .replace("expected f64", "expected a number");
    let Some(span) = span else { return message };
    let slice = text.get(span.clone()).unwrap_or_default();
    if message == "duplicate key" && !slice.is_empty() {
        return format!("duplicate key `{slice}`");
    }
    if message.starts_with("missing key") {
        if span == (0..0) {
            return format!("{message} (at the top level)");
        }
        if slice.starts_with('[') {
            return format!("{message} in {slice}");
        }
        if let Some(key) = key_before(text, span.start) {
            return format!("{message} in `{key}`");
        }
        return message;
    }
    if message.starts_with("invalid type") || message.starts_with("unknown variant") {
        if let Some(key) = key_before(text, span.start) {
            return format!("{key}: {message}");
        }
    }
    message
}

/// The key of `key = <value at offset>` when it is written on the same line.
fn key_before(text: &str, offset: usize) -> Option<&str> {
    let before = text.get(..offset)?;
    let line = before.rsplit('\n').next().unwrap_or(before);
    let lhs = line.trim_end().strip_suffix('=')?.trim_end();
    let start = lhs
        .rfind(|c: char| c.is_whitespace() || c == '{' || c == ',')
        .map_or(0, |i| i + 1);
    let key = lhs.get(start..)?;
    (!key.is_empty()).then_some(key)
}

#[cfg(test)]
mod tests {
    use super::key_before;

    #[test]
    fn finds_the_key_of_a_value() {
        assert_eq!(key_before("t0 = \"zero\"", 5), Some("t0"));
        let inline = "a = 1\npose = { x = 1, y = \"s\" }";
        assert_eq!(key_before(inline, inline.find('"').unwrap_or(0)), Some("y"));
        assert_eq!(
            key_before(inline, inline.find('{').unwrap_or(0)),
            Some("pose")
        );
        assert_eq!(key_before("[law]", 0), None);
        assert_eq!(key_before("x", 99), None);
    }
}
