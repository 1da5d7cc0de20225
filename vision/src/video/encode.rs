//! Grey frames to a video file through FFmpeg: the container from the file's extension, the
//! codec from a four-character code (OpenCV's `VideoWriter` convention, e.g. `FFV1`, `MJPG`,
//! `mp4v`, `avc1`), and the encoder settings of OpenCV 4.6's FFmpeg writer (pixel format,
//! bit rate, group of pictures, time base, grey-to-YUV conversion), so that a video decodes to
//! the frames a video written by OpenCV decoded to.

use crate::image::Gray;
use ffmpeg_next::software::scaling;
use ffmpeg_next::{Dictionary, Packet, Rational, codec, encoder, ffi, format, frame};
use std::path::Path;
use tarantula::error::{Error, Location, Result};

/// An open video being written: frames go in order, [`VideoEncoder::finish`] flushes the
/// encoder and writes the container's trailer.
pub struct VideoEncoder {
    output: format::context::Output,
    encoder: encoder::Video,
    /// The frame handed to the encoder, in its pixel format.
    picture: frame::Video,
    /// Grey to the encoder's pixel format, with its grey input frame (none when the encoder
    /// takes grey).
    convert: Option<(scaling::Context, frame::Video)>,
    /// The size of the images written.
    size: (usize, usize),
    /// Time bases of the encoder and of the stream in the file.
    time_bases: (Rational, Rational),
    /// Frames sent so far (the next frame's time stamp, in frames).
    frames: i64,
    /// The file named in messages.
    name: String,
}

/// The codec and the tag to store for four-character code `fourcc` in a container, as
/// OpenCV's writer finds them: the container's own tags, then FFmpeg's AVI (RIFF) and
/// QuickTime tables, then the code in lower case as a codec name (`h264`, `ffv1`). A tag the
/// container does not know for that codec is replaced by the container's own, when it has one.
fn codec_for(container: &format::Output, fourcc: [u8; 4]) -> Option<(codec::Id, u32)> {
    let tag = u32::from_le_bytes(fourcc);
    // SAFETY: the container's tag list is a static, null-terminated list of static tables
    // (or null, which the lookups accept); the fallback list is null-terminated likewise; the
    // descriptor, when found, is static.
    unsafe {
        let own = (*container.as_ptr()).codec_tag;
        let mut id = ffi::av_codec_get_id(own, tag);
        if id == ffi::AVCodecID::AV_CODEC_ID_NONE {
            let fallback = [
                ffi::avformat_get_riff_video_tags(),
                ffi::avformat_get_mov_video_tags(),
                std::ptr::null(),
            ];
            id = ffi::av_codec_get_id(fallback.as_ptr(), tag);
        }
        if id == ffi::AVCodecID::AV_CODEC_ID_NONE {
            let name = std::ffi::CString::new(fourcc.to_ascii_lowercase()).ok()?;
            let descriptor = ffi::avcodec_descriptor_get_by_name(name.as_ptr());
            if !descriptor.is_null() {
                id = (*descriptor).id;
            }
        }
        if id == ffi::AVCodecID::AV_CODEC_ID_NONE {
            return None;
        }
        let stored = match ffi::av_codec_get_tag(own, id) {
            theirs if theirs != 0 && ffi::av_codec_get_id(own, tag) != id => theirs,
            _ => tag,
        };
        Some((codec::Id::from(id), stored))
    }
}

/// The pixel format OpenCV's writer gives a codec for grey frames, and its bit-rate factor:
/// grey for the lossless codecs that take it, full-range 4:2:0 for Motion JPEG (three times the
/// bit rate), 4:2:2 for HuffYUV, limited-range 4:2:0 otherwise.
fn pixel_format(id: codec::Id) -> (format::Pixel, f64) {
    use codec::Id;
    match id {
        Id::FFV1 | Id::RAWVIDEO | Id::JPEGLS | Id::PNG => (format::Pixel::GRAY8, 1.0),
        Id::MJPEG | Id::LJPEG => (format::Pixel::YUVJ420P, 3.0),
        Id::HUFFYUV => (format::Pixel::YUV422P, 1.0),
        _ => (format::Pixel::YUV420P, 1.0),
    }
}

/// Sets an encoder up as OpenCV 4.6's writer does (codec `id`, frames of `size`, `fps` frames
/// a second stated as `rate`, tag `tag`, global headers when the container wants them): the
/// options to open it with.
fn opencv_settings(
    video: &mut encoder::video::Video,
    id: codec::Id,
    size: (u32, u32),
    fps: f64,
    rate: Rational,
    tag: u32,
    global_header: bool,
) -> Dictionary<'static> {
    let (pixel, bit_rate_factor) = pixel_format(id);
    video.set_width(size.0);
    video.set_height(size.1);
    video.set_format(pixel);
    video.set_time_base(rate.invert());
    // OpenCV's rates: b = factor * fps * width * height (at most i32::MAX / 2), stated as
    // 1.5 b and then raised by b / 2; H.264 is encoded at constant quality (CRF 23) instead.
    let b = (bit_rate_factor * fps * f64::from(size.0) * f64::from(size.1))
        .min(f64::from(i32::MAX) / 2.0);
    let h264 = id == codec::Id::H264;
    let stated = if h264 {
        0
    } else {
        let b = (b + 0.5) as i64;
        (b + b / 2).min(i64::from(i32::MAX))
    };
    let bit_rate = (stated + (b / 2.0) as i64).min(i64::from(i32::MAX));
    video.set_bit_rate(bit_rate as usize);
    video.set_tolerance(bit_rate as usize);
    // SAFETY: plain fields of the encoder's context, which is allocated and not yet open.
    unsafe {
        let c = video.as_mut_ptr();
        (*c).codec_tag = tag;
        // one key frame in twelve at most, quantiser from 3; the H.264 encoder's own
        // defaults for both
        (*c).gop_size = if h264 { -1 } else { 12 };
        (*c).qmin = if h264 { -1 } else { 3 };
        if global_header {
            (*c).flags |= ffi::AV_CODEC_FLAG_GLOBAL_HEADER as i32;
        }
    }
    let mut options = Dictionary::new();
    if h264 {
        options.set("crf", "23");
    }
    options
}

/// Frames per second as OpenCV's writer states them: `rate / base` with `base` the smallest
/// power of ten that brings it within 0.001 of `fps` (25 → 25/1, 29.97 → 2997/100).
fn frame_rate(fps: f64) -> Option<Rational> {
    if !(fps.is_finite() && fps > 0.0 && fps < 1e6) {
        return None;
    }
    let mut base = 1i32;
    let mut rate = (fps + 0.5) as i32;
    while (f64::from(rate) / f64::from(base) - fps).abs() > 0.001 {
        base = base.checked_mul(10)?;
        rate = i32::try_from((fps * f64::from(base) + 0.5) as i64).ok()?;
    }
    (rate > 0).then_some(Rational(rate, base))
}

/// Whether FFmpeg has a muxer for the extension of `path`.
fn has_muxer(path: &Path) -> bool {
    let Ok(file) = std::ffi::CString::new(path.to_string_lossy().as_bytes()) else {
        return false;
    };
    // SAFETY: a null-terminated file name; the other arguments may be null.
    unsafe { !ffi::av_guess_format(std::ptr::null(), file.as_ptr(), std::ptr::null()).is_null() }
}

/// An FFmpeg failure on file `name`, as an I/O error (a system error keeps its code).
fn ffmpeg_error(name: &str, what: &str, e: ffmpeg_next::Error) -> Error {
    let error = match e {
        ffmpeg_next::Error::Other { errno } => std::io::Error::from_raw_os_error(errno),
        e => std::io::Error::other(format!("{what}: FFmpeg: {e}")),
    };
    Error::io(name, error)
}

impl VideoEncoder {
    /// Opens `path` for frames of `size` (width, height) at `fps` frames a second, with the
    /// codec `fourcc` names; `name` is the file named in messages. The container comes from
    /// the extension of `path`. Formats with 4:2:0 or 4:2:2 chroma drop an odd last column or
    /// row, as OpenCV's writer does.
    pub fn create(
        path: &Path,
        name: &str,
        size: (u32, u32),
        fps: f64,
        fourcc: &str,
    ) -> Result<VideoEncoder> {
        let loc = || Location::file(name);
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_string())
            .unwrap_or_default();
        let code: [u8; 4] = fourcc
            .as_bytes()
            .try_into()
            .ok()
            .filter(|c: &[u8; 4]| c.iter().all(|b| b.is_ascii_graphic()))
            .ok_or_else(|| {
                Error::input(
                    loc().at_field("fourcc"),
                    format!("'{fourcc}': expected 4 characters"),
                )
            })?;
        let Some(rate) = frame_rate(fps) else {
            return Err(Error::input(
                loc().at_field("fps"),
                format!("{fps}: expected a positive number of frames a second below 1e6"),
            ));
        };
        let unsupported = || {
            Error::input(
                loc(),
                format!("cannot write a '{ext}' video with codec '{fourcc}'"),
            )
        };
        if !has_muxer(path) {
            return Err(Error::input(
                loc(),
                format!("'{ext}' is not a video container FFmpeg writes"),
            ));
        }
        let mut output =
            format::output(path).map_err(|e| ffmpeg_error(name, "opening the video", e))?;
        let (id, tag) = codec_for(&output.format(), code).ok_or_else(unsupported)?;
        let codec = encoder::find(id).ok_or_else(unsupported)?;
        let pixel = pixel_format(id).0;
        let even = pixel != format::Pixel::GRAY8;
        let coded = if even {
            (size.0 & !1, size.1 & !1)
        } else {
            size
        };
        if coded.0 == 0 || coded.1 == 0 {
            return Err(Error::input(
                loc(),
                format!("{}x{} frames are too small for a video", size.0, size.1),
            ));
        }
        let global_header = output
            .format()
            .flags()
            .contains(format::Flags::GLOBAL_HEADER);
        let time_base = rate.invert();
        let mut video = codec::context::Context::new_with_codec(codec)
            .encoder()
            .video()
            .map_err(|_| unsupported())?;
        let options = opencv_settings(&mut video, id, coded, fps, rate, tag, global_header);
        let encoder = video.open_with(options).map_err(|_| unsupported())?;
        {
            let mut stream = output.add_stream(codec).map_err(|_| unsupported())?;
            stream.set_parameters(&encoder);
            stream.set_time_base(time_base);
            stream.set_avg_frame_rate(rate);
        }
        output.write_header().map_err(|_| unsupported())?;
        let stream_time_base = match output.stream(0) {
            Some(s) => s.time_base(),
            None => time_base,
        };
        let picture = frame::Video::new(pixel, coded.0, coded.1);
        let convert = if even {
            let grey = frame::Video::new(format::Pixel::GRAY8, coded.0, coded.1);
            let scaler = scaling::Context::get(
                format::Pixel::GRAY8,
                coded.0,
                coded.1,
                pixel,
                coded.0,
                coded.1,
                scaling::Flags::BICUBIC,
            )
            .map_err(|e| ffmpeg_error(name, "grey to YUV", e))?;
            Some((scaler, grey))
        } else {
            None
        };
        Ok(VideoEncoder {
            output,
            encoder,
            picture,
            convert,
            size: (size.0 as usize, size.1 as usize),
            time_bases: (time_base, stream_time_base),
            frames: 0,
            name: name.to_string(),
        })
    }

    /// Appends a frame, which must have the size the video was opened with.
    pub fn write(&mut self, image: &Gray) -> Result<()> {
        if (image.width, image.height) != self.size
            || image.data.len() != image.width * image.height
        {
            return Err(Error::input(
                Location::file(&self.name),
                format!(
                    "frame {} is {}x{}, the video's frames {}x{}",
                    self.frames, image.width, image.height, self.size.0, self.size.1
                ),
            ));
        }
        let name = self.name.as_str();
        // the encoder may still hold the last frame's buffer: write into one of our own
        // SAFETY: the frame has buffers (allocated at creation).
        let writable = unsafe { ffi::av_frame_make_writable(self.picture.as_mut_ptr()) };
        if writable < 0 {
            return Err(ffmpeg_error(name, "frame buffer", writable.into()));
        }
        match &mut self.convert {
            Some((scaler, grey)) => {
                copy_rows(image, grey);
                scaler
                    .run(grey, &mut self.picture)
                    .map_err(|e| ffmpeg_error(name, "grey to YUV", e))?;
            }
            None => copy_rows(image, &mut self.picture),
        }
        self.picture.set_pts(Some(self.frames));
        self.frames += 1;
        self.encoder
            .send_frame(&self.picture)
            .map_err(|e| ffmpeg_error(name, "encoding a frame", e))?;
        self.drain()
    }

    /// Writes the packets the encoder has ready.
    fn drain(&mut self) -> Result<()> {
        let mut packet = Packet::empty();
        loop {
            match self.encoder.receive_packet(&mut packet) {
                Ok(()) => {
                    packet.set_stream(0);
                    packet.rescale_ts(self.time_bases.0, self.time_bases.1);
                    packet
                        .write_interleaved(&mut self.output)
                        .map_err(|e| ffmpeg_error(&self.name, "writing a frame", e))?;
                }
                Err(ffmpeg_next::Error::Eof)
                | Err(ffmpeg_next::Error::Other {
                    errno: ffmpeg_next::util::error::EAGAIN,
                }) => return Ok(()),
                Err(e) => return Err(ffmpeg_error(&self.name, "encoding a frame", e)),
            }
        }
    }

    /// Flushes the encoder and writes the container's trailer.
    pub fn finish(mut self) -> Result<()> {
        self.encoder
            .send_eof()
            .map_err(|e| ffmpeg_error(&self.name, "ending the video", e))?;
        self.drain()?;
        self.output
            .write_trailer()
            .map_err(|e| ffmpeg_error(&self.name, "ending the video", e))
    }
}

/// Copies the top-left part of `image` that fits `frame` (an 8-bit single-plane frame) into
/// it, row by row (the frame's rows may be padded).
fn copy_rows(image: &Gray, frame: &mut frame::Video) {
    let width = (frame.width() as usize).min(image.width);
    let stride = frame.stride(0);
    let plane = frame.data_mut(0);
    for (dst, src) in plane
        .chunks_mut(stride)
        .zip(image.data.chunks_exact(image.width.max(1)))
    {
        dst[..width].copy_from_slice(&src[..width]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_rates_are_powers_of_ten_fractions_within_a_thousandth() {
        let cases = [
            (25.0, (25, 1)),
            (29.97, (2997, 100)),
            (23.976, (23976, 1000)),
        ];
        for (fps, (rate, base)) in cases {
            let r = frame_rate(fps).unwrap();
            assert_eq!((r.numerator(), r.denominator()), (rate, base), "{fps}");
        }
        let third = frame_rate(100.0 / 3.0).unwrap();
        assert!((f64::from(third) - 100.0 / 3.0).abs() <= 0.001);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e7] {
            assert!(frame_rate(bad).is_none(), "{bad}");
        }
    }
}
