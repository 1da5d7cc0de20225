//! A planned stance on its cross-section, like the paper's Fig. 2: the profile (pavements
//! dark, walls and channel light), the robot in the frontal plane (trunk, legs through every
//! DH frame as `plot pose` draws them, wheel contacts), the trunk's clearance and the ceiling.

use super::scene::{Mark, P3, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::fk::{self, Frame};
use crate::model::Model;
use crate::stance::profile::Profile;
use nalgebra::Vector2;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

/// The picture of a `tarantula-stance/1` document.
pub struct StancePlot {
    /// Title.
    pub title: String,
    /// The cross-section.
    pub profile: Profile,
    /// Trunk origin in the profile frame (m) and half its breadth.
    pub trunk: Vector2<f64>,
    /// Half the trunk's breadth (m).
    pub half_breadth: f64,
    /// The trunk's clearance (m).
    pub clearance: f64,
    /// Per leg: name and its frames from the trunk to the wheel contact (profile frame, m).
    pub legs: Vec<(String, Vec<Vector2<f64>>)>,
}

impl StancePlot {
    /// Reads a stance document and places `model`'s legs by forward kinematics.
    pub fn read(path: &str, model: &Model, title: String) -> Result<Self> {
        let doc: Value = crate::io::read_json(Some(path))?;
        let at = |key: &str| Location::file(path).at_field(key.to_string());
        if doc["format"] != "tarantula-stance/1" {
            return Err(Error::input(
                at("format"),
                "expected \"tarantula-stance/1\" (what `tarantula stance` writes)",
            ));
        }
        let number = |v: &Value, key: &str| {
            v.as_f64()
                .ok_or_else(|| Error::input(at(key), "expected a number"))
        };
        let points = doc["profile"]["points_m"]
            .as_array()
            .ok_or_else(|| Error::input(at("profile.points_m"), "expected [[x, z], ...]"))?
            .iter()
            .map(|p| {
                Ok(Vector2::new(
                    number(&p[0], "profile.points_m")?,
                    number(&p[1], "profile.points_m")?,
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        let pavement = doc["profile"]["pavement"]
            .as_array()
            .filter(|p| p.len() + 1 == points.len())
            .ok_or_else(|| Error::input(at("profile.pavement"), "expected one flag per segment"))?
            .iter()
            .map(|v| v.as_bool().unwrap_or(false))
            .collect();
        let trunk = &doc["trunk"];
        let trunk_at = Vector2::new(
            number(&trunk["x_m"], "trunk.x_m")?,
            number(&trunk["z_m"], "trunk.z_m")?,
        );
        let joints = doc["joints"]
            .as_object()
            .ok_or_else(|| Error::input(at("joints"), "expected an object of joint values"))?;
        let mut q = vec![0.0; model.joint_count()];
        for (name, v) in joints {
            let (base, unit) = crate::units::split(name)
                .ok_or_else(|| Error::input(at(&format!("joints.{name}")), "no unit"))?;
            let j = model.joint_index(base).ok_or_else(|| {
                Error::input(
                    at(&format!("joints.{name}")),
                    format!("the model '{}' has no such joint", model.name),
                )
            })?;
            q[j] = number(v, &format!("joints.{name}"))? * unit.to_si;
        }
        let mut frames = Vec::new();
        let legs = model
            .legs
            .iter()
            .enumerate()
            .map(|(l, leg)| {
                fk::frames(leg, &q[model.leg_offset(l)..], Frame::Trunk, &mut frames);
                let mut points = vec![Vector2::new(leg.base().translation.x, 0.0) + trunk_at];
                points.extend(
                    frames
                        .iter()
                        .map(|f| Vector2::new(f.translation.x, f.translation.z) + trunk_at),
                );
                (leg.name.clone(), points)
            })
            .collect();
        Ok(StancePlot {
            title,
            profile: Profile {
                points,
                pavement,
                ceiling: doc["profile"]["ceiling_m"].as_f64(),
            },
            trunk: trunk_at,
            half_breadth: number(&trunk["half_breadth_m"], "trunk.half_breadth_m")?,
            clearance: number(&trunk["clearance_m"], "trunk.clearance_m")?,
            legs,
        })
    }
}

fn p(v: Vector2<f64>) -> P3 {
    [v.x, 0.0, v.y]
}

impl Figure for StancePlot {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let mut marks = Vec::new();
        let (dark, light) = (RGBColor(70, 70, 70), RGBColor(170, 170, 170));
        let (mut pavement_key, mut wall_key) = (true, true);
        for (i, a, b) in self.profile.segments() {
            let on = self.profile.pavement[i];
            let key = if on { &mut pavement_key } else { &mut wall_key };
            marks.push(Mark::Line {
                points: vec![p(a), p(b)],
                color: if on { dark } else { light },
                width: if on { 4 } else { 2 },
                dashed: false,
                label: std::mem::take(key).then(|| {
                    if on {
                        "pavement"
                    } else {
                        "wall, step or channel"
                    }
                    .to_string()
                }),
            });
        }
        let (x0, x1, _, _) = self.profile.bounds();
        if let Some(c) = self.profile.ceiling {
            marks.push(Mark::Line {
                points: vec![[x0, 0.0, c], [x1, 0.0, c]],
                color: RGBColor(200, 120, 0),
                width: 1,
                dashed: true,
                label: Some("ceiling".into()),
            });
        }
        let color = series_color(0);
        for (k, (name, leg)) in self.legs.iter().enumerate() {
            marks.push(Mark::Line {
                points: leg.iter().map(|v| p(*v)).collect(),
                color,
                width: 2,
                dashed: false,
                label: (k == 0).then(|| "legs".to_string()),
            });
            marks.push(Mark::Dots {
                points: leg[1..leg.len() - 1].iter().map(|v| p(*v)).collect(),
                color,
                radius: 3,
                label: None,
            });
            if let Some(&c) = leg.last() {
                marks.push(Mark::Dots {
                    points: vec![p(c)],
                    color: RGBColor(200, 30, 30),
                    radius: 6,
                    label: (k == 0).then(|| "wheel contacts".to_string()),
                });
                if k < 2 {
                    marks.push(Mark::Text {
                        at: p(c + Vector2::new(0.02, 0.04)),
                        text: name.clone(),
                        color: RGBColor(60, 60, 60),
                    });
                }
            }
        }
        let half = Vector2::new(self.half_breadth, 0.0);
        marks.push(Mark::Line {
            points: vec![p(self.trunk - half), p(self.trunk + half)],
            color: BLACK,
            width: 6,
            dashed: false,
            label: Some("trunk".into()),
        });
        let (_, from, to) = self
            .profile
            .closest_to_segment(&(self.trunk - half), &(self.trunk + half));
        marks.push(Mark::Line {
            points: vec![p(from), p(to)],
            color: RGBColor(0, 150, 60),
            width: 2,
            dashed: true,
            label: Some(format!("clearance {:.3} m", self.clearance)),
        });
        Scene {
            title: self.title.clone(),
            marks,
        }
        .draw(root, Projection::Xz, format)
    }
}
