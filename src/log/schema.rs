//! ROS 2 message definitions (`ros2msg`, as rosbag2 stores them in MCAP schemas and in the
//! `message_definitions` table of a `.db3`): parsed and expanded into the tree of fields that
//! the CDR decoder walks and that tables name their columns after.
//!
//! A definition is the main type's fields, then each type it uses after a line of `=` and a
//! `MSG: pkg/Type` line. Types a bag does not define (a Humble `.db3` carries none) are taken
//! from [`builtin`], the standard types the toolkit reads.

use std::collections::HashMap;

/// A primitive field type of ROS 2 messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prim {
    Bool,
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
    String,
}

impl Prim {
    fn parse(name: &str) -> Option<Prim> {
        Some(match name {
            "bool" => Prim::Bool,
            "int8" => Prim::I8,
            "uint8" | "byte" | "char" => Prim::U8,
            "int16" => Prim::I16,
            "uint16" => Prim::U16,
            "int32" => Prim::I32,
            "uint32" => Prim::U32,
            "int64" => Prim::I64,
            "uint64" => Prim::U64,
            "float32" => Prim::F32,
            "float64" => Prim::F64,
            "string" => Prim::String,
            _ => return None,
        })
    }
}

/// How many values a field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    One,
    /// A fixed-size array `T[n]`.
    Array(usize),
    /// A sequence `T[]` or `T[<=n]`: a count, then the values.
    Seq,
}

/// A field of the expanded tree: its node id (index into [`Tree::nodes`]), what it holds and
/// how many.
#[derive(Debug, Clone)]
pub struct Field {
    pub node: u32,
    pub shape: Shape,
    pub ty: Ty,
}

/// What a field holds.
#[derive(Debug, Clone)]
pub enum Ty {
    Prim(Prim),
    /// `builtin_interfaces/Time` or `Duration`: one value, seconds and nanoseconds.
    Time,
    /// A nested message's fields.
    Msg(Vec<Field>),
}

/// A field's place in the tree: its dotted path from the root (`pose.position.x`; the fields
/// of a sequence's elements under the sequence's name).
#[derive(Debug, Clone)]
pub struct Node {
    pub path: String,
}

/// A message type expanded into its tree of fields.
#[derive(Debug, Clone)]
pub struct Tree {
    /// The type's full name, `pkg/msg/Type`.
    pub name: String,
    pub fields: Vec<Field>,
    pub nodes: Vec<Node>,
}

impl Tree {
    /// The node id of the field at `path`, if the type has one.
    pub fn node(&self, path: &str) -> Option<u32> {
        self.nodes
            .iter()
            .position(|n| n.path == path)
            .map(|i| i as u32)
    }
}

/// `pkg/msg/Type` for `pkg/Type`, `pkg/msg/Type`; `None` for a name without a package.
pub fn full_name(name: &str) -> Option<String> {
    let mut parts = name.split('/');
    let (pkg, a, b) = (parts.next()?, parts.next(), parts.next());
    if parts.next().is_some() || pkg.is_empty() {
        return None;
    }
    match (a, b) {
        (Some(t), None) if !t.is_empty() => Some(format!("{pkg}/msg/{t}")),
        (Some(kind), Some(t)) if !t.is_empty() && !kind.is_empty() => {
            Some(format!("{pkg}/{kind}/{t}"))
        }
        _ => None,
    }
}

/// One field as written in a definition, its type not yet resolved.
#[derive(Debug, Clone)]
struct RawField {
    name: String,
    ty: String,
    shape: Shape,
}

/// Parses the fields of one type's definition (constants and comments left out).
fn parse_fields(type_name: &str, text: &str) -> Result<Vec<RawField>, String> {
    let mut fields = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            return Err(format!(
                "{type_name} line {}: expected 'type name', found '{line}'",
                i + 1
            ));
        };
        // a constant: `int32 FOO=1` or `int32 FOO = 1`
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue;
        }
        let (base, shape) = match ty.split_once('[') {
            None => (ty, Shape::One),
            Some((base, rest)) => {
                let inside = rest
                    .strip_suffix(']')
                    .ok_or_else(|| format!("{type_name} line {}: bad array type '{ty}'", i + 1))?;
                let shape = if inside.is_empty() || inside.starts_with("<=") {
                    Shape::Seq
                } else {
                    Shape::Array(inside.parse().map_err(|_| {
                        format!("{type_name} line {}: bad array size in '{ty}'", i + 1)
                    })?)
                };
                (base, shape)
            }
        };
        // bounded strings: `string<=10`
        let base = base.split("<=").next().unwrap_or(base);
        fields.push(RawField {
            name: name.to_string(),
            ty: base.to_string(),
            shape,
        });
    }
    Ok(fields)
}

/// The definitions a schema text gives: the main type's under `name`, the others under their
/// `MSG:` names.
fn split_definitions(name: &str, text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut current = full_name(name).unwrap_or_else(|| name.to_string());
    let mut body = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        if line.starts_with("===") && line.trim().chars().all(|c| c == '=') {
            out.push((std::mem::take(&mut current), std::mem::take(&mut body)));
            while lines.peek().is_some_and(|l| l.trim().is_empty()) {
                lines.next();
            }
            if let Some(header) = lines.next() {
                let t = header.trim().strip_prefix("MSG:").unwrap_or(header).trim();
                current = full_name(t).unwrap_or_else(|| t.to_string());
            }
            continue;
        }
        body.push_str(line);
        body.push('\n');
    }
    out.push((current, body));
    out
}

/// Expands the type `name` whose definition text is `text` (a bag's schema; empty for a type
/// the bag does not define, then taken from [`builtin`]).
pub fn expand(name: &str, text: &str) -> Result<Tree, String> {
    let root = full_name(name).ok_or_else(|| format!("'{name}' is not a message type name"))?;
    let mut defs: HashMap<String, String> = HashMap::new();
    if !text.trim().is_empty() {
        for (n, body) in split_definitions(name, text) {
            defs.entry(n).or_insert(body);
        }
    }
    let mut tree = Tree {
        name: root.clone(),
        fields: Vec::new(),
        nodes: Vec::new(),
    };
    let mut stack = Vec::new();
    tree.fields = expand_type(&root, "", &defs, &mut tree.nodes, &mut stack)?;
    Ok(tree)
}

/// The fields of type `name` under `prefix`, their nodes appended to `nodes`.
fn expand_type(
    name: &str,
    prefix: &str,
    defs: &HashMap<String, String>,
    nodes: &mut Vec<Node>,
    stack: &mut Vec<String>,
) -> Result<Vec<Field>, String> {
    if stack.iter().any(|s| s == name) {
        return Err(format!("type '{name}' contains itself"));
    }
    let text = match defs.get(name) {
        Some(t) => t.as_str(),
        None => builtin(name).ok_or_else(|| {
            format!("no definition of '{name}' in the bag, and it is not a standard type")
        })?,
    };
    let mut raw = parse_fields(name, text)?;
    if raw.is_empty() {
        // rosidl gives a message without fields one byte (`std_msgs/msg/Empty`)
        raw.push(RawField {
            name: "structure_needs_at_least_one_member".into(),
            ty: "uint8".into(),
            shape: Shape::One,
        });
    }
    let package = name.split('/').next().unwrap_or("");
    stack.push(name.to_string());
    let mut fields = Vec::with_capacity(raw.len());
    for f in raw {
        let path = if prefix.is_empty() {
            f.name.clone()
        } else {
            format!("{prefix}.{}", f.name)
        };
        let node = nodes.len() as u32;
        nodes.push(Node { path: path.clone() });
        let ty = if let Some(p) = Prim::parse(&f.ty) {
            Ty::Prim(p)
        } else if f.ty == "wstring" {
            return Err(format!(
                "{name}: field '{}' is a wstring (not supported)",
                f.name
            ));
        } else {
            let sub = match f.ty.as_str() {
                "Header" => "std_msgs/msg/Header".to_string(),
                t if t.contains('/') => full_name(t)
                    .ok_or_else(|| format!("{name}: field '{}' has a bad type '{t}'", f.name))?,
                t => format!("{package}/msg/{t}"),
            };
            if sub == "builtin_interfaces/msg/Time" || sub == "builtin_interfaces/msg/Duration" {
                Ty::Time
            } else {
                Ty::Msg(expand_type(&sub, &path, defs, nodes, stack)?)
            }
        };
        fields.push(Field {
            node,
            shape: f.shape,
            ty,
        });
    }
    stack.pop();
    Ok(fields)
}

/// The definitions of the standard types the toolkit reads, for bags that carry none.
pub fn builtin(name: &str) -> Option<&'static str> {
    Some(match name {
        "builtin_interfaces/msg/Time" => "int32 sec\nuint32 nanosec\n",
        "builtin_interfaces/msg/Duration" => "int32 sec\nuint32 nanosec\n",
        "std_msgs/msg/Header" => "builtin_interfaces/Time stamp\nstring frame_id\n",
        "std_msgs/msg/String" => "string data\n",
        "geometry_msgs/msg/Point" => "float64 x\nfloat64 y\nfloat64 z\n",
        "geometry_msgs/msg/Vector3" => "float64 x\nfloat64 y\nfloat64 z\n",
        "geometry_msgs/msg/Quaternion" => "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
        "geometry_msgs/msg/Pose" => "Point position\nQuaternion orientation\n",
        "geometry_msgs/msg/PoseStamped" => "std_msgs/Header header\nPose pose\n",
        "geometry_msgs/msg/PoseWithCovariance" => "Pose pose\nfloat64[36] covariance\n",
        "geometry_msgs/msg/PoseWithCovarianceStamped" => {
            "std_msgs/Header header\nPoseWithCovariance pose\n"
        }
        "geometry_msgs/msg/Transform" => "Vector3 translation\nQuaternion rotation\n",
        "geometry_msgs/msg/TransformStamped" => {
            "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
        }
        "geometry_msgs/msg/Twist" => "Vector3 linear\nVector3 angular\n",
        "geometry_msgs/msg/TwistWithCovariance" => "Twist twist\nfloat64[36] covariance\n",
        "tf2_msgs/msg/TFMessage" => "geometry_msgs/TransformStamped[] transforms\n",
        "nav_msgs/msg/Odometry" => {
            "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"
        }
        "sensor_msgs/msg/JointState" => {
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n"
        }
        "sensor_msgs/msg/Imu" => {
            "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n"
        }
        "sensor_msgs/msg/RegionOfInterest" => {
            "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n"
        }
        "sensor_msgs/msg/CameraInfo" => {
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nRegionOfInterest roi\n"
        }
        "sensor_msgs/msg/Image" => {
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n"
        }
        "sensor_msgs/msg/CompressedImage" => {
            "std_msgs/Header header\nstring format\nuint8[] data\n"
        }
        _ => return None,
    })
}

/// The definition of the standard type `name` as rosbag2 writes it into a bag: its fields,
/// then each type it uses after a line of `=` and `MSG: pkg/Type`.
pub fn definition_text(name: &str) -> Option<String> {
    let mut order: Vec<String> = vec![full_name(name)?];
    let mut k = 0;
    while k < order.len() {
        let current = order[k].clone();
        let package = current.split('/').next().unwrap_or("").to_string();
        for f in parse_fields(&current, builtin(&current)?).ok()? {
            if Prim::parse(&f.ty).is_some() {
                continue;
            }
            let sub = if f.ty.contains('/') {
                full_name(&f.ty)?
            } else {
                format!("{package}/msg/{}", f.ty)
            };
            if !order.contains(&sub) {
                order.push(sub);
            }
        }
        k += 1;
    }
    let mut text = builtin(&order[0])?.to_string();
    for t in &order[1..] {
        text.push_str(&"=".repeat(80));
        text.push_str(&format!("\nMSG: {}\n", t.replacen("/msg/", "/", 1)));
        text.push_str(builtin(t)?);
    }
    Some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_constants() {
        assert_eq!(full_name("a/B").as_deref(), Some("a/msg/B"));
        assert_eq!(full_name("a/msg/B").as_deref(), Some("a/msg/B"));
        assert_eq!(full_name("B"), None);
        let t = expand(
            "p/T",
            "int32 A=1\nstring B = \"x\"\nfloat64[3] v # three\nstring<=5[] s\nQ q\n===\nMSG: p/Q\nuint8 k\n",
        )
        .unwrap();
        let paths: Vec<&str> = t.nodes.iter().map(|n| n.path.as_str()).collect();
        assert_eq!(paths, ["v", "s", "q", "q.k"]);
        assert_eq!(t.fields[0].shape, Shape::Array(3));
        assert_eq!(t.fields[1].shape, Shape::Seq);
        assert!(expand("p/R", "R r\n===\nMSG: p/R\nR r\n").is_err());
        assert!(expand("p/U", "Unknown u\n").is_err());
    }

    #[test]
    fn definitions_expand_as_the_builtin_ones() {
        let text = definition_text("tf2_msgs/msg/TFMessage").unwrap();
        assert!(text.contains("\nMSG: builtin_interfaces/Time\n"), "{text}");
        // the text alone, no fallback to the standard types, gives the same tree
        let mut defs = HashMap::new();
        for (n, b) in split_definitions("tf2_msgs/msg/TFMessage", &text) {
            defs.insert(n, b);
        }
        assert_eq!(defs.len(), 7);
        let a = expand("tf2_msgs/msg/TFMessage", &text).unwrap();
        let b = expand("tf2_msgs/msg/TFMessage", "").unwrap();
        let paths = |t: &Tree| t.nodes.iter().map(|n| n.path.clone()).collect::<Vec<_>>();
        assert_eq!(paths(&a), paths(&b));
    }
}
