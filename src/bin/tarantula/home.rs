//! `--home` of `synth` and `extract-dh`: the values every joint is locked at while another one
//! is swept, either as a comma-separated list in joint order (deg for a revolute joint, m for a
//! prismatic one: the units `synth` writes its home table in) or as a one-row joint table
//! ([`tarantula::joint_table::home`]: its columns matched to the joints by name when their
//! names are known, else taken in order).

use anyhow::Result;
use tarantula::cli::{number_list, usage};
use tarantula::joint_table::home::{self, Home, HomeJoints};

/// Parses `--home` for `joints`: a list when every item is a number, else a table file (`-`
/// is stdin).
pub fn parse(text: &str, joints: HomeJoints) -> Result<Home> {
    let list = number_list(text);
    let Ok(list) = list else {
        if text != "-" && !std::path::Path::new(text).exists() {
            let bad = list.err().unwrap_or(text);
            return Err(usage(format!(
                "--home takes the home values in joint order (deg for a revolute joint, m for a prismatic one) or a one-row joint table; '{text}' is neither: '{bad}' is not a finite number and there is no such file"
            )));
        }
        return Ok(home::read_home(text, joints)?);
    };
    let values = home::home_from_list(&list, joints.kinds).ok_or_else(|| {
        usage(format!(
            "--home gives {} values for {} joints: one per joint, in joint order",
            list.len(),
            joints.kinds.len()
        ))
    })?;
    let names = joints.names.map(<[String]>::to_vec).unwrap_or_default();
    Ok(Home { names, values })
}
