#include "largesteps/engine/render/video.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <vector>

extern char** environ;

namespace largesteps::engine::render {

namespace {

std::optional<std::filesystem::path> findFfmpeg() {
  const char* path = std::getenv("PATH");
  if (path == nullptr)
    return std::nullopt;
  std::stringstream folders(path);
  std::string folder;
  while (std::getline(folders, folder, ':')) {
    // An empty PATH entry means the current folder.
    const std::filesystem::path candidate =
        (folder.empty() ? std::filesystem::path(".") : std::filesystem::path(folder)) / "ffmpeg";
    std::error_code error;
    if (std::filesystem::is_regular_file(candidate, error) &&
        access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return std::nullopt;
}

struct ProcessResult {
  int exitStatus = -1;  // -1 when it could not be started or did not exit normally
  std::string errorOutput;
};

// Runs the program with its standard output discarded and its standard error collected.
ProcessResult run(const std::filesystem::path& program, const std::vector<std::string>& args) {
  ProcessResult result;
  int pipeEnds[2];
  if (pipe(pipeEnds) != 0) {
    result.errorOutput = std::strerror(errno);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipeEnds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipeEnds[0]);
  posix_spawn_file_actions_addclose(&actions, pipeEnds[1]);

  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& arg : args)
    argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t child = 0;
  const int spawnError =
      posix_spawn(&child, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipeEnds[1]);
  if (spawnError != 0) {
    close(pipeEnds[0]);
    result.errorOutput = std::strerror(spawnError);
    return result;
  }
  char buffer[4096];
  for (;;) {
    const ssize_t count = read(pipeEnds[0], buffer, sizeof buffer);
    if (count > 0) {
      result.errorOutput.append(buffer, static_cast<std::size_t>(count));
    } else if (count == 0 || errno != EINTR) {
      break;
    }
  }
  close(pipeEnds[0]);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status))
    result.exitStatus = WEXITSTATUS(status);
  return result;
}

// The last few non-empty lines joined by " / ": enough to say why without a whole log.
std::string lastLines(const std::string& text, std::size_t count) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  std::string line;
  while (std::getline(stream, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos)
      lines.push_back(line);
  }
  std::string joined;
  for (std::size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i) {
    joined += (joined.empty() ? "" : " / ") + lines[i];
  }
  return joined;
}

}  // namespace

bool ffmpegAvailable() {
  return findFfmpeg().has_value();
}

VideoResult encodeVideo(const std::filesystem::path& directory, const std::string& pattern,
                        double fps, const std::filesystem::path& output) {
  VideoResult result;
  const std::optional<std::filesystem::path> ffmpeg = findFfmpeg();
  if (!ffmpeg) {
    result.message = "ffmpeg is not installed (not on PATH): no video written";
    return result;
  }
  std::ostringstream rate;
  rate.precision(9);
  rate << fps;
  const std::vector<std::string> common = {
      "-y", "-loglevel", "error", "-framerate", rate.str(), "-start_number", "1", "-i",
      (directory / pattern).string(),
      // yuv420p stores colour at half resolution, so both sides must be even.
      "-vf", "crop=trunc(iw/2)*2:trunc(ih/2)*2", "-pix_fmt", "yuv420p"};
  struct Codec {
    const char* name;
    std::vector<std::string> options;
  };
  const Codec codecs[] = {{"libx264", {"-c:v", "libx264", "-crf", "18"}},
                          {"mpeg4", {"-c:v", "mpeg4", "-q:v", "3"}}};
  std::string failures;
  for (const Codec& codec : codecs) {
    std::vector<std::string> args = common;
    args.insert(args.end(), codec.options.begin(), codec.options.end());
    args.push_back(output.string());
    const ProcessResult process = run(*ffmpeg, args);
    if (process.exitStatus == 0) {
      result.encoded = true;
      result.message = "wrote " + output.string() + " (" + codec.name + ")";
      return result;
    }
    failures += std::string(failures.empty() ? "" : "; ") + codec.name + ": " +
                (process.exitStatus < 0 ? "could not run ffmpeg " : "") +
                lastLines(process.errorOutput, 3);
  }
  result.message = "ffmpeg could not write " + output.string() + " (" + failures + ")";
  return result;
}

}  // namespace largesteps::engine::render
