//! Frames in and out: image files, video decoding and encoding (FFmpeg), frame sources
//! (an image, a folder or list of images, a video, a camera topic of a ROS 2 bag: told apart
//! in [`source::FrameSource::open`])
//! and sinks (a folder of PNG files or a video, by the output's name), and parallel work
//! over a source's frames in order.

pub mod bag;
pub mod decode;
pub mod encode;
pub mod frames;
pub mod image_file;
pub mod sink;
pub mod source;
