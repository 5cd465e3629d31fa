//! A record never holds `null` for a number: serde_json writes NaN and the infinities
//! as `null`, which a reader takes for "no number" (issue 18: `"terminal_error":
//! null`). [`check_finite`] walks a value as serde would write it, keeping nothing,
//! and names the place of the first number that is not finite; the writers of
//! `report.json` refuse such a value (a runtime failure, exit code 3). A valid scenario
//! cannot produce one (its numbers are bounded: `formation_core::scenario`'s
//! magnitudes); this is the last line.

use formation_core::failure::{Failure, FailureKind};
use serde::Serialize;
use serde::ser::{self, Impossible};
use std::fmt::Display;

/// A value that cannot be written as JSON with every number in it.
#[derive(Debug, thiserror::Error)]
pub enum NotFinite {
    #[error("{place} = {value} is not a finite number (JSON would hold null for it)")]
    Number { place: String, value: f64 },
    /// A value serde cannot write at all.
    #[error("{0}")]
    Unwritable(String),
}

impl ser::Error for NotFinite {
    fn custom<T: Display>(msg: T) -> Self {
        NotFinite::Unwritable(msg.to_string())
    }
}

/// A record that is not finite is the run's failure, not the user's input.
impl Failure for NotFinite {
    fn kind(&self) -> FailureKind {
        FailureKind::Runtime
    }
}
formation_core::register_failure!(NotFinite);

/// Whether every number of `value` is finite; `root` names the value in the error
/// (`report.vehicles[1].terminal_error`).
pub fn check_finite(value: &impl Serialize, root: &str) -> Result<(), NotFinite> {
    let mut probe = Probe {
        place: vec![root.to_string()],
    };
    value.serialize(&mut probe)
}

/// The place being walked: the root, then `.field`, `[index]` or `[key]` per level.
struct Probe {
    place: Vec<String>,
}

impl Probe {
    fn number(&self, value: f64) -> Result<(), NotFinite> {
        if value.is_finite() {
            return Ok(());
        }
        Err(NotFinite::Number {
            place: self.place.concat(),
            value,
        })
    }

    fn under<T: Serialize + ?Sized>(&mut self, step: String, value: &T) -> Result<(), NotFinite> {
        self.place.push(step);
        let checked = value.serialize(&mut *self);
        self.place.pop();
        checked
    }
}

/// A compound value being walked, counting its elements.
struct Compound<'a> {
    probe: &'a mut Probe,
    index: usize,
    key: String,
}

impl<'a> ser::Serializer for &'a mut Probe {
    type Ok = ();
    type Error = NotFinite;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    fn serialize_f64(self, v: f64) -> Result<(), NotFinite> {
        self.number(v)
    }
    fn serialize_f32(self, v: f32) -> Result<(), NotFinite> {
        self.number(f64::from(v))
    }
    fn serialize_bool(self, _: bool) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_char(self, _: char) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), NotFinite> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), NotFinite> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), NotFinite> {
        self.under(format!(".{variant}"), value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, NotFinite> {
        Ok(self.compound())
    }
}

impl Probe {
    fn compound(&mut self) -> Compound<'_> {
        Compound {
            probe: self,
            index: 0,
            key: String::new(),
        }
    }
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotFinite> {
        let step = format!("[{}]", self.index);
        self.index += 1;
        self.probe.under(step, value)
    }

    fn field<T: Serialize + ?Sized>(&mut self, name: &str, value: &T) -> Result<(), NotFinite> {
        self.probe.under(format!(".{name}"), value)
    }
}

macro_rules! elements {
    ($($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = NotFinite;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotFinite> {
                self.element(value)
            }
            fn end(self) -> Result<(), NotFinite> {
                Ok(())
            }
        }
    )*};
}

elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

macro_rules! fields {
    ($($trait:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = NotFinite;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                name: &'static str,
                value: &T,
            ) -> Result<(), NotFinite> {
                self.field(name, value)
            }
            fn end(self) -> Result<(), NotFinite> {
                Ok(())
            }
        }
    )*};
}

fields!(SerializeStruct, SerializeStructVariant);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = NotFinite;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), NotFinite> {
        self.key = key.serialize(KeyName)?;
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotFinite> {
        let step = format!("[{}]", self.key);
        self.probe.under(step, value)
    }
    fn end(self) -> Result<(), NotFinite> {
        Ok(())
    }
}

/// A map key as text (JSON's keys are strings; others are named by their number).
struct KeyName;

impl ser::Serializer for KeyName {
    type Ok = String;
    type Error = NotFinite;
    type SerializeSeq = Impossible<String, NotFinite>;
    type SerializeTuple = Impossible<String, NotFinite>;
    type SerializeTupleStruct = Impossible<String, NotFinite>;
    type SerializeTupleVariant = Impossible<String, NotFinite>;
    type SerializeMap = Impossible<String, NotFinite>;
    type SerializeStruct = Impossible<String, NotFinite>;
    type SerializeStructVariant = Impossible<String, NotFinite>;

    fn serialize_str(self, v: &str) -> Result<String, NotFinite> {
        Ok(format!("{v:?}"))
    }
    fn serialize_char(self, v: char) -> Result<String, NotFinite> {
        Ok(format!("{:?}", v.to_string()))
    }
    fn serialize_bool(self, v: bool) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_i8(self, v: i8) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_i16(self, v: i16) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_i32(self, v: i32) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_i64(self, v: i64) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_u8(self, v: u8) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_u16(self, v: u16) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_u32(self, v: u32) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_u64(self, v: u64) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_f32(self, v: f32) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_f64(self, v: f64) -> Result<String, NotFinite> {
        Ok(v.to_string())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<String, NotFinite> {
        Ok("bytes".into())
    }
    fn serialize_none(self) -> Result<String, NotFinite> {
        Ok("none".into())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<String, NotFinite> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<String, NotFinite> {
        Ok("unit".into())
    }
    fn serialize_unit_struct(self, name: &'static str) -> Result<String, NotFinite> {
        Ok(name.into())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<String, NotFinite> {
        Ok(format!("{variant:?}"))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<String, NotFinite> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<String, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, NotFinite> {
        Err(ser::Error::custom("a map key that is not a string"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    struct Inner {
        a: f64,
        b: Option<f32>,
    }

    #[derive(Serialize)]
    struct Outer {
        name: String,
        inner: Vec<Inner>,
        map: BTreeMap<String, f64>,
        pair: (u32, f64),
    }

    fn outer() -> Outer {
        Outer {
            name: "x".into(),
            inner: vec![
                Inner { a: 1.0, b: None },
                Inner {
                    a: -2.5,
                    b: Some(3.0),
                },
            ],
            map: BTreeMap::from([("k".to_string(), 4.0)]),
            pair: (1, 0.5),
        }
    }

    #[test]
    fn finite_values_pass_and_none_is_not_a_number() {
        check_finite(&outer(), "outer").expect("finite");
        check_finite(&serde_json::json!({"a": null, "b": [1, 2.5]}), "v").expect("finite");
    }

    #[test]
    fn the_first_number_that_is_not_finite_is_named_by_its_place() {
        let mut o = outer();
        o.inner[1].b = Some(f32::INFINITY);
        let e = check_finite(&o, "outer").expect_err("infinite");
        assert_eq!(
            e.to_string(),
            "outer.inner[1].b = inf is not a finite number (JSON would hold null for it)"
        );
        let mut o = outer();
        o.map.insert("k".into(), f64::NAN);
        let e = check_finite(&o, "outer").expect_err("NaN");
        assert!(e.to_string().starts_with("outer.map[\"k\"] = NaN"), "{e}");
        let mut o = outer();
        o.pair.1 = f64::NEG_INFINITY;
        let e = check_finite(&o, "outer").expect_err("-inf");
        assert!(e.to_string().starts_with("outer.pair[1] = -inf"), "{e}");
        assert_eq!(e.kind(), FailureKind::Runtime);
    }
}
