//! Every failure is one line of ours: the messages the C libraries under the tool print
//! (libpng's `libpng error: ...`, libjpeg's warnings, FFmpeg's `[mjpeg @ ...]`, GStreamer's)
//! are not shown (OpenCV's and FFmpeg's own logs are silenced by their log levels).

/// Points the C library's `stderr` stream (which libpng, libjpeg, FFmpeg and GLib write to) at
/// `/dev/null`, on Linux. Rust's own messages (`eprintln!`, the progress bar) write to file
/// descriptor 2 directly and are unaffected. Call it first thing in `main`, before any other
/// thread starts.
pub fn silence_c_stderr() {
    #[cfg(target_os = "linux")]
    {
        use std::ffi::{c_char, c_void};
        unsafe extern "C" {
            static mut stderr: *mut c_void;
            fn fopen(path: *const c_char, mode: *const c_char) -> *mut c_void;
        }
        // SAFETY: called before other threads exist; glibc's `stderr` is a plain global that
        // stdio functions read at each call, and a null result leaves it unchanged.
        unsafe {
            let null = fopen(c"/dev/null".as_ptr(), c"w".as_ptr());
            if !null.is_null() {
                stderr = null;
            }
        }
    }
}

/// Silences everything under the tool that prints: the C libraries' `stderr`
/// ([`silence_c_stderr`]), OpenCV's own log (FileStorage, the detectors) and FFmpeg's log
/// (demuxers, decoders, encoders and muxers, e.g. "Duplicate element" for a video with no frames).
/// Call it first thing in `main`, before any other thread starts.
pub fn silence() {
    silence_c_stderr();
    let _ = opencv::core::set_log_level(opencv::core::LogLevel::LOG_LEVEL_SILENT);
    ffmpeg_next::util::log::set_level(ffmpeg_next::util::log::Level::Quiet);
}
