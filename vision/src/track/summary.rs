//! What a tracking run did, for its closing lines: frames by status, markers by use and by
//! why they were left out, and the located poses' errors against a true path.

use super::{FramePose, Rejections, Status};
use nalgebra::Isometry3;

/// Frames and markers of a run, frame by frame.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub frames: u64,
    pub lost: u64,
    pub rejected_frames: u64,
    pub detected: usize,
    pub used: usize,
    /// Used markers whose corners are cornerSubPix's.
    pub fallback: usize,
    pub left_out: Rejections,
    /// Marker-like quadrilaterals whose code is no marker of the dictionary.
    pub undecoded: usize,
}

impl Tally {
    /// Counts one frame's pose.
    pub fn add(&mut self, pose: &FramePose) {
        self.frames += 1;
        match pose.status {
            Status::Lost => self.lost += 1,
            Status::Rejected => self.rejected_frames += 1,
            Status::Ok => {}
        }
        self.detected += pose.detected;
        self.used += pose.markers;
        self.fallback += pose.fallback;
        self.left_out.add(&pose.rejected);
        self.undecoded += pose.undecoded;
    }

    /// `N frames, L located, ...; markers: ... left out: ...; U undecoded` (`max_rms_px`: the RMS over
    /// which a frame is rejected).
    pub fn summary(&self, max_rms_px: f64) -> String {
        let r = &self.left_out;
        format!(
            "{} frames, {} located, {} lost, {} rejected (RMS over {max_rms_px} px); \
             markers: {} detected, {} used ({} with cornerSubPix corners), \
             left out: {} unmapped, {} duplicate id, {} at the image border, {} outliers; \
             {} undecoded",
            self.frames,
            self.frames - self.lost - self.rejected_frames,
            self.lost,
            self.rejected_frames,
            self.detected,
            self.used,
            self.fallback,
            r.unmapped,
            r.duplicate,
            r.border,
            r.outlier,
            self.undecoded
        )
    }
}

/// Sums of the squared position and orientation errors of the located frames against the truth.
#[derive(Debug, Default, Clone)]
pub struct TruthErrors {
    pub frames: u64,
    pub position_m2: f64,
    pub angle_rad2: f64,
}

impl TruthErrors {
    /// Adds one located frame's error.
    pub fn add(&mut self, estimate: &Isometry3<f64>, truth: &Isometry3<f64>) {
        self.frames += 1;
        self.position_m2 += (estimate.translation.vector - truth.translation.vector).norm_squared();
        self.angle_rad2 += estimate.rotation.angle_to(&truth.rotation).powi(2);
    }

    /// `against NAME: N frames, position RMS 1.6 mm, orientation RMS 0.021 deg`.
    pub fn summary(&self, name: &str) -> String {
        if self.frames == 0 {
            return format!("against {name}: no located frame is in it");
        }
        let n = self.frames as f64;
        format!(
            "against {name}: {} frames, position RMS {:.1} mm, orientation RMS {:.3} deg",
            self.frames,
            1e3 * (self.position_m2 / n).sqrt(),
            (self.angle_rad2 / n).sqrt().to_degrees()
        )
    }
}

/// The detector's adaptive-threshold windows from `MIN,MAX,STEP` (px), `None` unless
/// 3 <= MIN <= MAX and STEP >= 1.
pub fn threshold_windows(text: &str) -> Option<(i32, i32, i32)> {
    match text
        .split(',')
        .map(|v| v.trim().parse::<i32>())
        .collect::<Vec<_>>()[..]
    {
        [Ok(a), Ok(b), Ok(c)] if a >= 3 && b >= a && c >= 1 => Some((a, b, c)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_are_checked() {
        assert_eq!(threshold_windows("3,23,10"), Some((3, 23, 10)));
        assert_eq!(threshold_windows(" 15, 15 ,1"), Some((15, 15, 1)));
        for bad in [
            "",
            "2,23,10",
            "5,4,1",
            "3,23,0",
            "3,23",
            "3,23,10,1",
            "a,b,c",
        ] {
            assert_eq!(threshold_windows(bad), None, "{bad}");
        }
    }

    #[test]
    fn errors_are_root_mean_squares() {
        let mut e = TruthErrors::default();
        let truth = Isometry3::identity();
        e.add(&Isometry3::translation(0.003, 0.0, 0.004), &truth);
        e.add(&Isometry3::translation(0.0, 0.0, 0.0), &truth);
        // sqrt((25e-6 + 0) / 2) = 3.54 mm
        assert!(e.summary("t").contains("2 frames, position RMS 3.5 mm"));
        assert!(
            TruthErrors::default()
                .summary("t")
                .contains("no located frame")
        );
    }
}
