#include "json_reader.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "largesteps/engine/scene_file.h"

namespace largesteps::engine::json {
namespace {

constexpr std::size_t kShortValue = 48;  // characters of a value shown in a message

std::string numberText(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string withUnit(std::string text, std::string_view unit) {
  if (!unit.empty()) text += " (" + std::string(unit) + ")";
  return text;
}

std::string childPath(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string quotedList(const std::vector<std::string_view>& names) {
  std::string text;
  for (std::size_t k = 0; k < names.size(); ++k) {
    text += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ");
    text += '"';
    text += names[k];
    text += '"';
  }
  return text;
}

}  // namespace

bool Range::contains(double value) const {
  if (!std::isfinite(value)) return false;
  if (excludeMin ? !(value > min) : !(value >= min)) return false;
  return excludeMax ? value < max : value <= max;
}

std::string Range::describe() const {
  const bool low = std::isfinite(min), high = std::isfinite(max);
  std::string text = "a number";
  if (low && high) {
    text += " in " + std::string(excludeMin ? "(" : "[") + numberText(min) + ", " +
            numberText(max) + (excludeMax ? ")" : "]");
  } else if (low) {
    text += std::string(excludeMin ? " > " : " >= ") + numberText(min);
  } else if (high) {
    text += std::string(excludeMax ? " < " : " <= ") + numberText(max);
  }
  return withUnit(text, unit);
}

std::string describe(const nlohmann::json& json) {
  // Invalid UTF-8 cannot come from nlohmann's parser, but a message must never throw.
  const std::string text = json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() <= kShortValue) return text;
  if (json.is_object()) return "an object";
  if (json.is_array()) return "an array of " + std::to_string(json.size()) + " values";
  return text.substr(0, kShortValue) + "...";
}

void Value::fail(const std::string& expected) const { fail(expected, describe(*json_)); }

void Value::fail(const std::string& expected, const std::string& got) const {
  throw SceneFileError(*file_, path_, expected, got);
}

double Value::number(const Range& range) const {
  if (!json_->is_number()) fail(range.describe());
  const double value = json_->get<double>();
  if (!range.contains(value)) fail(range.describe());
  return value;
}

int Value::integer(int min, int max) const {
  const std::string expected =
      "an integer in " + std::to_string(min) + ".." + std::to_string(max);
  if (!json_->is_number()) fail(expected);
  const double value = json_->get<double>();
  if (!(value >= min && value <= max) || value != std::floor(value)) fail(expected);
  return static_cast<int>(value);
}

bool Value::boolean() const {
  if (!json_->is_boolean()) fail("true or false");
  return json_->get<bool>();
}

std::string Value::string() const {
  if (!json_->is_string() || json_->get_ref<const std::string&>().empty())
    fail("a string that is not empty");
  return json_->get<std::string>();
}

int Value::choice(const std::vector<std::string_view>& names) const {
  const std::string expected = "one of " + quotedList(names);
  if (!json_->is_string()) fail(expected);
  const auto& text = json_->get_ref<const std::string&>();
  const auto found = std::find(names.begin(), names.end(), text);
  if (found == names.end()) fail(expected);
  return static_cast<int>(found - names.begin());
}

cloth::Vector3 Value::vector3(std::string_view unit) const {
  const std::string expected = withUnit("an array of 3 numbers", unit);
  if (!json_->is_array() || json_->size() != 3) fail(expected);
  cloth::Vector3 v;
  for (int k = 0; k < 3; ++k) {
    const nlohmann::json& element = (*json_)[static_cast<std::size_t>(k)];
    if (!element.is_number()) fail(expected);
    v[k] = element.get<double>();
  }
  if (!v.allFinite()) fail(expected);
  return v;
}

cloth::Vector3 Value::direction() const {
  const cloth::Vector3 v = vector3({});
  if (!(v.norm() > 0.0)) fail("an array of 3 numbers, not all zero (a direction)");
  return v;
}

cloth::Vector3 Value::colour() const {
  const std::string expected = "an array of 3 numbers in [0, 1] (linear red, green, blue)";
  if (!json_->is_array() || json_->size() != 3) fail(expected);
  const cloth::Vector3 v = vector3({});
  if (!(v.minCoeff() >= 0.0 && v.maxCoeff() <= 1.0)) fail(expected);
  return v;
}

std::vector<Value> Value::elements(std::string_view what) const {
  if (!json_->is_array()) fail("an array of " + std::string(what));
  std::vector<Value> values;
  for (std::size_t k = 0; k < json_->size(); ++k)
    values.emplace_back((*json_)[k], path_ + "[" + std::to_string(k) + "]", *file_);
  return values;
}

Object::Object(const Value& value) : value_(value) {
  if (!value.json().is_object()) value.fail("an object ({...})");
}

bool Object::has(std::string_view key) const { return value_.json().contains(key); }

std::optional<Value> Object::get(std::string_view key) {
  known_.emplace_back(key);
  const auto found = value_.json().find(key);
  if (found == value_.json().end()) return std::nullopt;
  return Value(*found, childPath(path(), key), value_.file());
}

Value Object::required(std::string_view key, const std::string& expected) {
  if (std::optional<Value> found = get(key)) return *found;
  throw SceneFileError(value_.file(), childPath(path(), key), expected, "nothing (it is required)");
}

double Object::number(std::string_view key, double fallback, const Range& range) {
  const std::optional<Value> found = get(key);
  return found ? found->number(range) : fallback;
}

int Object::integer(std::string_view key, int fallback, int min, int max) {
  const std::optional<Value> found = get(key);
  return found ? found->integer(min, max) : fallback;
}

bool Object::boolean(std::string_view key, bool fallback) {
  const std::optional<Value> found = get(key);
  return found ? found->boolean() : fallback;
}

std::string Object::string(std::string_view key, const std::string& fallback) {
  const std::optional<Value> found = get(key);
  return found ? found->string() : fallback;
}

int Object::choice(std::string_view key, int fallback, const std::vector<std::string_view>& names) {
  const std::optional<Value> found = get(key);
  return found ? found->choice(names) : fallback;
}

cloth::Vector3 Object::vector3(std::string_view key, const cloth::Vector3& fallback,
                               std::string_view unit) {
  const std::optional<Value> found = get(key);
  return found ? found->vector3(unit) : fallback;
}

cloth::Vector3 Object::direction(std::string_view key, const cloth::Vector3& fallback) {
  const std::optional<Value> found = get(key);
  return found ? found->direction() : fallback;
}

cloth::Vector3 Object::colour(std::string_view key, const cloth::Vector3& fallback) {
  const std::optional<Value> found = get(key);
  return found ? found->colour() : fallback;
}

void Object::finish() const {
  std::vector<std::string> known = known_;
  std::sort(known.begin(), known.end());
  known.erase(std::unique(known.begin(), known.end()), known.end());
  for (const auto& [key, value] : value_.json().items()) {
    if (key == "comment") {
      if (!value.is_string())
        Value(value, childPath(path(), key), value_.file()).fail("a string (a comment)");
      continue;
    }
    if (std::binary_search(known.begin(), known.end(), key)) continue;
    std::string list;
    for (const std::string& name : known) list += (list.empty() ? "" : ", ") + name;
    throw SceneFileError(value_.file(), childPath(path(), key),
                         known.empty() ? "no keys here" : "one of the keys " + list,
                         "an unknown key");
  }
}

}  // namespace largesteps::engine::json
