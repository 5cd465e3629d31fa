//! `--law L1,L2,...`: the laws a study compares (`smooth:TAU` carries the smooth law's
//! tau), each set in the scenario's `[law]` with the other laws' keys dropped.

use super::vary;
use crate::exit::BadInput;
use toml::{Table, Value};

/// One law of a study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawChoice {
    /// The scenario's own `[law]`, as written.
    AsWritten,
    Switching,
    OpenLoop,
    Geodesic,
    Smooth {
        tau: f64,
    },
}

/// The laws of one `--law` flag, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Laws(pub Vec<LawChoice>);

impl LawChoice {
    /// Parses `switching,smooth:0.4,geodesic`.
    pub fn parse_list(text: &str) -> Result<Laws, BadInput> {
        text.split(',')
            .map(|l| LawChoice::parse(l.trim()))
            .collect::<Result<_, _>>()
            .map(Laws)
    }

    fn parse(text: &str) -> Result<LawChoice, BadInput> {
        let bad = |why: String| BadInput(format!("--law {text:?}: {why}"));
        match text.split_once(':') {
            Some(("smooth", tau)) => match tau.parse::<f64>() {
                Ok(tau) if tau.is_finite() && tau > 0.0 => Ok(LawChoice::Smooth { tau }),
                _ => Err(bad(format!("tau {tau:?} is not a positive number"))),
            },
            Some((law, _)) => Err(bad(format!(
                "only smooth takes a value (smooth:TAU), not {law}"
            ))),
            None => match text {
                "switching" => Ok(LawChoice::Switching),
                "open-loop" => Ok(LawChoice::OpenLoop),
                "geodesic" => Ok(LawChoice::Geodesic),
                "smooth" => Err(bad(
                    "the smooth law needs its tau: smooth:TAU, e.g. smooth:0.4".into(),
                )),
                _ => Err(bad(
                    "laws are switching, open-loop, geodesic and smooth:TAU".into(),
                )),
            },
        }
    }

    /// The law's name in the study's table and CSV (`smooth:0.4`; the scenario's own law:
    /// `as-written`).
    pub fn label(&self) -> String {
        match self {
            LawChoice::AsWritten => "as-written".into(),
            LawChoice::Switching => "switching".into(),
            LawChoice::OpenLoop => "open-loop".into(),
            LawChoice::Geodesic => "geodesic".into(),
            LawChoice::Smooth { tau } => format!("smooth:{tau}"),
        }
    }

    /// Sets this law in `doc`'s `[law]` (`tau` only for the smooth law).
    pub fn apply(&self, doc: &mut Table) -> Result<(), String> {
        let kind = match self {
            LawChoice::AsWritten => return Ok(()),
            LawChoice::Switching => "switching",
            LawChoice::OpenLoop => "open-loop",
            LawChoice::Geodesic => "geodesic",
            LawChoice::Smooth { .. } => "smooth",
        };
        vary::set(doc, "law.kind", Value::String(kind.into()))?;
        match self {
            LawChoice::Smooth { tau } => vary::set(doc, "law.tau", Value::Float(*tau)),
            _ => {
                vary::remove(doc, &["law", "tau"]);
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_parse_and_smooth_takes_its_tau() {
        assert_eq!(
            LawChoice::parse_list("switching, smooth:0.4,geodesic,open-loop")
                .expect("laws")
                .0,
            vec![
                LawChoice::Switching,
                LawChoice::Smooth { tau: 0.4 },
                LawChoice::Geodesic,
                LawChoice::OpenLoop
            ]
        );
        for bad in ["smooth", "smooth:-1", "smooth:x", "switching:2", "pid"] {
            assert!(LawChoice::parse_list(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn another_law_drops_the_smooth_laws_tau() {
        let mut doc: Table = "[law]\nkind = \"smooth\"\ntau = 0.5\n"
            .parse()
            .expect("toml");
        LawChoice::Switching.apply(&mut doc).expect("apply");
        assert_eq!(doc["law"]["kind"].as_str(), Some("switching"));
        assert!(doc["law"].get("tau").is_none());
        LawChoice::Smooth { tau: 0.25 }
            .apply(&mut doc)
            .expect("apply");
        assert_eq!(doc["law"]["tau"].as_float(), Some(0.25));
    }
}
