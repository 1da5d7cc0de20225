//! Reading JSON objects whose keys carry units (`"a_mm": 12`, `"alpha_deg": 90`), with errors
//! that name the key path, and a check that no unknown key was given.

use crate::error::{Error, Location, Result};
use crate::units::{self, Quantity};
use serde_json::{Map, Value};

/// One JSON object being read: every key taken is removed; [`Fields::finish`] rejects the rest.
pub struct Fields<'a> {
    file: &'a str,
    path: String,
    map: Map<String, Value>,
}

impl<'a> Fields<'a> {
    /// Starts reading `value`, which must be an object, found at key path `path` of `file`.
    pub fn new(file: &'a str, path: impl Into<String>, value: Value) -> Result<Self> {
        let path = path.into();
        match value {
            Value::Object(map) => Ok(Fields { file, path, map }),
            other => Err(Error::input(
                Location::file(file).at_field(display_path(&path)),
                format!("expected an object, found {}", kind(&other)),
            )),
        }
    }

    /// The key path of a member, for messages.
    pub fn child(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error located at member `key`.
    pub fn error(&self, key: &str, message: impl Into<String>) -> Error {
        Error::input(Location::file(self.file).at_field(self.child(key)), message)
    }

    /// An error located at this object.
    pub fn error_here(&self, message: impl Into<String>) -> Error {
        Error::input(
            Location::file(self.file).at_field(display_path(&self.path)),
            message,
        )
    }

    /// The file name used in messages.
    pub fn file(&self) -> &'a str {
        self.file
    }

    /// Takes a raw member.
    pub fn take(&mut self, key: &str) -> Option<Value> {
        self.map.remove(key)
    }

    /// Takes a required string member.
    pub fn string(&mut self, key: &str) -> Result<String> {
        self.opt_string(key)?
            .ok_or_else(|| self.error(key, "missing key (a string)"))
    }

    /// Takes an optional string member.
    pub fn opt_string(&mut self, key: &str) -> Result<Option<String>> {
        match self.map.remove(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.error(key, format!("expected a string, found {}", kind(&v)))),
        }
    }

    /// Takes an optional unitless number.
    pub fn opt_number(&mut self, key: &str) -> Result<Option<f64>> {
        match self.map.remove(key) {
            None => Ok(None),
            Some(v) => self.number_value(key, &v).map(Some),
        }
    }

    fn number_value(&self, key: &str, v: &Value) -> Result<f64> {
        v.as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| self.error(key, format!("expected a finite number, found {}", kind(v))))
    }

    /// Takes an optional member `base_<unit>` measuring `quantity`, converted to SI.
    /// A bare `base` (no unit) or a unit of the wrong quantity is an error naming the key.
    pub fn opt_quantity(&mut self, base: &str, quantity: Quantity) -> Result<Option<f64>> {
        Ok(match self.opt_quantity_value(base, quantity)? {
            None => None,
            Some((key, v, to_si)) => Some(self.number_value(&key, &v)? * to_si),
        })
    }

    /// Takes a required member `base_<unit>` measuring `quantity`, converted to SI.
    pub fn quantity(&mut self, base: &str, quantity: Quantity) -> Result<f64> {
        self.opt_quantity(base, quantity)?.ok_or_else(|| {
            self.error(
                &format!("{base}_{}", units::default_unit(quantity).suffix),
                format!("missing key '{base}' with a {} unit", quantity.name()),
            )
        })
    }

    /// Takes an optional array member `base_<unit>` of numbers measuring `quantity`, in SI.
    pub fn opt_quantity_array(
        &mut self,
        base: &str,
        quantity: Quantity,
    ) -> Result<Option<Vec<f64>>> {
        let Some((key, v, to_si)) = self.opt_quantity_value(base, quantity)? else {
            return Ok(None);
        };
        let Value::Array(items) = &v else {
            return Err(self.error(
                &key,
                format!("expected an array of numbers, found {}", kind(&v)),
            ));
        };
        items
            .iter()
            .map(|x| self.number_value(&key, x).map(|n| n * to_si))
            .collect::<Result<Vec<_>>>()
            .map(Some)
    }

    fn opt_quantity_value(
        &mut self,
        base: &str,
        quantity: Quantity,
    ) -> Result<Option<(String, Value, f64)>> {
        if self.map.contains_key(base) {
            return Err(self.error(
                base,
                format!(
                    "no unit: write '{base}_<unit>' with a {} unit",
                    quantity.name()
                ),
            ));
        }
        let keys: Vec<String> = self
            .map
            .keys()
            .filter(|k| k.strip_prefix(base).is_some_and(|r| r.starts_with('_')))
            .cloned()
            .collect();
        let mut found = None;
        for key in keys {
            let suffix = &key[base.len() + 1..];
            match units::unit(suffix) {
                Some(u) if u.quantity == quantity => {
                    if found.is_some() {
                        return Err(self.error(&key, format!("'{base}' is given twice")));
                    }
                    let v = self.map.remove(&key).unwrap_or(Value::Null);
                    found = Some((key, v, u.to_si));
                }
                Some(u) => {
                    return Err(self.error(
                        &key,
                        format!(
                            "unit '{}' measures {}, expected a {} unit",
                            u.suffix,
                            u.quantity.name(),
                            quantity.name()
                        ),
                    ));
                }
                None => {
                    return Err(self.error(
                        &key,
                        format!(
                            "unknown unit '{suffix}', expected a {} unit",
                            quantity.name()
                        ),
                    ));
                }
            }
        }
        Ok(found)
    }

    /// Takes an optional array member.
    pub fn opt_array(&mut self, key: &str) -> Result<Option<Vec<Value>>> {
        match self.map.remove(key) {
            None => Ok(None),
            Some(Value::Array(a)) => Ok(Some(a)),
            Some(v) => Err(self.error(key, format!("expected an array, found {}", kind(&v)))),
        }
    }

    /// Ends reading: any member not taken is an unknown key.
    pub fn finish(self) -> Result<()> {
        if let Some(key) = self.map.keys().next() {
            return Err(self.error(key, "unknown key"));
        }
        Ok(())
    }
}

fn display_path(path: &str) -> String {
    if path.is_empty() {
        ".".to_string()
    } else {
        path.to_string()
    }
}

/// A short name of a JSON value's type, for messages.
pub fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn reads_units_and_rejects_unknown_keys() {
        let mut f = Fields::new("m.json", "legs[0]", json!({"a_mm": 500, "x": 1, "b": 2})).unwrap();
        assert_eq!(f.quantity("a", Quantity::Length).unwrap(), 0.5);
        let e = f
            .opt_quantity("b", Quantity::Length)
            .unwrap_err()
            .to_string();
        assert!(e.contains("'legs[0].b'") && e.contains("no unit"), "{e}");
        f.take("b");
        let e = f.finish().unwrap_err().to_string();
        assert!(e.contains("'legs[0].x': unknown key"), "{e}");
    }
}
