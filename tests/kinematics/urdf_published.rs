//! URDFs in the styles their makers publish (tests/data/urdf-published/: a UR-like arm in two
//! styles, a redundant 7-DoF arm with mimic fingers, quadrupeds with hip offsets and rotor
//! links, a wheeled-legged robot) read, and written as standard and modified DH tables, against
//! a forward kinematics written here from each file's `<origin xyz rpy>` and `<axis>` with
//! homogeneous transforms by hand.

use crate::support::{bin, runs};
use nalgebra::{Matrix3, Matrix4, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use tarantula::dh::Convention;
use tarantula::fk::{self, Frame};
use tarantula::model::{EXACT, Model};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf-published/");

/// One `<joint>` as the file states it.
struct UJoint {
    kind: String,
    parent: String,
    origin: Matrix4<f64>,
    axis: Vector3<f64>,
    limits: (f64, f64),
    mimic: Option<(String, f64, f64)>,
}

fn numbers(text: Option<&str>, default: [f64; 3]) -> [f64; 3] {
    match text {
        None => default,
        Some(t) => {
            let v: Vec<f64> = t.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        }
    }
}

/// `Rot_z(yaw) Rot_y(pitch) Rot_x(roll)` written out, the translation `xyz`.
fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Matrix4<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix4::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        xyz[0],
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        xyz[1],
        -sp,
        cp * sr,
        cp * cr,
        xyz[2],
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// The turn by `q` about the unit `u` (Rodrigues) or the slide by `q` along it.
fn motion(kind: &str, u: &Vector3<f64>, q: f64) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    match kind {
        "prismatic" => {
            for i in 0..3 {
                m[(i, 3)] = u[i] * q;
            }
        }
        _ => {
            let k = Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0);
            let r = Matrix3::identity() + k * q.sin() + k * k * (1.0 - q.cos());
            m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        }
    }
    m
}

/// The file's joints by child link.
fn joints_of(text: &str) -> (HashMap<String, (String, UJoint)>, String) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let mut by_child = HashMap::new();
    let mut links = Vec::new();
    for n in doc.root_element().children().filter(|n| n.is_element()) {
        if n.has_tag_name("link") {
            links.push(n.attribute("name").unwrap().to_string());
        }
        if !n.has_tag_name("joint") {
            continue;
        }
        let child = |tag: &str| n.children().find(|c| c.has_tag_name(tag));
        let o = child("origin");
        let xyz = numbers(o.and_then(|o| o.attribute("xyz")), [0.0; 3]);
        let rpy = numbers(o.and_then(|o| o.attribute("rpy")), [0.0; 3]);
        let axis = Vector3::from(numbers(
            child("axis").and_then(|a| a.attribute("xyz")),
            [1.0, 0.0, 0.0],
        ));
        let kind = n.attribute("type").unwrap().to_string();
        let limits = match (kind.as_str(), child("limit")) {
            ("revolute" | "prismatic", Some(l)) => (
                l.attribute("lower").unwrap().parse().unwrap(),
                l.attribute("upper").unwrap().parse().unwrap(),
            ),
            _ => (-std::f64::consts::PI, std::f64::consts::PI),
        };
        let mimic = child("mimic").map(|m| {
            let f = |a: &str, d: f64| m.attribute(a).map_or(d, |v| v.parse().unwrap());
            (
                m.attribute("joint").unwrap().to_string(),
                f("multiplier", 1.0),
                f("offset", 0.0),
            )
        });
        let name = n.attribute("name").unwrap().to_string();
        let parent = child("parent")
            .unwrap()
            .attribute("link")
            .unwrap()
            .to_string();
        let u = UJoint {
            kind,
            parent,
            origin: origin(xyz, rpy),
            axis: if axis.norm() > 0.0 {
                axis.normalize()
            } else {
                axis
            },
            limits,
            mimic,
        };
        by_child.insert(
            child("child")
                .unwrap()
                .attribute("link")
                .unwrap()
                .to_string(),
            (name, u),
        );
    }
    let root = links
        .into_iter()
        .find(|l| !by_child.contains_key(l))
        .unwrap();
    (by_child, root)
}

/// A published file read by hand: its joints, the moving joints of the chain to each tool
/// link and joint values drawn within the limits (mimic joints following their joint).
struct Robot {
    joints: HashMap<String, (String, UJoint)>,
    root: String,
}

impl Robot {
    fn load(file: &str) -> Robot {
        let (joints, root) = joints_of(&std::fs::read_to_string(format!("{DIR}{file}")).unwrap());
        Robot { joints, root }
    }

    /// (name, joint) from the root to `tool`.
    fn path(&self, tool: &str) -> Vec<(&str, &UJoint)> {
        let mut path = Vec::new();
        let mut at = tool;
        while at != self.root {
            let (name, j) = &self.joints[at];
            path.push((name.as_str(), j));
            at = &j.parent;
        }
        path.reverse();
        path
    }

    fn moving(&self, tool: &str) -> Vec<String> {
        self.path(tool)
            .into_iter()
            .filter(|(_, j)| j.kind != "fixed")
            .map(|(n, _)| n.to_string())
            .collect()
    }

    fn random_values(&self, rng: &mut ChaCha8Rng) -> HashMap<String, f64> {
        let mut v: HashMap<String, f64> = self
            .joints
            .values()
            .filter(|(_, j)| j.kind != "fixed")
            .map(|(n, j)| (n.clone(), rng.random_range(j.limits.0..=j.limits.1)))
            .collect();
        for (n, j) in self.joints.values() {
            if let Some((target, m, o)) = &j.mimic {
                let x = m * v[target] + o;
                v.insert(n.clone(), x);
            }
        }
        v
    }

    fn pose(&self, tool: &str, values: &HashMap<String, f64>) -> Matrix4<f64> {
        self.path(tool)
            .into_iter()
            .fold(Matrix4::identity(), |t, (name, j)| {
                let m = match j.kind.as_str() {
                    "fixed" => Matrix4::identity(),
                    kind => motion(kind, &j.axis, values[name]),
                };
                t * j.origin * m
            })
    }
}

/// The model read from `file` (legs ending at `tools`, or at every leaf) by the project's
/// reader.
fn read_model(file: &str, tools: &[&str]) -> Model {
    let text = std::fs::read_to_string(format!("{DIR}{file}")).unwrap();
    let tools: Vec<String> = tools.iter().map(|t| t.to_string()).collect();
    tarantula::urdf::read(file, &text, &tools).unwrap().model
}

/// The largest position (m) and rotation-matrix differences between `model`'s tool poses and
/// the hand-written forward kinematics over `rows` random joint vectors within the limits.
fn worst_difference(robot: &Robot, model: &Model, rows: usize, seed: u64) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut dp, mut dr) = (0.0f64, 0.0f64);
    for _ in 0..rows {
        let values = robot.random_values(&mut rng);
        for leg in &model.legs {
            let q: Vec<f64> = robot.moving(&leg.name).iter().map(|n| values[n]).collect();
            assert_eq!(q.len(), leg.joints.len(), "leg {}", leg.name);
            let got = fk::tool_pose(leg, &q, Frame::Trunk).to_homogeneous();
            let want = robot.pose(&leg.name, &values);
            dp = dp.max((got.fixed_view::<3, 1>(0, 3) - want.fixed_view::<3, 1>(0, 3)).amax());
            dr = dr.max((got.fixed_view::<3, 3>(0, 0) - want.fixed_view::<3, 3>(0, 0)).amax());
        }
    }
    (dp, dr)
}

/// Every fixture with the tool links of its legs (none: every leaf).
const FIXTURES: [(&str, &[&str]); 6] = [
    ("ur-like-arm-rpy-frames.urdf", &[]),
    ("ur-like-arm-offsets-along-links.urdf", &[]),
    ("redundant-7dof-arm-mimic-fingers.urdf", &[]),
    ("quadruped-hip-offsets-turned-frames.urdf", &[]),
    (
        "quadruped-rotor-links.urdf",
        &["FL_foot", "FR_foot", "RL_foot", "RR_foot"],
    ),
    (
        "wheeled-legged-continuous-wheels.urdf",
        &["FL_foot", "FR_foot", "RL_foot", "RR_foot"],
    ),
];

#[test]
fn published_styles_are_read_with_the_poses_of_their_own_transforms() {
    for (k, (file, tools)) in FIXTURES.iter().enumerate() {
        let robot = Robot::load(file);
        let model = read_model(file, tools);
        let (dp, dr) = worst_difference(&robot, &model, 200, k as u64);
        assert!(dp < 1e-12 && dr < 1e-12, "{file}: {dp:.3e} m, {dr:.3e}");
    }
}

#[test]
fn dh_tables_of_published_chains_reproduce_their_poses() {
    for (k, (file, tools)) in FIXTURES.iter().enumerate() {
        let robot = Robot::load(file);
        let model = read_model(file, tools);
        for convention in [Convention::Standard, Convention::Modified] {
            let table = model
                .to_convention(convention, EXACT)
                .unwrap_or_else(|e| panic!("{file}, {convention}: {e}"));
            for leg in &table.legs {
                assert_eq!(leg.convention(), Some(convention), "{file}: {}", leg.name);
                for j in &leg.joints {
                    // a table the DH of other tools reads: no Hayati beta on these chains
                    assert!(j.dh().is_none_or(|d| d.beta == 0.0), "{file}: {j:?}");
                }
            }
            let (dp, dr) = worst_difference(&robot, &table, 1000, 100 + k as u64);
            assert!(
                dp < 1e-9 && dr < 1e-9,
                "{file}, {convention}: {dp:.3e} m, {dr:.3e}"
            );
        }
    }
}

#[test]
fn model_check_says_which_leaves_are_legs_and_which_hang_off_a_leg() {
    let check = |file: &str, tools: Option<&str>| {
        let mut cmd = bin();
        cmd.args(["model", "check", &format!("{DIR}{file}")]);
        if let Some(t) = tools {
            cmd.args(["--tool-links", t]);
        }
        runs(cmd)
    };
    let text = check("quadruped-rotor-links.urdf", None);
    assert!(
        text.contains("note: legs end at every leaf link with a moving joint on its way from the root link 'base' (--tool-links names others): FL_foot (3 joints), FL_thigh_rotor (1 joint), FL_calf_rotor (2 joints),"),
        "{text}"
    );
    assert!(text.contains("note: leaf link 'RR_thigh_rotor' is taken as a leg, but its 1 moving joint also moves leg 'RR_foot' (it hangs off link 'RR_hip')"), "{text}");
    assert_eq!(text.matches("hangs off").count(), 8, "{text}");
    assert!(text.contains("note: link 'FL_hip_rotor' is fixed to the root link: not a leg"));
    let text = check(
        "quadruped-rotor-links.urdf",
        Some("FL_foot,FR_foot,RL_foot,RR_foot"),
    );
    assert!(text.contains("note: legs end at the links given by --tool-links: FL_foot (3 joints), FR_foot (3 joints), RL_foot (3 joints), RR_foot (3 joints)"), "{text}");
    assert!(!text.contains("hangs off"));
    // a protector fixed to each calf: a leaf on the wheel's chain
    let text = check("wheeled-legged-continuous-wheels.urdf", None);
    assert!(
        text.contains("FL_foot (4 joints), FL_calf_protector (3 joints),"),
        "{text}"
    );
    assert!(text.contains("leaf link 'FL_calf_protector' is taken as a leg, but its 3 moving joints also move leg 'FL_foot' (it hangs off link 'FL_calf')"), "{text}");
    assert_eq!(text.matches("hangs off").count(), 4, "{text}");
    let wheel = text.lines().find(|l| l.contains("FL_foot_joint")).unwrap();
    assert_eq!(wheel.matches("none").count(), 2, "{wheel}");
}

#[test]
fn model_dh_writes_the_table_and_the_model_of_a_published_arm() {
    let dir = tempfile::tempdir().unwrap();
    let file = "redundant-7dof-arm-mimic-fingers.urdf";
    let out = dir.path().join("mdh.json");
    let table = runs(
        bin()
            .args([
                "model",
                "dh",
                "--convention",
                "modified",
                &format!("{DIR}{file}"),
            ])
            .args(["--tool-links", "panda_hand_tcp", "--model-out"])
            .arg(&out),
    );
    // Craig's table of the Panda as its maker publishes it (a, d in m; alpha in deg)
    let rows: Vec<Vec<f64>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(3).map(|v| v.parse().unwrap()).collect())
        .collect();
    let published = [
        [0.0, 0.0, 0.333],
        [-90.0, 0.0, 0.0],
        [90.0, 0.0, 0.316],
        [90.0, 0.0825, 0.0],
        [-90.0, -0.0825, 0.384],
        [90.0, 0.0, 0.0],
        [90.0, 0.088, 0.0],
    ];
    assert_eq!(rows.len(), 7, "{table}");
    for (r, p) in rows.iter().zip(&published) {
        let (alpha, a, d) = (r[0], r[1], r[3]);
        assert!(
            (alpha - p[0]).abs() < 1e-9 && (a - p[1]).abs() < 1e-12 && (d - p[2]).abs() < 1e-12,
            "{r:?} vs {p:?}"
        );
    }
    let robot = Robot::load(file);
    let model = Model::load(out.to_str().unwrap()).unwrap();
    let (dp, dr) = worst_difference(&robot, &model, 1000, 7);
    assert!(dp < 1e-9 && dr < 1e-9, "{dp:.3e} m, {dr:.3e}");
}
