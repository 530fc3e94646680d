#pragma once
// Where the scene-file tests find their data, and a scratch folder for the files they write.

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace largesteps::testing {

inline std::filesystem::path sourceFolder() { return LARGESTEPS_SOURCE_DIR; }
inline std::filesystem::path dataFolder() { return sourceFolder() / "tests" / "data" / "scenes"; }

// A fresh folder under the system's temporary folder, removed with everything in it at the end.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("largesteps-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Writes `text` to `name` in the folder and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const std::filesystem::path file = path_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace largesteps::testing
