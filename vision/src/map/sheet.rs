//! Printable markers: sheets of markers laid out in a grid with their ids printed beneath,
//! as SVG sized in millimetres or PNG at a given dpi, and the sheet as a marker map.

use crate::cv;
use crate::image::Gray;
use crate::map::marker_map::{MapMarker, MarkerMap};
use crate::markers::dictionary::Dictionary;
use nalgebra::Isometry3;
use tarantula::error::{Error, Result};

/// Markers placed on a page (mm, origin at the page's top-left corner, y down).
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    /// Page width and height, mm.
    pub page_mm: (f64, f64),
    /// Side of each marker's black square, mm.
    pub size_mm: f64,
    /// Marker id and top-left corner of its black square, mm.
    pub placements: Vec<(u32, f64, f64)>,
    /// Text height of the labels, mm (0: no labels).
    pub label_mm: f64,
}

impl Sheet {
    /// `ids` in a grid of `cols` columns, `gap_mm` between markers and around the page
    /// edge, a label line under each marker.
    pub fn grid(
        ids: &[u32],
        size_mm: f64,
        gap_mm: f64,
        cols: usize,
        labels: bool,
    ) -> Result<Sheet> {
        let sizes_ok = size_mm > 0.0 && gap_mm >= 0.0 && size_mm.is_finite() && gap_mm.is_finite();
        if ids.is_empty() || !sizes_ok || cols == 0 {
            return Err(Error::geometry(format!(
                "sheet of {} markers of {size_mm} mm, gap {gap_mm} mm, {cols} columns: nothing to lay out",
                ids.len()
            )));
        }
        let label_mm = if labels {
            (size_mm * 0.06).clamp(2.0, 6.0)
        } else {
            0.0
        };
        let cell_w = size_mm + gap_mm;
        let cell_h = size_mm + gap_mm + 1.8 * label_mm;
        let cols = cols.min(ids.len());
        let rows = ids.len().div_ceil(cols);
        let placements = ids
            .iter()
            .enumerate()
            .map(|(i, &id)| {
                let (r, c) = (i / cols, i % cols);
                (id, gap_mm + c as f64 * cell_w, gap_mm + r as f64 * cell_h)
            })
            .collect();
        Ok(Sheet {
            page_mm: (gap_mm + cols as f64 * cell_w, gap_mm + rows as f64 * cell_h),
            size_mm,
            placements,
            label_mm,
        })
    }

    fn label(&self, dict: &Dictionary, id: u32) -> String {
        format!("{} id {id}  {} mm", dict.name(), self.size_mm)
    }

    /// The sheet as SVG, in millimetres.
    pub fn svg(&self, dict: &Dictionary) -> Result<String> {
        let (w, h) = self.page_mm;
        let n = dict.bits() + 2;
        let cell = self.size_mm / n as f64;
        let mut s = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}mm\" height=\"{h}mm\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"#fff\"/>\n"
        );
        for &(id, x, y) in &self.placements {
            dict.check_id(id)?;
            s += &format!(
                "<g id=\"marker{id}\"><rect x=\"{x}\" y=\"{y}\" width=\"{0}\" height=\"{0}\" fill=\"#000\"/>",
                self.size_mm
            );
            for r in 0..n {
                let mut c = 0;
                while c < n {
                    if !dict.white(id, r, c) {
                        c += 1;
                        continue;
                    }
                    let start = c;
                    while c < n && dict.white(id, r, c) {
                        c += 1;
                    }
                    s += &format!(
                        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{cell}\" fill=\"#fff\"/>",
                        x + start as f64 * cell,
                        y + r as f64 * cell,
                        (c - start) as f64 * cell
                    );
                }
            }
            if self.label_mm > 0.0 {
                s += &format!(
                    "<text x=\"{x}\" y=\"{}\" font-family=\"monospace\" font-size=\"{}\">{}</text>",
                    y + self.size_mm + 1.4 * self.label_mm,
                    self.label_mm,
                    self.label(dict, id)
                );
            }
            s += "</g>\n";
        }
        s += "</svg>\n";
        Ok(s)
    }

    /// The sheet as a grey image at `dpi` dots per inch (cells on whole or shared pixels as
    /// the dpi allows; labels in OpenCV's Hershey font).
    pub fn png(&self, dict: &Dictionary, dpi: f64) -> Result<Gray> {
        let px = dpi / 25.4;
        let (w, h) = (
            (self.page_mm.0 * px).round() as usize,
            (self.page_mm.1 * px).round() as usize,
        );
        if dpi.is_nan() || dpi <= 0.0 || w * h > 400_000_000 || w == 0 || h == 0 {
            return Err(Error::geometry(format!(
                "a {w} x {h} px page at {dpi} dpi: too large or empty"
            )));
        }
        let mut img = Gray::filled(w, h, 255);
        let n = dict.bits() + 2;
        let side = self.size_mm * px;
        for &(id, x, y) in &self.placements {
            dict.check_id(id)?;
            let (x0, y0) = (x * px, y * px);
            let cell = side / n as f64;
            for py in (y0.round() as usize)..((y0 + side).round() as usize).min(h) {
                for pxi in (x0.round() as usize)..((x0 + side).round() as usize).min(w) {
                    let c = (((pxi as f64 + 0.5 - x0) / cell) as usize).min(n - 1);
                    let r = (((py as f64 + 0.5 - y0) / cell) as usize).min(n - 1);
                    img.data[py * w + pxi] = if dict.white(id, r, c) { 255 } else { 0 };
                }
            }
        }
        if self.label_mm == 0.0 {
            return Ok(img);
        }
        let what = "printing labels";
        let mut m = img.to_mat()?;
        let font = opencv::imgproc::FONT_HERSHEY_SIMPLEX;
        let mut base = 0;
        let unit =
            opencv::imgproc::get_text_size("0", font, 1.0, 1, &mut base).map_err(cv(what))?;
        let scale = self.label_mm * px / f64::from(unit.height.max(1));
        let thickness = ((scale * 1.5).round() as i32).max(1);
        for &(id, x, y) in &self.placements {
            let org = opencv::core::Point::new(
                (x * px).round() as i32,
                ((y + self.size_mm + 1.4 * self.label_mm) * px).round() as i32,
            );
            opencv::imgproc::put_text(
                &mut m,
                &self.label(dict, id),
                org,
                font,
                scale,
                opencv::core::Scalar::all(0.0),
                thickness,
                opencv::imgproc::LINE_AA,
                false,
            )
            .map_err(cv(what))?;
        }
        Gray::from_mat(&m)
    }

    /// The sheet as a marker map: page frame with the origin at the page's top-left corner,
    /// x right, y up (so the page lies at y < 0), z out of the paper; metres.
    pub fn map(&self, dict: &Dictionary) -> Result<MarkerMap> {
        let mut map = MarkerMap::new(dict.name(), self.size_mm / 1000.0);
        for &(id, x, y) in &self.placements {
            dict.check_id(id)?;
            let h = self.size_mm / 2.0;
            let centre = Isometry3::translation((x + h) / 1000.0, -(y + h) / 1000.0, 0.0);
            map.markers
                .push(MapMarker::at_pose(id, self.size_mm / 1000.0, &centre));
        }
        map.check("sheet")?;
        Ok(map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::markers::detect::{Detector, Refinement};

    #[test]
    fn printed_sheet_is_detected_with_its_ids_and_geometry() {
        let dict = Dictionary::load("ARUCO_MIP_36H12").unwrap();
        let sheet = Sheet::grid(&[3, 17, 249], 40.0, 10.0, 2, true).unwrap();
        let img = sheet.png(&dict, 100.0).unwrap();
        let found = Detector::new(&dict, Refinement::Subpix(5))
            .unwrap()
            .detect(&img)
            .unwrap();
        let ids: Vec<u32> = found.iter().map(|d| d.id).collect();
        assert_eq!(ids, [3, 17, 249]);
        // Marker 17's top-left corner is at (60 mm, 10 mm) on the page: pixel edge 236.2.
        let px = 100.0 / 25.4;
        let tl = found[1].corners[0];
        assert!(
            (tl.x + 0.5 - 60.0 * px).abs() < 1.0 && (tl.y + 0.5 - 10.0 * px).abs() < 1.0,
            "{tl}"
        );
        let svg = sheet.svg(&dict).unwrap();
        assert!(svg.contains("width=\"110mm\"") && svg.contains("ARUCO_MIP_36H12 id 249"));
        let map = sheet.map(&dict).unwrap();
        assert!((map.get(17).unwrap().corners_m[0][0] - 0.06).abs() < 1e-12);
    }
}
