//! What a run leaves: ROS 2 bags read by `tarantula log`, and the tracked path analysed against
//! simulated ground truth and by `tarantula track path`.

#[path = "../support/mod.rs"]
mod support;

mod bags;
mod path;
mod track_path;
