//! ROS 2 CDR (the DDS XCDR1 encoding rosbag2 stores) decoded along a message's [`Tree`]:
//! a 4-byte encapsulation header (byte 1: 0 big-endian, 1 little-endian), then the fields in
//! order, each primitive aligned to its size (at most 8) from the end of the header, strings
//! as a `u32` length counting a final NUL, sequences as a `u32` count before the values.
//!
//! The decoder writes one [`Item`] per value into a reused buffer, so that decoding a stream of
//! messages allocates nothing once the buffer has grown.

use super::schema::{Field, Prim, Shape, Tree, Ty};

/// One decoded value, for the field [`Item::node`] of the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Item {
    pub node: u32,
    pub value: Value,
}

/// A decoded value. Text and bytes are ranges of the message's data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Float(f64),
    Int(i64),
    UInt(u64),
    /// `builtin_interfaces/Time` or `Duration`: seconds and nanoseconds.
    Time(i64, u32),
    Text(u32, u32),
    /// The bytes of a `uint8[]`/`int8[]` sequence (one item, not one per byte).
    Bytes(u32, u32),
    /// The number of elements of the array or sequence that follows.
    Len(u32),
}

/// What went wrong in a message: where the data ran out or held something unexpected.
pub type DecodeError = String;

struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    little: bool,
    /// The path of a node, for messages.
    tree: &'a Tree,
}

impl Cursor<'_> {
    fn fail(&self, node: u32, what: &str) -> DecodeError {
        format!(
            "'{}' at byte {}: {what} (the message has {} bytes)",
            self.tree.nodes[node as usize].path,
            self.pos,
            self.data.len()
        )
    }

    #[inline]
    fn take(&mut self, n: usize, align: usize, node: u32) -> Result<&[u8], DecodeError> {
        // alignment is counted from the end of the 4-byte encapsulation header
        let rel = self.pos - 4;
        let start = self.pos + (align - rel % align) % align;
        let end = start
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or_else(|| self.fail(node, "the data ends before the field"))?;
        self.pos = end;
        Ok(&self.data[start..end])
    }

    #[inline]
    fn bytes<const N: usize>(&mut self, node: u32) -> Result<[u8; N], DecodeError> {
        let s = self.take(N, N, node)?;
        let mut b = [0u8; N];
        b.copy_from_slice(s);
        Ok(b)
    }

    #[inline]
    fn u32(&mut self, node: u32) -> Result<u32, DecodeError> {
        let b = self.bytes::<4>(node)?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    #[inline]
    fn prim(&mut self, p: Prim, node: u32) -> Result<Value, DecodeError> {
        macro_rules! num {
            ($t:ty, $n:literal) => {{
                let b = self.bytes::<$n>(node)?;
                if self.little {
                    <$t>::from_le_bytes(b)
                } else {
                    <$t>::from_be_bytes(b)
                }
            }};
        }
        Ok(match p {
            Prim::Bool => Value::UInt(u64::from(self.bytes::<1>(node)?[0] != 0)),
            Prim::I8 => Value::Int(i64::from(num!(i8, 1))),
            Prim::U8 => Value::UInt(u64::from(num!(u8, 1))),
            Prim::I16 => Value::Int(i64::from(num!(i16, 2))),
            Prim::U16 => Value::UInt(u64::from(num!(u16, 2))),
            Prim::I32 => Value::Int(i64::from(num!(i32, 4))),
            Prim::U32 => Value::UInt(u64::from(num!(u32, 4))),
            Prim::I64 => Value::Int(num!(i64, 8)),
            Prim::U64 => Value::UInt(num!(u64, 8)),
            Prim::F32 => Value::Float(f64::from(num!(f32, 4))),
            Prim::F64 => Value::Float(num!(f64, 8)),
            Prim::String => {
                let n = self.u32(node)? as usize;
                let start = self.pos;
                self.take(n, 1, node)?;
                // the length counts the final NUL (0 for an empty string from some writers)
                let end = if n > 0 && self.data[start + n - 1] == 0 {
                    start + n - 1
                } else {
                    start + n
                };
                Value::Text(start as u32, end as u32)
            }
        })
    }

    fn fields(&mut self, fields: &[Field], out: &mut Vec<Item>) -> Result<(), DecodeError> {
        for f in fields {
            let count = match f.shape {
                Shape::One => {
                    self.one(f, out)?;
                    continue;
                }
                Shape::Array(n) => n,
                Shape::Seq => self.u32(f.node)? as usize,
            };
            // every element takes at least a byte (a message without fields too): a count
            // past the end is damage
            if count > self.data.len() - self.pos {
                return Err(self.fail(
                    f.node,
                    &format!("{count} elements do not fit in the data left"),
                ));
            }
            out.push(Item {
                node: f.node,
                value: Value::Len(count as u32),
            });
            if let Ty::Prim(Prim::U8 | Prim::I8) = f.ty {
                if f.shape == Shape::Seq {
                    let start = self.pos;
                    self.take(count, 1, f.node)?;
                    out.push(Item {
                        node: f.node,
                        value: Value::Bytes(start as u32, self.pos as u32),
                    });
                    continue;
                }
            }
            for _ in 0..count {
                self.one(f, out)?;
            }
        }
        Ok(())
    }

    #[inline]
    fn one(&mut self, f: &Field, out: &mut Vec<Item>) -> Result<(), DecodeError> {
        match &f.ty {
            Ty::Prim(p) => {
                let value = self.prim(*p, f.node)?;
                out.push(Item {
                    node: f.node,
                    value,
                });
            }
            Ty::Time => {
                let s = self.u32(f.node)? as i32;
                let ns = self.u32(f.node)?;
                out.push(Item {
                    node: f.node,
                    value: Value::Time(i64::from(s), ns),
                });
            }
            Ty::Msg(fields) => self.fields(fields, out)?,
        }
        Ok(())
    }
}

/// The nanoseconds of a `builtin_interfaces/Time` (since the epoch) or `Duration`
/// ([`Value::Time`]: seconds and nanoseconds; its seconds are an `int32`, so this never
/// overflows).
pub fn time_ns(seconds: i64, nanoseconds: u32) -> i64 {
    seconds * 1_000_000_000 + i64::from(nanoseconds)
}

/// Decodes `data`, a CDR message of type `tree`, into `out` (cleared first).
pub fn decode(tree: &Tree, data: &[u8], out: &mut Vec<Item>) -> Result<(), DecodeError> {
    out.clear();
    if data.len() < 4 || data[0] != 0 || data[1] > 1 {
        return Err(format!(
            "not a CDR message: the encapsulation header is {:02x?}, expected 00 00 or 00 01",
            &data[..data.len().min(4)]
        ));
    }
    let mut c = Cursor {
        data,
        pos: 4,
        little: data[1] == 1,
        tree,
    };
    c.fields(&tree.fields, out)
}

/// The text of a [`Value::Text`] item of `data`, `None` when it is not UTF-8.
pub fn text(data: &[u8], start: u32, end: u32) -> Option<&str> {
    std::str::from_utf8(data.get(start as usize..end as usize)?).ok()
}

#[cfg(test)]
mod tests {
    use super::super::schema::expand;
    use super::*;

    /// A JointState encoded by hand, field by field, as XCDR1 lays it out.
    #[test]
    fn joint_state_by_hand() {
        let tree = expand("sensor_msgs/msg/JointState", "").unwrap();
        let mut d = vec![0u8, 1, 0, 0];
        d.extend(7i32.to_le_bytes()); // sec
        d.extend(5u32.to_le_bytes()); // nanosec
        d.extend(2u32.to_le_bytes()); // frame_id: "a" + NUL
        d.extend(b"a\0");
        d.extend([0, 0]); // pad to 4
        d.extend(1u32.to_le_bytes()); // 1 name
        d.extend(3u32.to_le_bytes());
        d.extend(b"j1\0");
        d.push(0); // pad to 4
        d.extend(1u32.to_le_bytes()); // 1 position, at offset 32 from the header: aligned
        d.extend(1.5f64.to_le_bytes());
        d.extend(0u32.to_le_bytes()); // no velocity
        d.extend(0u32.to_le_bytes()); // no effort
        let mut items = Vec::new();
        decode(&tree, &d, &mut items).unwrap();
        let values: Vec<Value> = items.iter().map(|i| i.value).collect();
        assert_eq!(
            values,
            [
                Value::Time(7, 5),
                Value::Text(16, 17),
                Value::Len(1),
                Value::Text(28, 30),
                Value::Len(1),
                Value::Float(1.5),
                Value::Len(0),
                Value::Len(0),
            ]
        );
        assert!(decode(&tree, &d[..d.len() - 5], &mut items).is_err());
        assert!(decode(&tree, &[1, 2, 3], &mut items).is_err());
    }

    /// Counts that cannot fit the data are damage, found before any loop over them.
    #[test]
    fn counts_past_the_data_are_refused() {
        let tree = expand("p/T", "E[1000000000000] e\n===\nMSG: p/E\n").unwrap();
        let mut items = Vec::new();
        let e = decode(&tree, &[0, 1, 0, 0, 1, 2], &mut items).unwrap_err();
        assert!(e.contains("1000000000000 elements do not fit"), "{e}");
        let tree = expand("p/S", "float64[] v\n").unwrap();
        let mut d = vec![0u8, 1, 0, 0];
        d.extend(u32::MAX.to_le_bytes());
        assert!(decode(&tree, &d, &mut items).is_err());
        // an empty message is one byte, as rosidl makes it
        let tree = expand("p/U", "E a\nuint8 b\n===\nMSG: p/E\n").unwrap();
        decode(&tree, &[0, 1, 0, 0, 0, 7], &mut items).unwrap();
        assert_eq!(items[1].value, Value::UInt(7));
    }
}
