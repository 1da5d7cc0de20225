//! Video decoding to grey frames with FFmpeg's own libraries: a decoded frame's luminance
//! plane is the grey image (expanded to full range where the video is in the limited range,
//! as FFmpeg's scaler expands it),
//! with no colour conversion to BGR and back; frames in other pixel formats (RGB, 10-bit,
//! palettes) are converted to BGR by FFmpeg's scaler and to grey with OpenCV's weights. A
//! Motion JPEG video's images have their luminance alone decoded (`zune-jpeg`, half of
//! FFmpeg's work, which decodes the colour too), FFmpeg decoding any image that will not.
//! The grey, the time stamps, the frame rate and the announced frame count are those
//! OpenCV's `VideoCapture` gives for the same file.

use crate::image::{Gray, bgr_to_grey};
use ff::format::Pixel;
use ffmpeg_next as ff;
use tarantula::error::{Error, Location, Result};

/// An open video: its container, its best video stream's decoder, and where decoding stands.
pub struct VideoReader {
    name: String,
    input: ff::format::context::Input,
    decoder: ff::decoder::Video,
    stream: usize,
    /// Seconds per time-stamp tick.
    time_base: f64,
    /// The stream's first time stamp (ticks), subtracted as OpenCV does.
    start: i64,
    announced: u64,
    fps: f64,
    packet: ff::Packet,
    frame: ff::frame::Video,
    /// The scaler to BGR for frames without a luminance plane, made on first use.
    to_bgr: Option<(Scaler, ff::frame::Video)>,
    flushed: bool,
    /// Whether the stream is Motion JPEG (its packets are JPEG images).
    jpeg: bool,
}

/// FFmpeg's scaler, which may move between threads with the reader that owns it.
struct Scaler(ff::software::scaling::Context);

// SAFETY: an SwsContext holds no thread-local state; it is used by one thread at a time (the
// reader's owner, through `&mut`), so moving it to another thread is sound.
unsafe impl Send for Scaler {}

/// A limited-range luminance level (16-235) as the grey of the full-range BGR that FFmpeg's
/// scaler makes of it (what OpenCV decodes to): floor((y - 16) 255 / 219), clamped, as the
/// scaler's fixed point gives it for every level (a rounded scale is a level off at 108 of
/// them). In 16-bit arithmetic, x + floor(x 10774 / 65536) is that floor for every x = y - 16
/// in 0..=239, so that the loop over a frame vectorises.
#[inline]
fn limited_to_full(y: u8) -> u8 {
    let x = u16::from(y.saturating_sub(16));
    (x + ((u32::from(x) * 10774) >> 16) as u16).min(255) as u8
}

impl VideoReader {
    /// Opens `path`'s best video stream for decoding; `None` when FFmpeg cannot open it or it
    /// has no decodable video stream, an error when its frames are over
    /// [`crate::image::MAX_PIXELS`].
    pub fn open(path: &str) -> Result<Option<VideoReader>> {
        let Ok(input) = ff::format::input(path) else {
            return Ok(None);
        };
        let Some(stream) = input.streams().best(ff::media::Type::Video) else {
            return Ok(None);
        };
        let index = stream.index();
        let tb = stream.time_base();
        let time_base = f64::from(tb);
        let rate = |r: ff::Rational| {
            let f = f64::from(r);
            (r.denominator() != 0 && f.is_finite() && f > 0.0).then_some(f)
        };
        let fps = rate(stream.avg_frame_rate())
            .or_else(|| rate(stream.rate()))
            .unwrap_or(0.0);
        let start = match stream.start_time() {
            ff::ffi::AV_NOPTS_VALUE => 0,
            t => t,
        };
        // As OpenCV counts: the container's count, else its duration at the frame rate.
        let announced = match stream.frames() {
            n if n > 0 => n as u64,
            _ => {
                let mut seconds = input.duration() as f64 / f64::from(ff::ffi::AV_TIME_BASE);
                if (seconds.is_nan() || seconds <= 1e-6) && stream.duration() > 0 {
                    seconds = stream.duration() as f64 * time_base;
                }
                let n = (seconds * fps).round();
                if n.is_finite() && n > 0.0 {
                    n as u64
                } else {
                    0
                }
            }
        };
        let jpeg = stream.parameters().id() == ff::codec::Id::MJPEG;
        let Ok(mut context) = ff::codec::context::Context::from_parameters(stream.parameters())
        else {
            return Ok(None);
        };
        // Frames in flight on other threads; a Motion JPEG decoder is kept on this one, so
        // that an image it decodes comes out in its turn.
        if !jpeg {
            let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
            context.set_threading(ff::threading::Config {
                kind: ff::threading::Type::Frame,
                count: threads,
                ..Default::default()
            });
        }
        let Ok(decoder) = context.decoder().video() else {
            return Ok(None);
        };
        crate::image::check_pixels(path, decoder.width().into(), decoder.height().into())?;
        Ok(Some(VideoReader {
            name: path.to_string(),
            input,
            decoder,
            stream: index,
            time_base,
            start,
            announced,
            fps,
            packet: ff::Packet::empty(),
            frame: ff::frame::Video::empty(),
            to_bgr: None,
            flushed: false,
            jpeg,
        }))
    }

    /// The number of frames the container announces (0 if it does not say).
    pub fn announced(&self) -> u64 {
        self.announced
    }

    /// The frame rate the container announces (0 if it does not say).
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The next frame in display order and its time stamp (ms from the stream's start, when
    /// it has one); `None` at the end. A packet that does not decode is skipped, and a
    /// damaged or cut container ends the video there, as OpenCV's reading does.
    pub fn next_frame(&mut self) -> Result<Option<(Gray, Option<f64>)>> {
        loop {
            match self.decoder.receive_frame(&mut self.frame) {
                Ok(()) => {
                    let ms = self.frame.timestamp().map(|t| self.ms(t));
                    return Ok(Some((self.grey()?, ms)));
                }
                Err(ff::Error::Eof) => return Ok(None),
                // More packets needed (or a frame that failed to decode: go on).
                Err(_) => {}
            }
            if self.flushed {
                return Ok(None);
            }
            loop {
                match self.packet.read(&mut self.input) {
                    Ok(()) if self.packet.stream() == self.stream => {
                        if let Some(image) = self.jpeg_luminance() {
                            let ms = self.packet.pts().or(self.packet.dts()).map(|t| self.ms(t));
                            return Ok(Some((image, ms)));
                        }
                        // A corrupt packet is skipped, as OpenCV's reading skips it.
                        let _ = self.decoder.send_packet(&self.packet);
                        break;
                    }
                    Ok(()) => {}
                    Err(_) => {
                        self.flushed = true;
                        let _ = self.decoder.send_eof();
                        break;
                    }
                }
            }
        }
    }

    /// Milliseconds from the stream's start of time stamp `t`.
    fn ms(&self, t: i64) -> f64 {
        t.saturating_sub(self.start) as f64 * self.time_base * 1000.0
    }

    /// A Motion JPEG packet's luminance, when it decodes to the stream's size.
    fn jpeg_luminance(&self) -> Option<Gray> {
        if !self.jpeg {
            return None;
        }
        let image = crate::video::image_file::read_jpeg(self.packet.data()?).ok()?;
        let size = (
            self.decoder.width() as usize,
            self.decoder.height() as usize,
        );
        ((image.width, image.height) == size).then_some(image)
    }

    /// The decoded frame as grey.
    fn grey(&mut self) -> Result<Gray> {
        let f = &self.frame;
        let (width, height) = (f.width() as usize, f.height() as usize);
        let full = matches!(f.color_range(), ff::color::Range::JPEG);
        // The luminance plane and whether it is full-range already.
        let luma = match f.format() {
            Pixel::GRAY8 => Some(true),
            Pixel::YUVJ420P
            | Pixel::YUVJ422P
            | Pixel::YUVJ444P
            | Pixel::YUVJ440P
            | Pixel::YUVJ411P => Some(true),
            Pixel::YUV420P
            | Pixel::YUV422P
            | Pixel::YUV444P
            | Pixel::YUV440P
            | Pixel::YUV411P
            | Pixel::YUV410P
            | Pixel::NV12
            | Pixel::NV21
            | Pixel::NV16
            | Pixel::YUVA420P => Some(full),
            _ => None,
        };
        // SAFETY: reads one field of the frame FFmpeg owns and just filled.
        let linesize = unsafe { (*f.as_ptr()).linesize[0] };
        if let Some(full_range) = luma.filter(|_| linesize > 0 && f.planes() > 0) {
            let rows = |src: &[u8], out: &mut [u8]| {
                if full_range {
                    out.copy_from_slice(src);
                } else {
                    for (o, &y) in out.iter_mut().zip(src) {
                        *o = limited_to_full(y);
                    }
                }
            };
            return grey_from_rows(f.data(0), linesize as usize, (width, height), 1, rows)
                .ok_or_else(|| broken(&self.name));
        }
        self.grey_through_bgr()
    }

    /// A frame without a luminance plane: converted to BGR by FFmpeg's scaler (as OpenCV
    /// decodes every frame), then to grey with OpenCV's weights.
    fn grey_through_bgr(&mut self) -> Result<Gray> {
        let f = &self.frame;
        let (width, height) = (f.width(), f.height());
        let stale = self.to_bgr.as_ref().is_none_or(|(s, _)| {
            let i = s.0.input();
            (i.format, i.width, i.height) != (f.format(), width, height)
        });
        if stale {
            let scaler = ff::software::scaling::Context::get(
                f.format(),
                width,
                height,
                Pixel::BGR24,
                width,
                height,
                ff::software::scaling::Flags::BICUBIC,
            )
            .map_err(|e| {
                Error::input(
                    Location::file(self.name.as_str()),
                    format!(
                        "frames in pixel format {:?} cannot be converted: {e}",
                        f.format()
                    ),
                )
            })?;
            self.to_bgr = Some((Scaler(scaler), ff::frame::Video::empty()));
        }
        let Some((scaler, bgr)) = self.to_bgr.as_mut() else {
            return Err(broken(&self.name));
        };
        scaler
            .0
            .run(&self.frame, bgr)
            .map_err(|_| broken(&self.name))?;
        let rows = |src: &[u8], out: &mut [u8]| {
            for (o, p) in out.iter_mut().zip(src.chunks_exact(3)) {
                *o = bgr_to_grey(p[0], p[1], p[2]);
            }
        };
        let size = (width as usize, height as usize);
        grey_from_rows(bgr.data(0), bgr.stride(0), size, 3, rows).ok_or_else(|| broken(&self.name))
    }
}

/// A `width x height` grey image from the rows of an 8-bit plane (`stride` bytes apart,
/// `samples` bytes a pixel), each row made by `convert(source row, grey row)`; `None` when
/// the plane is shorter than that.
fn grey_from_rows(
    plane: &[u8],
    stride: usize,
    (width, height): (usize, usize),
    samples: usize,
    convert: impl Fn(&[u8], &mut [u8]),
) -> Option<Gray> {
    let mut data = vec![0u8; width * height];
    for (row, out) in data.chunks_exact_mut(width.max(1)).enumerate() {
        convert(
            plane.get(row * stride..row * stride + samples * width)?,
            out,
        );
    }
    Some(Gray {
        width,
        height,
        data,
    })
}

/// The error for a decoded frame whose planes are shorter than its size says.
fn broken(name: &str) -> Error {
    Error::input(
        Location::file(name),
        "a decoded frame is smaller than its size says",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limited_range_levels_expand_as_ffmpegs_scaler_expands_them() {
        // a ramp of every level with neutral chroma, through the scaler to BGR, to grey
        let mut ramp = ff::frame::Video::new(Pixel::YUV420P, 256, 2);
        for plane in 0..3 {
            let stride = ramp.stride(plane);
            for (i, v) in ramp.data_mut(plane).iter_mut().enumerate() {
                *v = if plane == 0 { (i % stride) as u8 } else { 128 };
            }
        }
        let mut scaler = ff::software::scaling::Context::get(
            Pixel::YUV420P,
            256,
            2,
            Pixel::BGR24,
            256,
            2,
            ff::software::scaling::Flags::BICUBIC,
        )
        .unwrap();
        let mut bgr = ff::frame::Video::empty();
        scaler.run(&ramp, &mut bgr).unwrap();
        for (y, p) in bgr.data(0)[..3 * 256].chunks_exact(3).enumerate() {
            let theirs = bgr_to_grey(p[0], p[1], p[2]);
            assert_eq!(limited_to_full(y as u8), theirs, "level {y}");
        }
    }
}
