//! JSON values read from text with every object's keys given once.
//!
//! serde's derived structs refuse a key given twice ("duplicate field"), as
//! the top level of an input does; serde_json's [`Value`] keeps the last
//! one. A route, a JSON Lines line, a vehicle object and a link's elements
//! are read as a [`Value`] first, so they are read here instead: the same
//! `Value`, or an error naming the key and where it is.

use std::cell::RefCell;
use std::fmt::Write as _;

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer};
use serde_json::{Map, Value};

/// A key given twice: the key, and the path of the object that holds it
/// (`elements[2]`; empty for the outermost object).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Repeated {
    pub key: String,
    pub at: String,
}

/// Why text is not a strict JSON value.
#[derive(Debug)]
pub(crate) enum StrictError {
    Repeated(Repeated),
    Json(serde_json::Error),
}

/// `text` as a JSON value, refusing a key given twice in any object.
pub(crate) fn from_str(text: &str) -> Result<Value, StrictError> {
    let slot = RefCell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let value = Seed { slot: &slot }
        .deserialize(&mut de)
        .and_then(|v| de.end().map(|()| v));
    value.map_err(|e| match slot.into_inner() {
        Some(found) => StrictError::Repeated(found.into_repeated()),
        None => StrictError::Json(e),
    })
}

/// A [`Value`] read as a field of a derived type, keys given once (the
/// error is serde's "duplicate field" message, at its position).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StrictValue(pub Value);

impl<'de> Deserialize<'de> for StrictValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let slot = RefCell::new(None);
        Seed { slot: &slot }.deserialize(d).map(StrictValue)
    }
}

/// One step of the path to a repeated key, innermost first.
#[derive(Debug)]
enum Step {
    Key(String),
    Index(usize),
}

#[derive(Debug)]
struct Found {
    key: String,
    steps: Vec<Step>,
}

impl Found {
    fn into_repeated(self) -> Repeated {
        let mut at = String::new();
        for step in self.steps.iter().rev() {
            match step {
                Step::Key(k) if is_plain(k) => {
                    if !at.is_empty() {
                        at.push('.');
                    }
                    at.push_str(k);
                }
                Step::Key(k) => {
                    let _ = write!(at, "[{k:?}]");
                }
                Step::Index(i) => {
                    let _ = write!(at, "[{i}]");
                }
            }
        }
        Repeated { key: self.key, at }
    }
}

/// A key printed bare in a path: letters, digits and `_`.
fn is_plain(key: &str) -> bool {
    !key.is_empty() && key.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

/// Reads one value; `slot` takes the first repeated key, and each object or
/// array the error passes on its way out adds its step.
#[derive(Clone, Copy)]
struct Seed<'a> {
    slot: &'a RefCell<Option<Found>>,
}

impl Seed<'_> {
    fn step_out(self, step: impl FnOnce() -> Step) {
        if let Some(found) = self.slot.borrow_mut().as_mut() {
            found.steps.push(step());
        }
    }
}

impl<'de> DeserializeSeed<'de> for Seed<'_> {
    type Value = Value;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Seed<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }

    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        // as serde_json's own Value does (JSON text has no NaN or infinity)
        Ok(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }

    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }

    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        self.deserialize(d)
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
        loop {
            match seq.next_element_seed(self) {
                Ok(Some(v)) => items.push(v),
                Ok(None) => return Ok(Value::Array(items)),
                Err(e) => {
                    let index = items.len();
                    self.step_out(|| Step::Index(index));
                    return Err(e);
                }
            }
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut access: A) -> Result<Value, A::Error> {
        let mut map = Map::new();
        while let Some(key) = access.next_key::<String>()? {
            if map.contains_key(&key) {
                let message = format!("duplicate field `{key}`");
                *self.slot.borrow_mut() = Some(Found {
                    key,
                    steps: Vec::new(),
                });
                return Err(de::Error::custom(message));
            }
            match access.next_value_seed(self) {
                Ok(v) => {
                    map.insert(key, v);
                }
                Err(e) => {
                    self.step_out(|| Step::Key(key));
                    return Err(e);
                }
            }
        }
        Ok(Value::Object(map))
    }
}

/// The route's id read from its text when the text cannot be read whole
/// (a number beyond f64, nesting past the recursion limit, a key twice):
/// the top-level `"id"` if it is a string given once, skipping every other
/// value without building it (serde_json skips without recursion).
pub(crate) fn id_of(text: &str) -> Option<String> {
    #[derive(Deserialize)]
    struct IdOnly {
        #[serde(default)]
        id: Option<String>,
    }
    // a map only: a derived struct would also take an array, by position
    struct Visit;
    impl<'de> Visitor<'de> for Visit {
        type Value = Option<String>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a route object")
        }
        fn visit_map<A: MapAccess<'de>>(self, access: A) -> Result<Option<String>, A::Error> {
            IdOnly::deserialize(de::value::MapAccessDeserializer::new(access)).map(|r| r.id)
        }
    }
    let mut de = serde_json::Deserializer::from_str(text);
    de.deserialize_map(Visit)
        .ok()
        .flatten()
        .filter(|id| !id.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repeated(text: &str) -> Repeated {
        match from_str(text) {
            Err(StrictError::Repeated(r)) => r,
            other => panic!("{text}: {other:?}"),
        }
    }

    #[test]
    fn values_read_as_serde_jsons_own() {
        for text in [
            r#"{"a": [1, -2, 3.5, 1e300, "x", null, true, {"b": {}}], "c": 18446744073709551615}"#,
            "[]",
            "0.1",
            r#""\u00e9""#,
        ] {
            assert_eq!(
                from_str(text).unwrap(),
                serde_json::from_str::<Value>(text).unwrap(),
                "{text}"
            );
        }
    }

    #[test]
    fn a_key_twice_is_named_with_its_path() {
        assert_eq!(
            repeated(r#"{"id": "a", "id": "b"}"#),
            Repeated {
                key: "id".into(),
                at: String::new()
            }
        );
        let r = repeated(
            r#"{"id": "a", "elements": [{"type": "line"}, {"type": "arc", "length_m": 1, "length_m": 2}]}"#,
        );
        assert_eq!((r.key.as_str(), r.at.as_str()), ("length_m", "elements[1]"));
        let r = repeated(r#"{"start": {"x m": {"a": 1, "a": 2}}}"#);
        assert_eq!(r.at, r#"start["x m"]"#);
        // the same key in two objects is no repeat
        assert!(from_str(r#"[{"a": 1}, {"a": 2}]"#).is_ok());
    }

    #[test]
    fn other_faults_are_serde_jsons() {
        for text in [
            "[1e309]",
            &format!("{}{}", "[".repeat(200), "]".repeat(200)),
            "{",
        ] {
            assert!(
                matches!(from_str(text), Err(StrictError::Json(_))),
                "{text}"
            );
        }
    }

    #[test]
    fn the_id_is_read_past_what_cannot_be_read() {
        let deep = format!(
            r#"{{"x": {}{}, "id": "deep"}}"#,
            "[".repeat(100_000),
            "]".repeat(100_000)
        );
        assert_eq!(id_of(&deep).as_deref(), Some("deep"));
        assert_eq!(
            id_of(r#"{"id": "big", "w": [1e309]}"#).as_deref(),
            Some("big")
        );
        assert_eq!(id_of(r#"{"id": "a", "id": "b"}"#), None);
        assert_eq!(id_of(r#"{"id": 5}"#), None);
        assert_eq!(id_of(r#"{"id": ""}"#), None);
        assert_eq!(id_of(r#"["a"]"#), None);
        assert_eq!(id_of(r#"{"id": "cut", "w": [1,"#).as_deref(), None);
    }
}
