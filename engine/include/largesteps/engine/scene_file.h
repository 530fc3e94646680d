#pragma once
// Scene files: JSON (nlohmann-json) in the format of docs/scene_format.md, read into a
// SceneDescription and checked completely before anything is built, so that a bad file stops
// a run before a frame is simulated or a file written.

#include <filesystem>
#include <stdexcept>
#include <string>

#include "largesteps/engine/scene_description.h"

namespace largesteps::engine {

// What is wrong with a scene file, and where. what() reads
//   FILE: KEY.PATH: expected WHAT, got WHAT      (a key, e.g. cloths[0].material.stretch)
//   FILE:LINE:COLUMN: expected WHAT, got WHAT    (JSON syntax)
// A program reading scene files exits with status 2 on it.
class SceneFileError : public std::runtime_error {
 public:
  SceneFileError(std::filesystem::path file, std::string keyPath, std::string expected,
                 std::string got);
  SceneFileError(std::filesystem::path file, int line, int column, std::string expected,
                 std::string got);

  const std::filesystem::path& file() const { return file_; }
  const std::string& keyPath() const { return keyPath_; }  // empty for a syntax error
  int line() const { return line_; }                       // 0 unless a syntax error
  int column() const { return column_; }
  const std::string& expected() const { return expected_; }
  const std::string& got() const { return got_; }

 private:
  std::filesystem::path file_;
  std::string keyPath_;
  int line_ = 0, column_ = 0;
  std::string expected_, got_;
};

// Reads and checks a scene file, with the OBJ files it names (read into the description).
// Relative OBJ paths are looked up in the scene file's folder, then in the `assets/` folder of
// that folder and of each folder above it, nearest first. Throws SceneFileError for an unknown
// key, a wrong type, a value out of range, a missing or unreadable file, a JSON syntax error,
// an OBJ mesh a cloth cannot be made of, and a particle selection outside its cloth.
SceneDescription loadSceneFile(const std::filesystem::path& file);

}  // namespace largesteps::engine
