// Video output: raw RGB frames piped to the `ffmpeg` program (Debian package ffmpeg), H.264
// yuv420p in MP4 or VP9 in WebM. ffmpeg runs in its own process group, so a terminal's Ctrl-C
// reaches volrender only, which then kills the encoder; it writes to a temporary in the target's
// folder with an explicit container format, renamed into place only when ffmpeg succeeded, so
// an interrupted or failed encode leaves no file.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace vr {

enum class VideoCodec { h264, vp9 };

struct VideoOptions {
  int fps = 24;
  std::optional<int> crf;  // default per codec: 18 (H.264), 32 (VP9, constant quality: -b:v 0)
};

// .mp4 -> H.264, .webm -> VP9; nullopt for any other extension.
std::optional<VideoCodec> video_codec_for(const std::string& path);
int default_crf(VideoCodec codec);
// Throws InputError for values outside the ranges README documents (fps 1..240; crf 0..51 for
// H.264, 0..63 for VP9).
void validate_video_options(VideoCodec codec, const VideoOptions& options);

// The encoder program: $VOLRENDER_FFMPEG when set and not empty, else `ffmpeg` from PATH.
std::string ffmpeg_program();

class VideoWriter {
 public:
  // Checks that the program runs and has the codec's encoder (InputError, exit 2, naming the
  // Debian package otherwise), then starts the encoder. Odd sizes are padded by one black
  // row/column (yuv420p needs even sizes).
  VideoWriter(const std::string& path, int width, int height, const VideoOptions& options);
  // Kills the encoder and removes the temporary unless finish() succeeded.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame: width * height * 3 bytes, RGB, rows top first.
  void add_frame(const std::vector<unsigned char>& rgb);
  // Ends the stream, waits for the encoder and renames the file into place.
  void finish();

 private:
  [[noreturn]] void fail(const std::string& what);
  void abort_encoder() noexcept;

  std::string path_, tmp_, log_;
  size_t frame_bytes_ = 0;
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  void (*old_sigpipe_)(int) = nullptr;
};

}  // namespace vr
