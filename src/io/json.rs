//! JSON documents: read with duplicate keys refused and errors at their line and column,
//! written with numbers as the tables write them.

use super::*;
use crate::error::{Error, Location, Result, clip};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::{Read, Write};

/// Pretty JSON whose floating-point numbers are written as [`RowBuffer::number`] writes them.
pub(super) struct JsonNumbers<'a>(serde_json::ser::PrettyFormatter<'a>);

/// Forwards a [`serde_json::ser::Formatter`] method to the pretty formatter.
macro_rules! pretty {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        fn $name<W: ?Sized + Write>(&mut self, w: &mut W $(, $arg: $ty)*) -> std::io::Result<()> {
            self.0.$name(w $(, $arg)*)
        }
    )*};
}

impl serde_json::ser::Formatter for JsonNumbers<'_> {
    pretty! {
        begin_array();
        end_array();
        begin_array_value(first: bool);
        end_array_value();
        begin_object();
        end_object();
        begin_object_key(first: bool);
        end_object_key();
        begin_object_value();
        end_object_value();
    }

    fn write_f64<W: ?Sized + Write>(&mut self, w: &mut W, v: f64) -> std::io::Result<()> {
        w.write_all(shortest(&mut zmij::Buffer::new(), v).as_bytes())
    }
}

/// Reads a JSON document into `T`; errors name the file, line and key path.
pub fn read_json<T: DeserializeOwned>(path: Option<&str>) -> Result<T> {
    let name = display_name(path, "<stdin>");
    let mut text = String::new();
    open_input(path)?
        .read_to_string(&mut text)
        .map_err(|e| Error::io(name.clone(), e))?;
    parse_json(&name, &text)
}

/// Parses a JSON text into `T`; errors name `name`, the line and the key path.
pub fn parse_json<T: DeserializeOwned>(name: &str, text: &str) -> Result<T> {
    if text.trim().is_empty() {
        return Err(Error::input(
            Location::file(name),
            "empty input: expected a JSON document",
        ));
    }
    let error = |e: serde_path_to_error::Error<serde_json::Error>| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let mut loc = Location::file(name).at_line(inner.line() as u64);
        if path != "." {
            loc = loc.at_field(path);
        }
        let message = inner.to_string();
        let message = match message.rfind(" at line ") {
            Some(i) => message[..i].to_string(),
            None => message,
        };
        Error::input(loc, message)
    };
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize::<_, NoDuplicateKeys>(de).map_err(error)?;
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(error)
}

/// Any JSON document in which no object has the same key twice (which a reader into a map
/// would otherwise take silently, the last one winning).
pub(super) struct NoDuplicateKeys;

impl<'de> serde::Deserialize<'de> for NoDuplicateKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(NoDuplicateKeys)
    }
}

impl<'de> serde::de::Visitor<'de> for NoDuplicateKeys {
    type Value = NoDuplicateKeys;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_i64<E>(self, _: i64) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_u64<E>(self, _: u64) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_f64<E>(self, _: f64) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_str<E>(self, _: &str) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_unit<E>(self) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut items: A,
    ) -> std::result::Result<Self, A::Error> {
        while items.next_element::<NoDuplicateKeys>()?.is_some() {}
        Ok(self)
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<Self, A::Error> {
        let mut keys = std::collections::HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if keys.contains(&key) {
                return Err(serde::de::Error::custom(format!(
                    "duplicate key '{}'",
                    clip(&key)
                )));
            }
            map.next_value::<NoDuplicateKeys>()?;
            keys.insert(key);
        }
        Ok(self)
    }
}

/// Writes `value` as pretty JSON with a final newline, atomically; numbers as in tables
/// (see [`RowBuffer::number`]: `1`, not `1.0`; `0` for `-0`).
pub fn write_json<T: Serialize>(path: Option<&str>, value: &T) -> Result<()> {
    json_output(path, value)?.commit()
}

/// Writes `value` as [`write_json`] does into an output not yet moved into place (see
/// [`Outputs`]).
pub fn json_output<T: Serialize>(path: Option<&str>, value: &T) -> Result<Output> {
    let mut out = Output::create(path)?;
    let name = out.name().to_string();
    let mut ser = serde_json::Serializer::with_formatter(
        &mut out,
        JsonNumbers(serde_json::ser::PrettyFormatter::new()),
    );
    value
        .serialize(&mut ser)
        .map_err(|e| Error::io(name.clone(), std::io::Error::other(e)))?;
    out.write_all(b"\n").map_err(|e| Error::io(name, e))?;
    Ok(out)
}
