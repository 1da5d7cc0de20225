//! The vision package: the camera (calibration on real photographs), markers (corners on real
//! photographs, prediction, recall, the half-resolution search), marker maps, video decoding
//! and encoding, and the `tarantula track` commands, against rendered frames with known
//! truth, OpenCV's own results and published images.

mod support;

mod camera_calibration;
mod cli_messages;
mod cli_options;
mod cli_poses;
mod cli_summary;
mod cli_track;
mod map_build;
mod map_cli;
mod markers_corners;
mod markers_decimated;
mod markers_prediction;
mod markers_recall;
mod markers_textured;
mod markers_undecoded;
mod video_bags;
mod video_decoding;
mod video_encoding;
