//! JSON files of the run record (summary.json, stability.json) read back: as serde_json reads
//! them, except that `null` where a number is expected reads as NaN — serde_json writes a
//! non-finite f64 (a speed ratio 0/0, say) as `null` and would otherwise refuse to read it
//! back into the record's `f64` fields. `null` for an `Option` is still `None`.
//!
//! What it is not: a writer (the files are written with serde_json by [`crate::output`]).

use serde::de::value::{MapDeserializer, SeqDeserializer};
use serde::de::{DeserializeOwned, IntoDeserializer, Visitor};
use serde::Deserializer;
use serde_json::Value;

/// Deserializes JSON text as serde_json does, except that `null` where a number is expected
/// reads as NaN (how serde_json writes a non-finite f64). `null` for an `Option` is `None`.
pub fn from_json<T: DeserializeOwned>(text: &str) -> Result<T, serde_json::Error> {
    let value: Value = serde_json::from_str(text)?;
    T::deserialize(NullAsNan(&value))
}

/// A JSON value as a deserializer that reads `null` numbers as NaN (see [`from_json`]).
#[derive(Clone, Copy)]
struct NullAsNan<'a>(&'a Value);

impl<'de, 'a> IntoDeserializer<'de, serde_json::Error> for NullAsNan<'a> {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

impl<'de, 'a> Deserializer<'de> for NullAsNan<'a> {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => v.visit_unit(),
            Value::Bool(b) => v.visit_bool(*b),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    v.visit_u64(u)
                } else if let Some(i) = n.as_i64() {
                    v.visit_i64(i)
                } else {
                    v.visit_f64(n.as_f64().unwrap_or(f64::NAN))
                }
            }
            Value::String(s) => v.visit_str(s),
            Value::Array(a) => {
                let mut seq = SeqDeserializer::new(a.iter().map(NullAsNan));
                let out = v.visit_seq(&mut seq)?;
                seq.end()?;
                Ok(out)
            }
            Value::Object(m) => {
                let mut map =
                    MapDeserializer::new(m.iter().map(|(k, x)| (k.as_str(), NullAsNan(x))));
                let out = v.visit_map(&mut map)?;
                map.end()?;
                Ok(out)
            }
        }
    }

    fn deserialize_f64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => v.visit_f64(f64::NAN),
            _ => self.deserialize_any(v),
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Self::Error> {
        self.deserialize_f64(v)
    }

    fn deserialize_option<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => v.visit_none(),
            _ => v.visit_some(self),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Self::Error> {
        // Unit variants as strings (how the record writes its enums); others as serde_json.
        match self.0 {
            Value::String(s) => v.visit_enum(s.as_str().into_deserializer()),
            other => other.clone().deserialize_enum(name, variants, v),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        v: V,
    ) -> Result<V::Value, Self::Error> {
        v.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char str string bytes byte_buf unit
        unit_struct seq tuple tuple_struct map struct identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_null_numbers_read_as_nan() {
        #[derive(serde::Deserialize)]
        struct T {
            a: f64,
            b: Option<f64>,
            c: Vec<(f64, usize)>,
            d: crate::record::Termination,
            e: serde_json::Value,
        }
        let t: T = from_json(
            r#"{"a": null, "b": null, "c": [[1.5, 2]], "d": "left_workspace", "e": {"x": [1]}}"#,
        )
        .unwrap();
        assert!(t.a.is_nan());
        assert_eq!(t.b, None);
        assert_eq!(t.c, vec![(1.5, 2)]);
        assert_eq!(t.d, crate::record::Termination::LeftWorkspace);
        assert_eq!(t.e, serde_json::json!({"x": [1]}));
        assert!(from_json::<T>(r#"{"a": "x"}"#).is_err());
    }
}
