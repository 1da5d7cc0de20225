//! Any message type -> its numeric fields as columns, named by their paths in the type
//! (`pose.position.x`, `covariance.0`; a time as one `<path>_s` column, in seconds exactly),
//! decoded from the definition the bag carries. Text and byte blobs are left out.
//!
//! Arrays and sequences give one column per element; a sequence takes its length from the
//! first message, and a later message whose sequences differ in length is an error naming it.

use super::{Mapper, Message, Rows};
use crate::error::{Error, Location, Result};
use crate::log::cdr::{self, Item, Value};
use crate::log::schema::{Field, Prim, Shape, Tree, Ty};
use crate::log::seconds_text;

pub struct Flat {
    tree: Tree,
    /// The column names, from the first message.
    columns: Option<Vec<String>>,
    /// The sequence lengths of the first message, in order.
    lengths: Vec<u32>,
    scratch: Vec<u32>,
}

impl Flat {
    pub fn new(tree: &Tree) -> Flat {
        Flat {
            tree: tree.clone(),
            columns: None,
            lengths: Vec::new(),
            scratch: Vec::new(),
        }
    }
}

/// The last part of a node's path: the field's own name.
fn leaf(tree: &Tree, node: u32) -> &str {
    let p = &tree.nodes[node as usize].path;
    p.rsplit('.').next().unwrap_or(p)
}

/// Names the columns of `fields` under `prefix` as the items of a message run.
fn name(
    tree: &Tree,
    fields: &[Field],
    prefix: &str,
    items: &mut std::slice::Iter<'_, Item>,
    out: &mut Vec<String>,
) {
    for f in fields {
        let base = format!("{prefix}{}", leaf(tree, f.node));
        let count = match f.shape {
            Shape::One => {
                one(tree, f, &base, items, out);
                continue;
            }
            _ => match items.next().map(|i| i.value) {
                Some(Value::Len(n)) => n as usize,
                _ => return,
            },
        };
        if let (Ty::Prim(Prim::U8 | Prim::I8), Shape::Seq) = (&f.ty, f.shape) {
            items.next(); // the bytes, left out
            continue;
        }
        for k in 0..count {
            one(tree, f, &format!("{base}.{k}"), items, out);
        }
    }
}

fn one(
    tree: &Tree,
    f: &Field,
    base: &str,
    items: &mut std::slice::Iter<'_, Item>,
    out: &mut Vec<String>,
) {
    match &f.ty {
        Ty::Msg(fields) => name(tree, fields, &format!("{base}."), items, out),
        Ty::Time => {
            items.next();
            out.push(format!("{base}_s"));
        }
        Ty::Prim(Prim::String) => {
            items.next();
        }
        Ty::Prim(_) => {
            items.next();
            out.push(base.to_string());
        }
    }
}

impl Mapper for Flat {
    fn header(&self) -> Option<Vec<String>> {
        self.columns.clone()
    }

    fn rows(&mut self, m: &Message<'_>, rows: &mut Rows) -> Result<()> {
        self.scratch.clear();
        self.scratch
            .extend(m.items.iter().filter_map(|i| match i.value {
                Value::Len(n) => Some(n),
                _ => None,
            }));
        if self.columns.is_none() {
            let mut names = Vec::new();
            name(
                &self.tree,
                &self.tree.fields,
                "",
                &mut m.items.iter(),
                &mut names,
            );
            self.columns = Some(names);
            self.lengths = self.scratch.clone();
        } else if self.scratch != self.lengths {
            return Err(Error::input(
                Location::default().at_field(m.channel.topic.clone()),
                format!(
                    "message {}: its arrays differ in length from the first message's, which set \
                     the columns (lengths {:?}, first {:?})",
                    m.index, self.scratch, self.lengths
                ),
            ));
        }
        let row = rows.start(m.time);
        for item in m.items {
            match item.value {
                Value::Float(v) => row.number(v),
                Value::Int(v) => row.integer(v),
                Value::UInt(v) => match i64::try_from(v) {
                    Ok(v) => row.integer(v),
                    Err(_) => row.text(&v.to_string()),
                },
                Value::Time(s, ns) => row.text(&seconds_text(cdr::time_ns(s, ns))),
                Value::Text(..) | Value::Bytes(..) | Value::Len(_) => {}
            }
        }
        rows.end(m.time, m.index);
        Ok(())
    }

    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
}
