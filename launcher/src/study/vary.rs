//! `--vary KEY=V1,V2,...`: a scenario key and the values a study gives it, set in the
//! scenario's TOML before it is validated (so that a value is checked like any other).

use crate::exit::BadInput;
use toml::{Table, Value};

/// One `--vary`: the key's path and its values, as written and as TOML.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// As written: `plant.pose_noise.x`, `vehicles.v1.plant.lag`, `dt`.
    pub key: String,
    /// Each value as written (the study's CSV column) and as set.
    pub values: Vec<(String, Value)>,
}

impl Vary {
    /// Parses `KEY=V1,V2,...`; a value that is not a TOML value (`zoh`) is a string.
    pub fn parse(text: &str) -> Result<Vary, BadInput> {
        let usage = |why: &str| {
            BadInput(format!(
                "--vary {text:?}: {why}; write KEY=V1,V2,... (e.g. plant.pose_noise.x=0,0.01,0.02)"
            ))
        };
        let (key, values) = text.split_once('=').ok_or_else(|| usage("no `=`"))?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(usage("the key is empty or has an empty part"));
        }
        let values: Vec<(String, Value)> = values
            .split(',')
            .map(str::trim)
            .map(|v| (v.to_string(), value_of(v)))
            .collect();
        if values.iter().any(|(v, _)| v.is_empty()) {
            return Err(usage("a value is empty"));
        }
        Ok(Vary {
            key: key.to_string(),
            values,
        })
    }

    /// Each value as a number, if every value is one (the study's x axis).
    pub fn numbers(&self) -> Option<Vec<f64>> {
        self.values
            .iter()
            .map(|(_, v)| match v {
                Value::Float(x) => Some(*x),
                Value::Integer(n) => Some(*n as f64),
                _ => None,
            })
            .collect()
    }
}

fn value_of(text: &str) -> Value {
    format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(text.to_string()))
}

/// Sets `key` (a dotted path; `vehicles.ID.…` is the vehicle with that id) to `value`
/// in `doc`, making the tables on the way that are missing.
pub fn set(doc: &mut Table, key: &str, value: Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (table, rest) = match parts.as_slice() {
        ["vehicles", id, rest @ ..] if !rest.is_empty() => (vehicle(doc, id)?, rest),
        ["vehicles", ..] => return Err("name a vehicle and its key: vehicles.ID.KEY".into()),
        _ => (doc, parts.as_slice()),
    };
    let (last, path) = rest.split_last().ok_or("an empty key")?;
    let mut at = table;
    for part in path {
        let next = at
            .entry(part.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        at = match next {
            Value::Table(t) => t,
            _ => return Err(format!("`{part}` is not a table")),
        };
    }
    at.insert(last.to_string(), value);
    Ok(())
}

/// Removes `key` (a path of tables) from `doc` if it is there.
pub fn remove(doc: &mut Table, key: &[&str]) {
    let Some((last, path)) = key.split_last() else {
        return;
    };
    let mut at = doc;
    for part in path {
        match at.get_mut(*part) {
            Some(Value::Table(t)) => at = t,
            _ => return,
        }
    }
    at.remove(*last);
}

fn vehicle<'a>(doc: &'a mut Table, id: &str) -> Result<&'a mut Table, String> {
    let Some(Value::Array(vehicles)) = doc.get_mut("vehicles") else {
        return Err("the scenario has no [[vehicles]]".into());
    };
    vehicles
        .iter_mut()
        .filter_map(|v| match v {
            Value::Table(t) => Some(t),
            _ => None,
        })
        .find(|t| t.get("id").and_then(Value::as_str) == Some(id))
        .ok_or_else(|| format!("no vehicle has id {id:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> Table {
        "dt = 0.01\n[law]\nkind = \"switching\"\n[[vehicles]]\nid = \"v1\"\n[[vehicles]]\nid = \"v2\"\n"
            .parse()
            .expect("toml")
    }

    #[test]
    fn values_are_toml_and_a_bare_word_is_a_string() {
        let v = Vary::parse("plant.lag=0,0.1,2").expect("vary");
        assert_eq!(v.key, "plant.lag");
        assert_eq!(v.numbers(), Some(vec![0.0, 0.1, 2.0]));
        let v = Vary::parse("law.discretization=zoh,exact").expect("vary");
        assert_eq!(v.values[0].1, Value::String("zoh".into()));
        assert_eq!(v.numbers(), None);
        for bad in ["plant.lag", "=1", "plant..lag=1", "plant.lag=1,,2"] {
            assert!(Vary::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn keys_make_their_tables_and_find_vehicles_by_id() {
        let mut d = doc();
        set(&mut d, "plant.pose_noise.x", Value::Float(0.5)).expect("set");
        set(&mut d, "vehicles.v2.plant.delay_steps", Value::Integer(3)).expect("set");
        set(&mut d, "dt", Value::Float(0.02)).expect("set");
        let text = toml::to_string(&d).expect("toml");
        let back: Table = text.parse().expect("toml");
        assert_eq!(back["plant"]["pose_noise"]["x"].as_float(), Some(0.5));
        assert_eq!(
            back["vehicles"][1]["plant"]["delay_steps"].as_integer(),
            Some(3)
        );
        assert!(back["vehicles"][0].get("plant").is_none());
        assert_eq!(back["dt"].as_float(), Some(0.02));
        assert!(set(&mut d, "vehicles.v9.plant.lag", Value::Float(1.0)).is_err());
        assert!(set(&mut d, "dt.x", Value::Float(1.0)).is_err());
        remove(&mut d, &["plant", "pose_noise"]);
        assert!(d["plant"].get("pose_noise").is_none());
    }
}
