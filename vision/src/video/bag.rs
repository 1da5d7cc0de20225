//! Frames from a camera topic of a ROS 2 bag (MCAP, SQLite `.db3`, or a rosbag2 folder),
//! read by the toolkit's bag readers ([`tarantula::log::camera`]) on a thread of their own
//! and handed over a few frames at a time: the bag is streamed, never held in memory.
//!
//! - `sensor_msgs/msg/Image`: `mono8`, `8UC1` as they are; `rgb8`, `bgr8` (and `rgba8`,
//!   `bgra8`) weighted to grey as OpenCV weighs colour; 16-bit `mono16`, `16UC1` cut to their
//!   high byte (grey level `v >> 8`, as OpenCV and the PNG reader cut 16-bit PNGs), little- or
//!   big-endian as the message says. Rows may be padded (`step` over the pixels' bytes).
//! - `sensor_msgs/msg/CompressedImage`: JPEG and PNG, decoded as image files are
//!   ([`Gray::decode`]), so that a frame from a bag is the frame read from its file.
//!
//! A frame's time is the message's header stamp, or its log time when asked.

use crate::image::{Gray, bgr_to_grey, check_pixels_at};
use crate::video::image_file::interleaved_to_grey;
use crate::video::source::Frame;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use tarantula::error::Result;
use tarantula::log::camera::{ImageMessage, Pixels, read_images};
use tarantula::log::table::TimeSource;
use tarantula::log::{Bag, seconds_text};

/// Frames decoded ahead of their use.
const AHEAD: usize = 4;

/// What the reading thread sends: a frame, an error, or the warnings at the end.
pub enum Delivery {
    Frame(Frame),
    Failed(tarantula::Error),
    End(Vec<String>),
}

/// A camera topic being read.
pub struct BagFrames {
    pub frames: Receiver<Delivery>,
}

impl BagFrames {
    /// Starts reading the image topic `topic` of `bag` (its only image topic when `None`),
    /// frame times as `time` says.
    pub fn open(bag: Bag, topic: Option<String>, time: TimeSource) -> BagFrames {
        let (tx, frames) = sync_channel(AHEAD);
        std::thread::spawn(move || read(&bag, topic.as_deref(), time, &tx));
        BagFrames { frames }
    }
}

fn read(bag: &Bag, topic: Option<&str>, time: TimeSource, tx: &SyncSender<Delivery>) {
    let mut index = 0u64;
    let done = read_images(bag, topic, time, &mut |m| {
        let image = grey_of(m).map_err(|e| bag.named(e))?;
        let frame = Frame {
            index,
            // the float nearest the stamp's exact decimal seconds
            t_s: seconds_text(m.time_ns).parse().ok(),
            image,
        };
        index += 1;
        // the frames are no longer wanted once the receiver is gone
        Ok(tx.send(Delivery::Frame(frame)).is_ok())
    });
    let _ = tx.send(match done {
        Ok(warnings) => Delivery::End(warnings),
        Err(e) => Delivery::Failed(e),
    });
}

/// The bytes per pixel of a raw image encoding the frames are read from, `None` for one they
/// are not.
fn bytes_per_pixel(encoding: &str) -> Option<usize> {
    Some(match encoding {
        "mono8" | "8UC1" => 1,
        "mono16" | "16UC1" => 2,
        "rgb8" | "bgr8" | "8UC3" => 3,
        "rgba8" | "bgra8" | "8UC4" => 4,
        _ => return None,
    })
}

/// The grey image of an image message.
pub fn grey_of(m: &ImageMessage<'_>) -> Result<Gray> {
    match m.pixels {
        Pixels::Compressed { format, data } => {
            let f = format.to_ascii_lowercase();
            if !(f.contains("jpeg") || f.contains("jpg") || f.contains("png")) {
                return Err(m.error(format!(
                    "compressed image format '{format}' is not read (JPEG and PNG are)"
                )));
            }
            Gray::decode(data, m.at()).map_err(|e| m.within(e))
        }
        Pixels::Raw {
            width,
            height,
            encoding,
            big_endian,
            step,
            data,
        } => {
            let Some(bpp) = bytes_per_pixel(encoding) else {
                return Err(m.error(format!(
                    "image encoding '{encoding}' is not read (mono8, mono16, 16UC1, rgb8, \
                     bgr8, rgba8, bgra8 are)"
                )));
            };
            check_pixels_at(m.at(), width.into(), height.into()).map_err(|e| m.within(e))?;
            let (w, h, step) = (width as usize, height as usize, step as usize);
            if step < w * bpp {
                return Err(m.error(format!(
                    "a row of {w} {encoding} pixels takes {} bytes, over its step of {step}",
                    w * bpp
                )));
            }
            // the last row needs only its pixels, not its padding
            let need = if h == 0 { 0 } else { (h - 1) * step + w * bpp };
            if data.len() < need {
                return Err(m.error(format!(
                    "truncated image data: {} bytes for {w} x {h} {encoding} pixels \
                     (step {step}), {need} needed",
                    data.len()
                )));
            }
            let mut grey = Vec::with_capacity(w * h);
            for y in 0..h {
                let row = &data[y * step..y * step + w * bpp];
                match encoding {
                    "mono8" | "8UC1" => grey.extend_from_slice(row),
                    "mono16" | "16UC1" => {
                        let high = usize::from(!big_endian);
                        grey.extend(row.chunks_exact(2).map(|p| p[high]));
                    }
                    "bgr8" | "bgra8" => {
                        grey.extend(row.chunks_exact(bpp).map(|p| bgr_to_grey(p[0], p[1], p[2])))
                    }
                    _ => grey.extend(interleaved_to_grey(row, bpp)),
                }
            }
            Ok(Gray {
                width: w,
                height: h,
                data: grey,
            })
        }
    }
}
