//! From identified legs to what `extract-dh` writes: a leg compared with its nominal one
//! (limits copied, parameter differences), the model of four identified legs in the frame of
//! the trunk rectangle through their proximal joint centres (Sec. 4.3), and the wheel-position
//! differences identified - nominal along a trajectory (the paper's Fig. 15).

use super::{
    Axis, Identified, Rectangle, Refinement, SweepInput, ToolPoint, axis_rejected_lines,
    differences_json, fit_rectangle,
};
use crate::error::{Error, Location, Result};
use crate::fit::{SweepTable, read_sweep};
use crate::fk::{self, Frame};
use crate::io::{Output, TableReader, TableWriter};
use crate::io::{display_name, read_json};
use crate::joint_table::JointColumns;
use crate::model::{Leg, Model, Trunk};
use crate::units::{self, Quantity};
use nalgebra::Vector3;
use serde_json::{Map, Value, json};

/// The leg of the nominal model a single leg is compared with: `chosen`, else the model's
/// only leg, else the leg named `name`.
pub fn nominal_leg<'a>(nominal: &'a Model, chosen: Option<&str>, name: &str) -> Result<&'a Leg> {
    let nl = match chosen {
        Some(l) => l,
        None if nominal.legs.len() == 1 => nominal.legs[0].name.as_str(),
        None => name,
    };
    let li = nominal.leg_index(nl).ok_or_else(|| {
        Error::geometry(format!(
            "the nominal model has no leg '{nl}' (its legs: {}); choose one with --nominal-leg",
            nominal
                .legs
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?;
    Ok(&nominal.legs[li])
}

/// Copies the joint limits of the nominal leg onto the identified one.
pub fn copy_limits(leg: &mut Leg, nominal: &Leg) -> Result<()> {
    if leg.joints.len() != nominal.joints.len() {
        return Err(Error::geometry(format!(
            "leg '{}' has {} joints, the nominal leg '{}' has {}",
            leg.name,
            leg.joints.len(),
            nominal.name,
            nominal.joints.len()
        )));
    }
    for (j, n) in leg.joints.iter_mut().zip(&nominal.joints) {
        if j.kind != n.kind {
            return Err(Error::geometry(format!(
                "joint '{}' is {}, the nominal '{}' is {}",
                j.name,
                j.kind.name(),
                n.name,
                n.kind.name()
            )));
        }
        j.min = n.min;
        j.max = n.max;
    }
    Ok(())
}

/// Takes the nominal leg's limits onto the identified one and returns their differences (the
/// `nominal` entry of a leg report).
pub fn compare_leg(id: &mut Identified, nominal: &Leg) -> Result<Value> {
    copy_limits(&mut id.leg, nominal)?;
    differences_json(&id.leg, nominal, Some(&id.sigmas))
}

/// The one-leg models of a nominal leg and its identification, as [`wheel_diff`] compares them.
pub fn single_leg_models(nominal: &Leg, identified: &Leg) -> Result<(Model, Model)> {
    let one = |l: &Leg| Model::new(nominal.name.clone(), vec![l.clone()], vec![], 0.0, None);
    Ok((one(nominal)?, one(identified)?))
}

/// The leg of a leg document (`tarantula-leg/1`, what `extract-dh` writes) read from `name`,
/// and the proximal joint centre its report gives, if any.
fn document_leg(name: &str, value: Value) -> Result<(Leg, Option<Vector3<f64>>)> {
    let centre = value
        .pointer("/report/proximal_centre_m")
        .and_then(Value::as_array)
        .and_then(|a| a.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
        .filter(|a| a.len() == 3)
        .map(|a| Vector3::new(a[0], a[1], a[2]));
    let m = Model::from_json(name, value)?;
    if m.legs.len() != 1 {
        return Err(Error::input(
            Location::file(name),
            "expected a leg document (tarantula-leg/1) from extract-dh",
        ));
    }
    Ok((m.legs.into_iter().next().expect("one leg"), centre))
}

/// An identified model with the report beside it.
pub struct Assembled {
    /// The model: the four legs in the trunk frame.
    pub model: Model,
    /// The trunk fit and, with a nominal model, the differences from it.
    pub report: Map<String, Value>,
}

/// The model of the four identified legs `documents` ((name, leg document), front left, front
/// right, rear right, rear left) in the frame of `trunk`, or of the rectangle through their
/// proximal joint centres when `trunk` is `None`. A nominal model gives the joint limits, the
/// coupling constraints (when its legs are these) and the wheel radius, unless
/// `wheel_radius` is given, and the differences from it.
pub fn assemble_model(
    documents: Vec<(String, Value)>,
    trunk: Option<Rectangle>,
    nominal: Option<&Model>,
    wheel_radius: Option<f64>,
) -> Result<Assembled> {
    let mut legs = Vec::new();
    let mut centres = Vec::new();
    for (name, value) in documents {
        let (leg, centre) = document_leg(&name, value)?;
        centres.push(centre.ok_or_else(|| {
            Error::input(
                Location::file(&name).at_field("report.proximal_centre_m"),
                "missing: give the proximal joint centres with --trunk",
            )
        }));
        legs.push(leg);
    }
    let rect = match trunk {
        Some(r) => r,
        None => {
            let c = centres.into_iter().collect::<Result<Vec<_>>>()?;
            if c.len() != 4 {
                return Err(Error::geometry(format!(
                    "the trunk needs the 4 proximal joint centres (legs 1..4), found {}",
                    c.len()
                )));
            }
            fit_rectangle(&[c[0], c[1], c[2], c[3]])?
        }
    };
    let trunk_frame = rect.frame().inverse();
    for leg in &mut legs {
        leg.set_base(trunk_frame * leg.base());
    }
    let mut report = Map::new();
    report.insert("trunk".into(), rect.to_json());
    let mut constraints = Vec::new();
    let mut radius = wheel_radius.unwrap_or(0.0);
    if let Some(nom) = nominal {
        let mut diffs = Vec::new();
        for leg in &mut legs {
            let li = nom.leg_index(&leg.name).ok_or_else(|| {
                Error::geometry(format!("the nominal model has no leg '{}'", leg.name))
            })?;
            copy_limits(leg, &nom.legs[li])?;
            let mut d = differences_json(leg, &nom.legs[li], None)?;
            let (bi, bn) = (leg.base(), nom.legs[li].base());
            d["base_translation_difference_m"] =
                json!((bi.translation.vector - bn.translation.vector).as_slice());
            d["base_rotation_difference_deg"] =
                json!(units::to_deg(bi.rotation.angle_to(&bn.rotation)));
            diffs.push(d);
        }
        report.insert("nominal".into(), diffs.into());
        if nom
            .legs
            .iter()
            .map(|l| &l.name)
            .eq(legs.iter().map(|l| &l.name))
        {
            constraints = nom.constraints.clone();
        }
        radius = wheel_radius.unwrap_or(nom.wheel_radius);
    }
    let size = Trunk {
        length: rect.length,
        breadth: rect.breadth,
    };
    let mut model = Model::new("identified", legs, constraints, radius, Some(size))?;
    model.notes = format!(
        "Identified from joint-axis fits; trunk frame = least-squares rectangle through the proximal joint centres (lt = {:.5} m, dt = {:.5} m); {}",
        rect.length,
        rect.breadth,
        if nominal.is_some() {
            "joint limits, coupling constraints and wheel radius from the nominal model"
        } else {
            "no joint limits or constraints (no nominal model given)"
        }
    );
    Ok(Assembled { model, report })
}

/// The rows (time s, global joint values) of the trajectory `path` for `model` (only the
/// independent joints when `constrained`), or, without one, every joint from its lower to
/// its upper limit in 101 steps over 10 s.
pub fn trajectory_rows(
    path: Option<&str>,
    model: &Model,
    constrained: bool,
) -> Result<Vec<(f64, Vec<f64>)>> {
    let Some(path) = path else {
        return Ok(limit_sweep(model, 100)
            .into_iter()
            .enumerate()
            .map(|(k, q)| (0.1 * k as f64, q))
            .collect());
    };
    let legs: Vec<usize> = (0..model.legs.len()).collect();
    let mut t = TableReader::open(Some(path))?;
    let cols = JointColumns::bind(&t, model, &legs, constrained)?;
    let time = t.quantity("t", Quantity::Time)?;
    let mut rows = Vec::new();
    while t.next_record()? {
        let mut q = vec![0.0; model.joint_count()];
        cols.read(&t, model, 0.0, &mut q)?;
        let ts = match &time {
            Some(c) => t.value(c)?,
            None => rows.len() as f64,
        };
        rows.push((ts, q));
    }
    Ok(rows)
}

/// Writes the Fig. 15 table to `out`: per leg the nominal and identified wheel positions in
/// `frame` and their difference along `rows` (time s, global joint values); returns the RMS
/// and largest difference, and the table's output, not yet in place.
pub fn wheel_diff(
    nominal: &Model,
    identified: &Model,
    frame: Frame,
    rows: &[(f64, Vec<f64>)],
    out: &str,
) -> Result<(Value, Output)> {
    let mut w = TableWriter::create(Some(out))?;
    let mut header = vec!["t_s".to_string()];
    for l in &nominal.legs {
        for part in ["nominal.", "identified.", ""] {
            let d = if part.is_empty() { "d" } else { "" };
            for c in ["x_m", "y_m", "z_m"] {
                header.push(format!("{}.{part}{d}{c}", l.name));
            }
        }
        header.push(format!("{}.d_m", l.name));
    }
    w.header(&header)?;
    let (mut sum2, mut max, mut count) = (0.0, 0.0f64, 0usize);
    for (ts, q) in rows {
        w.number(*ts)?;
        for (l, leg) in nominal.legs.iter().enumerate() {
            let off = nominal.leg_offset(l);
            let ql = &q[off..off + leg.joints.len()];
            let a = fk::tool_pose(leg, ql, frame).translation.vector;
            let b = fk::tool_pose(&identified.legs[l], ql, frame)
                .translation
                .vector;
            let d = b - a;
            for v in a.iter().chain(b.iter()).chain(d.iter()) {
                w.number(*v)?;
            }
            w.number(d.norm())?;
            sum2 += d.norm_squared();
            max = max.max(d.norm());
            count += 1;
        }
        w.end_row()?;
    }
    let stats = json!({
        "file": out,
        "frame": match frame { Frame::Trunk => "trunk", Frame::Leg => "leg DH frame 0" },
        "rows": rows.len(),
        "rms_m": (sum2 / count.max(1) as f64).sqrt(),
        "max_m": max,
    });
    Ok((stats, w.close()?))
}

/// The axis of the joint-axis document `value` read from `path`.
pub fn axis_of(path: &str, value: Value) -> Result<Axis> {
    Axis::from_json(&display_name(Some(path), "<stdin>"), value)
}

/// Reads a point table (`x_<unit>,y_<unit>,z_<unit>`, with orientations if it has them).
pub fn read_point_table(path: &str) -> Result<SweepTable> {
    read_sweep(Some(path), None, &indicatif::ProgressBar::hidden())
}

/// The trunk rectangle through four points: the fitted points of four axis files, or the
/// rows of one point table.
pub fn trunk_from_files(files: &[String]) -> Result<Rectangle> {
    let points: Vec<Vector3<f64>> = if files.len() == 1 {
        read_point_table(&files[0])?.points
    } else {
        files
            .iter()
            .map(|f| axis_of(f, read_json(Some(f))?).map(|a| a.point))
            .collect::<Result<_>>()?
    };
    if points.len() != 4 {
        return Err(Error::input(
            Location::file(files.join(", ")),
            format!(
                "the trunk needs the 4 proximal joint centres (legs 1..4), found {}",
                points.len()
            ),
        ));
    }
    fit_rectangle(&[points[0], points[1], points[2], points[3]])
        .map_err(|e| Error::geometry(format!("trunk rectangle: {e}")))
}

/// The sweep tables a refinement reads (one per axis, in joint order) with the rows that
/// `fit-joint` rejected, as its axis files list them.
pub fn read_sweep_inputs(sweeps: &[String], axis_files: &[String]) -> Result<Vec<SweepInput>> {
    let hidden = indicatif::ProgressBar::hidden();
    sweeps
        .iter()
        .zip(axis_files)
        .map(|(path, axis_file)| {
            Ok(SweepInput {
                name: path.clone(),
                axis_name: axis_file.clone(),
                table: read_sweep(Some(path), None, &hidden)?,
                rejected_lines: axis_rejected_lines(&read_json(Some(axis_file))?),
            })
        })
        .collect()
}

/// The first warning `fit-joint` gave for an axis (an entry of [`super::axis_checks`]), as a
/// line to show.
pub fn axis_warning(check: &Value) -> Option<String> {
    let first = check["warnings"].get(0)?.as_str()?;
    Some(format!(
        "{} (joint {}): fit-joint warned: {first}",
        check["file"].as_str().unwrap_or("?"),
        check["joint"].as_str().unwrap_or("?")
    ))
}

/// The report entries of a leg document besides its links: the frame its base is in, the
/// checks of its axes and the refinement.
pub fn leg_extras(
    frame: Frame,
    checks: Vec<Value>,
    refinement: Option<&Refinement>,
) -> Map<String, Value> {
    let mut extra = Map::new();
    extra.insert(
        "base_frame".into(),
        match frame {
            Frame::Trunk => "trunk frame given by --base",
            Frame::Leg => "measurement frame",
        }
        .into(),
    );
    extra.insert("axes".into(), checks.into());
    if let Some(r) = refinement {
        extra.insert("refinement".into(), r.to_json());
    }
    extra
}

/// The axis files of a leg: each file's document (for its checks) and its axis.
pub fn read_axes(files: &[String]) -> Result<(Vec<Value>, Vec<Axis>)> {
    let documents = files
        .iter()
        .map(|f| read_json::<Value>(Some(f)))
        .collect::<Result<Vec<_>>>()?;
    let axes = files
        .iter()
        .zip(&documents)
        .map(|(f, d)| axis_of(f, d.clone()))
        .collect::<Result<Vec<_>>>()?;
    Ok((documents, axes))
}

/// The leg's name and its joint names where they are known: `names` as given, else the
/// nominal leg's when it has `n` joints (its name too); `None` leaves the joints to be named
/// by a home table or as q1, q2, ...
pub fn known_names<'a>(
    name: &'a str,
    names: Option<Vec<String>>,
    nominal: Option<&'a Leg>,
    n: usize,
) -> (&'a str, Option<Vec<String>>) {
    match (names, nominal) {
        (Some(names), _) => (name, Some(names)),
        (None, Some(l)) if l.joints.len() == n => (
            l.name.as_str(),
            Some(l.joints.iter().map(|j| j.name.clone()).collect()),
        ),
        _ => (name, None),
    }
}

/// The tool point: the mean of the samples of the point table at `path`, else the fitted
/// point of the last axis with its sigma.
pub fn tool_point(path: Option<&str>, axes: &[Axis]) -> Result<ToolPoint> {
    match path {
        Some(path) => ToolPoint::from_samples(&read_point_table(path)?.points)
            .map_err(|e| Error::input(Location::file(path), e.to_string())),
        None => {
            let last = axes
                .last()
                .ok_or_else(|| Error::geometry("a leg needs at least one axis"))?;
            Ok(ToolPoint {
                point: last.point,
                sigma: last.position_sigma,
            })
        }
    }
}

/// Expresses the leg's base in the trunk frame that the transform document at `base` gives
/// (the trunk in the measurement frame); without one the leg stays in the measurement frame.
/// Returns the frame the leg is in.
pub fn rebase(leg: &mut Leg, base: Option<&str>) -> Result<Frame> {
    let Some(path) = base else {
        return Ok(Frame::Leg);
    };
    let name = display_name(Some(path), "<stdin>");
    let t = crate::model::parse_pose(&name, "", read_json(Some(path))?)?;
    leg.set_base(t.inverse() * leg.base());
    Ok(Frame::Trunk)
}

/// The leg or model documents at `paths`, each with the name its messages give it.
pub fn read_documents(paths: &[String]) -> Result<Vec<(String, Value)>> {
    paths
        .iter()
        .map(|p| Ok((display_name(Some(p), "<stdin>"), read_json(Some(p))?)))
        .collect()
}

/// A trajectory through a model's joint space: `steps + 1` rows (global joint order) moving
/// every independent joint linearly from its lower to its upper limit (0 when unbounded),
/// the constraints filling the coupled ones (psi = 0).
pub fn limit_sweep(model: &crate::model::Model, steps: usize) -> Vec<Vec<f64>> {
    let n = model.joint_count();
    (0..=steps)
        .map(|k| {
            let s = k as f64 / steps.max(1) as f64;
            let mut q: Vec<f64> = (0..n)
                .map(|j| {
                    let jt = model.joint(j);
                    if jt.min.is_finite() && jt.max.is_finite() {
                        jt.min + s * (jt.max - jt.min)
                    } else {
                        0.0
                    }
                })
                .collect();
            model.apply_constraints(&mut q, 0.0);
            q
        })
        .collect()
}
