#pragma once
// A typed reader of the JSON of a scene file that knows where it is: every value carries its
// key path (cloths[0].material.stretch), every failure throws SceneFileError with that path,
// what was expected and what the file had, and an object remembers the keys it was asked for
// so that the ones nobody asked for are reported as unknown.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::engine::json {

// The numbers a key accepts, with its unit for the message ("a number > 0 (N/m)").
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool excludeMin = false, excludeMax = false;
  std::string_view unit;  // empty: dimensionless

  static Range any(std::string_view unit = {}) { return Range{.unit = unit}; }
  static Range positive(std::string_view unit = {}) {
    return Range{.min = 0.0, .excludeMin = true, .unit = unit};
  }
  static Range nonNegative(std::string_view unit = {}) { return Range{.min = 0.0, .unit = unit}; }
  static Range between(double min, double max, std::string_view unit = {}) {
    return Range{.min = min, .max = max, .unit = unit};
  }
  bool contains(double value) const;
  std::string describe() const;
};

// One value of the file at its key path.
class Value {
 public:
  Value(const nlohmann::json& json, std::string path, const std::filesystem::path& file)
      : json_(&json), path_(std::move(path)), file_(&file) {}

  const nlohmann::json& json() const { return *json_; }
  const std::string& path() const { return path_; }
  const std::filesystem::path& file() const { return *file_; }

  // Throws SceneFileError at this path; `got` defaults to a short rendering of the value.
  [[noreturn]] void fail(const std::string& expected) const;
  [[noreturn]] void fail(const std::string& expected, const std::string& got) const;

  double number(const Range& range) const;
  int integer(int min, int max) const;
  bool boolean() const;
  std::string string() const;  // not empty
  // The index of the value among `names` (a string).
  int choice(const std::vector<std::string_view>& names) const;
  cloth::Vector3 vector3(std::string_view unit) const;
  cloth::Vector3 direction() const;  // any length but zero
  cloth::Vector3 colour() const;     // each in 0..1
  // The elements of an array (`what` says what each is, for the message).
  std::vector<Value> elements(std::string_view what) const;

 private:
  const nlohmann::json* json_;
  std::string path_;
  const std::filesystem::path* file_;
};

// A short rendering of a JSON value for messages: the value itself when short, else its kind.
std::string describe(const nlohmann::json& json);

// An object whose keys are read by name; finish() reports the keys nobody read. Every object
// may also hold a "comment" string, which is ignored.
class Object {
 public:
  explicit Object(const Value& value);  // throws unless the value is an object

  const Value& value() const { return value_; }
  const std::string& path() const { return value_.path(); }
  bool has(std::string_view key) const;
  // The value of `key` (remembered as known), or nothing when the object lacks it.
  std::optional<Value> get(std::string_view key);
  Value required(std::string_view key, const std::string& expected);

  double number(std::string_view key, double fallback, const Range& range);
  int integer(std::string_view key, int fallback, int min, int max);
  bool boolean(std::string_view key, bool fallback);
  std::string string(std::string_view key, const std::string& fallback);
  int choice(std::string_view key, int fallback, const std::vector<std::string_view>& names);
  cloth::Vector3 vector3(std::string_view key, const cloth::Vector3& fallback,
                         std::string_view unit);
  cloth::Vector3 direction(std::string_view key, const cloth::Vector3& fallback);
  cloth::Vector3 colour(std::string_view key, const cloth::Vector3& fallback);

  // Throws for the first key (in sorted order) that was not asked for, naming the known ones.
  void finish() const;

 private:
  Value value_;
  std::vector<std::string> known_;
};

}  // namespace largesteps::engine::json
