//! ArUco dictionaries: OpenCV's predefined ones, the paper's ARUCO_MIP_36H12 (not predefined
//! in OpenCV 4.6, so built from its bit table), and custom dictionary files in the format
//! OpenCV's `Dictionary::readDictionary` reads (`nmarkers`, `markersize`,
//! `maxCorrectionBits`, `marker_<i>: "0101..."`, row-major bits, 1 = white).

use crate::cv;
use opencv::core::{Mat, Ptr, Vector};
use opencv::prelude::*;
use tarantula::error::{Error, Location, Result};

/// The paper's dictionary, the default everywhere.
pub const DEFAULT: &str = "ARUCO_MIP_36H12";

const MIP_36H12_YML: &str = include_str!("../../data/aruco_mip_36h12.yml");

/// OpenCV 4.6's predefined dictionaries with their enum values. Any other name or number is
/// refused (OpenCV itself maps unknown numbers to DICT_4X4_50 without a word).
const PREDEFINED: [(&str, i32); 21] = [
    ("DICT_4X4_50", 0),
    ("DICT_4X4_100", 1),
    ("DICT_4X4_250", 2),
    ("DICT_4X4_1000", 3),
    ("DICT_5X5_50", 4),
    ("DICT_5X5_100", 5),
    ("DICT_5X5_250", 6),
    ("DICT_5X5_1000", 7),
    ("DICT_6X6_50", 8),
    ("DICT_6X6_100", 9),
    ("DICT_6X6_250", 10),
    ("DICT_6X6_1000", 11),
    ("DICT_7X7_50", 12),
    ("DICT_7X7_100", 13),
    ("DICT_7X7_250", 14),
    ("DICT_7X7_1000", 15),
    ("DICT_ARUCO_ORIGINAL", 16),
    ("DICT_APRILTAG_16H5", 17),
    ("DICT_APRILTAG_25H9", 18),
    ("DICT_APRILTAG_36H10", 19),
    ("DICT_APRILTAG_36H11", 20),
];

/// A marker dictionary: `len()` codes of `bits x bits` cells inside a one-cell black border.
#[derive(Debug, Clone, PartialEq)]
pub struct Dictionary {
    name: String,
    bits: usize,
    max_correction_bits: i32,
    /// One code per id; bit `r * bits + c` (row-major from the top-left cell) set = white.
    codes: Vec<u64>,
}

impl Dictionary {
    /// A dictionary by name (`ARUCO_MIP_36H12`, `DICT_6X6_250` or `6X6_250`, any case) or,
    /// when no such name exists, from a dictionary file at that path.
    pub fn load(name_or_path: &str) -> Result<Dictionary> {
        if let Some(d) = Self::named(name_or_path)? {
            return Ok(d);
        }
        if std::path::Path::new(name_or_path).is_file() {
            let text =
                std::fs::read_to_string(name_or_path).map_err(|e| Error::io(name_or_path, e))?;
            return Self::parse(name_or_path, name_or_path, &text);
        }
        Err(Error::input(
            Location::default().at_field("dictionary"),
            format!(
                "unknown dictionary '{name_or_path}' and no such file (known: {}, {})",
                DEFAULT,
                PREDEFINED.map(|(n, _)| n).join(", ")
            ),
        ))
    }

    /// A built-in dictionary by name; `None` if the name is not one.
    pub fn named(name: &str) -> Result<Option<Dictionary>> {
        let upper = name.trim().to_ascii_uppercase();
        let bare = upper.strip_prefix("DICT_").unwrap_or(&upper);
        if bare == DEFAULT {
            return Self::parse(DEFAULT, "data/aruco_mip_36h12.yml", MIP_36H12_YML).map(Some);
        }
        let Some(&(full, id)) = PREDEFINED.iter().find(|(n, _)| &n[5..] == bare) else {
            return Ok(None);
        };
        let d = opencv::aruco::get_predefined_dictionary_i32(id).map_err(cv(full))?;
        let bits = d.marker_size() as usize;
        let bytes = d.bytes_list();
        let mut codes = Vec::with_capacity(bytes.rows() as usize);
        for i in 0..bytes.rows() {
            let row = bytes.row(i).map_err(cv(full))?;
            let cells = opencv::aruco::Dictionary::get_bits_from_byte_list(&row, bits as i32)
                .map_err(cv(full))?;
            let mut code = 0u64;
            for (k, &b) in cells.data_bytes().map_err(cv(full))?.iter().enumerate() {
                if b != 0 {
                    code |= 1 << k;
                }
            }
            codes.push(code);
        }
        Ok(Some(Dictionary {
            name: full.to_string(),
            bits,
            max_correction_bits: d.max_correction_bits(),
            codes,
        }))
    }

    /// Parses a dictionary file's text; `file` names it in messages.
    pub fn parse(name: &str, file: &str, text: &str) -> Result<Dictionary> {
        let loc = |line: usize| Location::file(file).at_line(line as u64);
        let mut nmarkers = None;
        let mut bits = None;
        let mut max_correction_bits = 0i32;
        let mut entries: Vec<(usize, usize, String)> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let t = raw.trim();
            if t.is_empty() || t.starts_with('#') || t.starts_with('%') || t == "---" {
                continue;
            }
            let Some((key, value)) = t.split_once(':') else {
                return Err(Error::input(loc(line), "expected 'key: value'"));
            };
            let (key, value) = (key.trim(), value.trim().trim_matches('"'));
            let int = |v: &str| {
                v.parse::<i64>().map_err(|_| {
                    Error::input(
                        loc(line).at_field(key),
                        format!("expected an integer, found '{v}'"),
                    )
                })
            };
            match key {
                "nmarkers" => nmarkers = Some(int(value)?),
                "markersize" => bits = Some(int(value)?),
                "maxCorrectionBits" => max_correction_bits = int(value)? as i32,
                k if k.starts_with("marker_") => {
                    let idx = k[7..].parse::<usize>().map_err(|_| {
                        Error::input(loc(line).at_field(key), "expected marker_<number>")
                    })?;
                    entries.push((line, idx, value.to_string()));
                }
                _ => {
                    return Err(Error::input(
                        loc(line).at_field(key),
                        "unknown key (expected nmarkers, markersize, maxCorrectionBits, marker_<i>)",
                    ));
                }
            }
        }
        let file_loc = Location::file(file);
        let n = nmarkers
            .ok_or_else(|| Error::input(file_loc.clone().at_field("nmarkers"), "missing key"))?;
        let bits = bits
            .ok_or_else(|| Error::input(file_loc.clone().at_field("markersize"), "missing key"))?;
        if !(2..=8).contains(&bits) {
            return Err(Error::input(
                file_loc.at_field("markersize"),
                format!("{bits} bits per side: expected 2 to 8"),
            ));
        }
        if n < 1 {
            return Err(Error::input(
                file_loc.at_field("nmarkers"),
                format!("{n} markers: expected at least 1"),
            ));
        }
        let bits = bits as usize;
        let mut codes: Vec<Option<u64>> = vec![None; n as usize];
        for (line, idx, value) in entries {
            let at = || loc(line).at_field(format!("marker_{idx}"));
            let slot = codes
                .get_mut(idx)
                .ok_or_else(|| Error::input(at(), format!("index beyond nmarkers = {n}")))?;
            if slot.is_some() {
                return Err(Error::input(at(), "given twice"));
            }
            if value.len() != bits * bits || value.bytes().any(|b| b != b'0' && b != b'1') {
                return Err(Error::input(
                    at(),
                    format!("expected {} characters 0 or 1", bits * bits),
                ));
            }
            let code = value
                .bytes()
                .enumerate()
                .fold(0u64, |c, (k, b)| c | (u64::from(b == b'1') << k));
            *slot = Some(code);
        }
        let codes = codes
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                c.ok_or_else(|| {
                    Error::input(
                        Location::file(file).at_field(format!("marker_{i}")),
                        "missing",
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Dictionary {
            name: name.to_string(),
            bits,
            max_correction_bits,
            codes,
        })
    }

    /// The dictionary's name (a predefined name, or the file it was read from).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Cells per side of the code (without the border).
    pub fn bits(&self) -> usize {
        self.bits
    }

    /// Number of markers (ids `0..len()`).
    pub fn len(&self) -> usize {
        self.codes.len()
    }

    /// Always false: a dictionary has at least one marker.
    pub fn is_empty(&self) -> bool {
        self.codes.is_empty()
    }

    /// Checks that `id` is a marker of this dictionary.
    pub fn check_id(&self, id: u32) -> Result<()> {
        if (id as usize) < self.codes.len() {
            Ok(())
        } else {
            Err(Error::input(
                Location::default().at_field("id"),
                format!(
                    "marker id {id} is outside dictionary {} (ids 0 to {})",
                    self.name,
                    self.codes.len() - 1
                ),
            ))
        }
    }

    /// Whether the cell at (`row`, `col`) of marker `id` is white, counting the black border:
    /// rows and columns run over `0..bits + 2`. `id` must be valid ([`Dictionary::check_id`]).
    pub fn white(&self, id: u32, row: usize, col: usize) -> bool {
        let n = self.bits;
        if row == 0 || col == 0 || row > n || col > n {
            return false;
        }
        self.codes[id as usize] >> ((row - 1) * n + (col - 1)) & 1 == 1
    }

    /// The dictionary as an OpenCV object for detection.
    pub fn to_opencv(&self) -> Result<Ptr<opencv::aruco::Dictionary>> {
        let n = self.bits;
        let what = "building the OpenCV dictionary";
        let mut rows = Vector::<Mat>::new();
        let mut cells = vec![0u8; n * n];
        for &code in &self.codes {
            for (k, c) in cells.iter_mut().enumerate() {
                *c = (code >> k & 1) as u8;
            }
            let m = Mat::new_rows_cols_with_data(n as i32, n as i32, &cells).map_err(cv(what))?;
            rows.push(opencv::aruco::Dictionary::get_byte_list_from_bits(&m).map_err(cv(what))?);
        }
        let mut bytes = Mat::default();
        opencv::core::vconcat(&rows, &mut bytes).map_err(cv(what))?;
        let d = opencv::aruco::Dictionary::new(&bytes, n as i32, self.max_correction_bits)
            .map_err(cv(what))?;
        Ok(Ptr::new(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_the_paper_dictionary() {
        let d = Dictionary::load("aruco_mip_36h12").unwrap();
        assert_eq!((d.len(), d.bits(), d.name()), (250, 6, DEFAULT));
        // marker_0 of the bit table starts "110100"
        assert!(d.white(0, 1, 1) && d.white(0, 1, 2) && !d.white(0, 1, 3));
        assert!(!d.white(0, 0, 3) && !d.white(0, 7, 3));
    }

    #[test]
    fn predefined_round_trips_through_opencv() {
        let d = Dictionary::load("DICT_6X6_250").unwrap();
        assert_eq!((d.len(), d.bits()), (250, 6));
        let cvd = d.to_opencv().unwrap();
        let orig = opencv::aruco::get_predefined_dictionary_i32(10).unwrap();
        assert_eq!(
            cvd.bytes_list().data_bytes().unwrap(),
            orig.bytes_list().data_bytes().unwrap()
        );
    }

    #[test]
    fn refuses_unknown_names_and_ids() {
        let e = Dictionary::load("DICT_9X9_50").unwrap_err().to_string();
        assert!(e.contains("unknown dictionary 'DICT_9X9_50'"), "{e}");
        let d = Dictionary::load("4x4_50").unwrap();
        assert!(d.check_id(49).is_ok());
        let e = d.check_id(50).unwrap_err().to_string();
        assert!(e.contains("outside dictionary DICT_4X4_50"), "{e}");
    }

    #[test]
    fn names_bad_lines_of_a_file() {
        let e = Dictionary::parse(
            "x",
            "d.yml",
            "nmarkers: 2\nmarkersize: 2\nmarker_0: \"0101\"\nmarker_1: \"012\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("d.yml, line 4, 'marker_1'"), "{e}");
        let e = Dictionary::parse(
            "x",
            "d.yml",
            "nmarkers: 2\nmarkersize: 2\nmarker_0: \"0101\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'marker_1': missing"), "{e}");
    }
}
