// Video through the ffmpeg program: posix_spawn (never a shell), stdin a pipe of raw frames.
#include "image/video.h"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "image/image.h"
#include "util/error.h"
#include "util/interrupt.h"

extern char** environ;

namespace vr {
namespace {

const char* encoder_name(VideoCodec c) { return c == VideoCodec::h264 ? "libx264" : "libvpx-vp9"; }

// Starts argv[0] (searched in PATH unless it holds a '/') in a process group of its own, with
// fd 0 from `in_fd`, fd 1 to `out_fd` and fd 2 to `err_path` (/dev/null for -1 or ""), every
// other descriptor of ours closed (they are close-on-exec). Returns the pid, or -1 with `error`.
pid_t spawn(const std::vector<std::string>& args, int in_fd, int out_fd, const std::string& err_path, int& error) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attr);
  if (in_fd >= 0) posix_spawn_file_actions_adddup2(&actions, in_fd, 0);
  else posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (out_fd >= 0) posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  else posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.empty() ? "/dev/null" : err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // Its own process group (a terminal's Ctrl-C goes to volrender alone, which then stops the
  // encoder), and default SIGPIPE, which the writer ignores for itself.
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  error = posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return error == 0 ? pid : -1;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

std::string not_found(const std::string& program, int error) {
  return "cannot run the video encoder '" + program + "' (" + std::strerror(error) +
         "): video output needs ffmpeg (Debian package ffmpeg), or VOLRENDER_FFMPEG=PROGRAM";
}

// `ffmpeg -encoders` must list the codec's encoder.
void check_encoder(const std::string& program, VideoCodec codec) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(kExitFailure, std::string("pipe: ") + std::strerror(errno));
  int error = 0;
  const pid_t pid = spawn({program, "-hide_banner", "-encoders"}, -1, fds[1], "", error);
  ::close(fds[1]);
  std::string listing;
  if (pid > 0) {
    char buffer[4096];
    ssize_t n;
    while ((n = ::read(fds[0], buffer, sizeof(buffer))) != 0) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      listing.append(buffer, size_t(n));
    }
  }
  ::close(fds[0]);
  if (pid < 0) throw InputError(not_found(program, error));
  const int status = wait_for(pid);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError("'" + program + " -encoders' failed: video output needs a working ffmpeg (Debian package ffmpeg)");
  if (listing.find(std::string(" ") + encoder_name(codec) + " ") == std::string::npos)
    throw InputError("'" + program + "' has no " + encoder_name(codec) + " encoder for ." +
                     (codec == VideoCodec::h264 ? "mp4" : "webm") + " (Debian's package ffmpeg has it)");
}

// The last line ffmpeg logged, for an error message.
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

std::optional<VideoCodec> video_codec_for(const std::string& path) {
  const std::string e = lower_extension(path);
  if (e == "mp4") return VideoCodec::h264;
  if (e == "webm") return VideoCodec::vp9;
  return std::nullopt;
}

int default_crf(VideoCodec codec) { return codec == VideoCodec::h264 ? 18 : 32; }

void validate_video_options(VideoCodec codec, const VideoOptions& o) {
  if (o.fps < 1 || o.fps > 240) throw InputError("--fps must be an integer in [1, 240]");
  const int max_crf = codec == VideoCodec::h264 ? 51 : 63;
  if (o.crf && (*o.crf < 0 || *o.crf > max_crf))
    throw InputError("--crf must be in [0, " + std::to_string(max_crf) + "] for " +
                     (codec == VideoCodec::h264 ? "H.264 (.mp4)" : "VP9 (.webm)"));
}

std::string ffmpeg_program() {
  const char* env = std::getenv("VOLRENDER_FFMPEG");
  return env && *env ? env : "ffmpeg";
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, const VideoOptions& options)
    : path_(path), tmp_(path + ".tmp-" + std::to_string(::getpid())), log_(tmp_ + ".log"),
      frame_bytes_(size_t(width) * size_t(height) * 3) {
  const auto codec = video_codec_for(path);
  if (!codec) throw InputError(path + ": not a video file name (expected .mp4 or .webm)");
  validate_video_options(*codec, options);
  const std::string program = ffmpeg_program();
  check_encoder(program, *codec);
  // The temporary is created here, so an unwritable folder is a clear error before any frame.
  const int probe = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (probe < 0) throw InputError(path + ": cannot write output file (is the folder there and writable?)");
  ::close(probe);

  const std::string crf = std::to_string(options.crf.value_or(default_crf(*codec)));
  std::vector<std::string> args = {program, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
                                   "-pix_fmt", "rgb24", "-s", std::to_string(width) + "x" + std::to_string(height),
                                   "-framerate", std::to_string(options.fps), "-i", "pipe:0"};
  if (width % 2 || height % 2) args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"});
  if (*codec == VideoCodec::h264)
    args.insert(args.end(), {"-c:v", "libx264", "-preset", "medium", "-crf", crf, "-pix_fmt", "yuv420p", "-movflags",
                             "+faststart", "-f", "mp4", tmp_});
  else
    args.insert(args.end(), {"-c:v", "libvpx-vp9", "-crf", crf, "-b:v", "0", "-pix_fmt", "yuv420p", "-f", "webm", tmp_});

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    std::remove(tmp_.c_str());
    throw Error(kExitFailure, std::string("pipe: ") + std::strerror(errno));
  }
  int error = 0;
  pid_ = spawn(args, fds[0], -1, log_, error);
  ::close(fds[0]);
  stdin_fd_ = fds[1];
  if (pid_ < 0) {
    abort_encoder();
    throw InputError(not_found(program, error));
  }
  // A dead encoder turns our writes into EPIPE errors instead of killing us.
  old_sigpipe_ = std::signal(SIGPIPE, SIG_IGN);
}

VideoWriter::~VideoWriter() {
  abort_encoder();
  if (old_sigpipe_ != SIG_ERR) std::signal(SIGPIPE, old_sigpipe_);
}

void VideoWriter::abort_encoder() noexcept {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
  if (pid_ > 0) {
    ::kill(-pid_, SIGKILL);
    wait_for(pid_);
    pid_ = -1;
  }
  std::remove(tmp_.c_str());
  std::remove(log_.c_str());
}

void VideoWriter::fail(const std::string& what) {
  const std::string detail = last_line(log_);
  abort_encoder();
  throw Error(kExitFailure, path_ + ": " + what + (detail.empty() ? "" : " (ffmpeg: " + detail + ")"));
}

void VideoWriter::add_frame(const std::vector<unsigned char>& rgb) {
  if (rgb.size() != frame_bytes_) throw Error(kExitFailure, "video frame of the wrong size");
  size_t done = 0;
  while (done < rgb.size()) {
    const ssize_t n = ::write(stdin_fd_, rgb.data() + done, rgb.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("the video encoder stopped");
    done += size_t(n);
  }
}

void VideoWriter::finish() {
  ::close(stdin_fd_);
  stdin_fd_ = -1;
  const int status = wait_for(pid_);
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fail("video encoding failed");
  // A Ctrl-C while ffmpeg drained its last frames still means no video.
  if (interrupt_requested()) {
    abort_encoder();
    throw Error(kExitInterrupted, "interrupted");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot move the finished video into place");
  std::remove(log_.c_str());
}

}  // namespace vr
