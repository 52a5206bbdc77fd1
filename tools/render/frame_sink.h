// Where rendered frames go: one PNG, a numbered PNG sequence, or an MP4 through ffmpeg.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ftasim::render {

// An RGB8 frame: width x height x 3 bytes, rows top first, no padding between rows.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

// Every output error, as one line "<path>: <problem>".
class RenderOutputError : public std::runtime_error {
 public:
  RenderOutputError(const std::string& path, const std::string& problem);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

enum class SinkKind { Png, PngSequence, Mp4 };

// What --out names, decided before rendering:
//   - a path ending in '/', or an existing folder whose name ends neither in .png nor in .mp4:
//     a numbered sequence DIR/frame_000000.png, DIR/frame_000001.png, ... (six digits, from 0;
//     a run past 999999 frames goes on to seven digits);
//   - "x.png": one frame; "x.mp4": a video (extensions in either case).
// Throws RenderOutputError for anything else, for an "x.png" or "x.mp4" that is a folder
// (rather than guess whether a sequence was meant), and for an existing path that is neither a
// regular file nor a folder (/dev/null, a FIFO: a rename would replace it).
SinkKind sink_kind_of(const std::string& out_path);

// Takes frames of one size, in order. Nothing is ever half-written: frames go to temporaries
// beside the target, and finish() renames them into place. Destroyed without finish() (or after
// a failure, or while an exception such as an interrupt unwinds), a sink removes its temporaries
// and stops and reaps ffmpeg, leaving the target as it was.
// Every temporary is owned (engine/temporary_file.h): locked by this process (and by ffmpeg
// for the MP4 it writes) while it lives, so that a render killed outright (SIGKILL) leaves
// temporaries that the next render into the same folder recognises as stale and removes.
class FrameSink {
 public:
  virtual ~FrameSink();
  // Throws RenderOutputError if the frame is not the sink's size or cannot be written (for MP4:
  // if ffmpeg has failed, with its last line of error output).
  virtual void write(const Image& frame) = 0;
  // Everything before the commit: the PNG file closed, ffmpeg's input ended and ffmpeg waited
  // for (calling the stop check meanwhile). Throws as finish() does; after it, finish() only
  // renames, which a caller may do with interrupts held (tools/cli/interrupt.h).
  virtual void complete() = 0;
  // Commits the output (after complete(), which it runs if not yet run); throws
  // RenderOutputError (leaving nothing) if no frame was written or the output cannot be
  // completed. Nothing may be written after it.
  virtual void finish() = 0;
};

// Opens the sink sink_kind_of(out_path) names, for frames of width x height pixels at fps
// frames per second (used by MP4 only). Every error that can be found before rendering is thrown
// here, as RenderOutputError: unknown extension, a folder named x.png or x.mp4, missing or
// unwritable parent folder, size not positive, odd size for MP4 (H.264 in yuv420p needs even
// sizes), fps not positive for MP4, ffmpeg missing for MP4, and for a sequence a target folder
// that already holds files (old and new frames are never mixed; an empty one is replaced).
// The temporaries are `<path>.tmp.<pid>` (PNG), `<dir>.tmp.<pid>/` (sequence) and
// `<path>.tmp.<pid>` (MP4, written by ffmpeg: H.264, or MPEG-4 part 2 if this ffmpeg has no
// libx264). Once everything is checked, and before its own temporary is made, it removes the
// stale temporaries of the same target (those no live process owns: a killed render's).
// ffmpeg runs in its own process group, so that a terminal's Ctrl-C reaches only this process,
// which then stops it. `stop_check`, when given, is called every few milliseconds while ffmpeg
// finishes encoding in complete(); it may throw (an interrupt) to abandon the output.
std::unique_ptr<FrameSink> open_sink(const std::string& out_path, int width, int height, double fps,
                                     std::function<void()> stop_check = {});

// Whether an ffmpeg on PATH runs (`ffmpeg -encoders` exits 0); Debian's package is `ffmpeg`.
bool ffmpeg_available();

}  // namespace ftasim::render
