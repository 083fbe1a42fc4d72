// Strict reading of palletlab's JSON files (scene specs, dataset specs, dataset metadata): every
// key of an object must be known, every value of the expected type, and every error names the
// file, the JSON path (RFC 6901 pointer) and what was expected. Missing keys keep the defaults
// of the struct being filled (STYLE.md: no silent defaults for typos, no `..._WITH_DEFAULT`).
// Internal to scenes/: the only layer that sees nlohmann_json.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace palletlab::scenes {

// Where a JSON value sits: the file it came from and its path inside it.
struct JsonLocation {
  std::string file;  // shown in messages, e.g. "scene.json" or "<built-in thesis_protocol>"
  std::string path;  // RFC 6901 pointer, "" for the root

  JsonLocation Child(const std::string& key) const;
  JsonLocation Child(size_t index) const;
  std::string Describe() const;  // "file: /parts/2/yaw_deg" ("file: top level" for the root)
};

// Throws std::runtime_error "<file>: <path>: <message>".
[[noreturn]] void ThrowJsonError(const JsonLocation& at, const std::string& message);

// Name of a JSON value's type for messages: "a number", "a string", ...
std::string JsonTypeName(const nlohmann::json& value);

// Parses `text` as JSON; a syntax error names the file and byte offset.
nlohmann::json ParseJsonText(const std::string& text, const std::string& file);

// Typed conversions; each throws with the location when the value has the wrong type or range.
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, double& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, int& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, std::uint64_t& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, bool& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, std::string& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Vector2d& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Vector3d& out);
void ReadJsonValue(const nlohmann::json& value,
                   const JsonLocation& at,
                   Eigen::Matrix3d& out);  // 9 numbers, row-major
// The tolerance of RotationProblem for rotations read from text written by other tools: BOP
// datasets and other methods' results store R with 6 to 8 digits.
inline constexpr double kTextRotationTolerance = 1e-3;
// Throws at `at` unless `r` is a rotation: |R Rᵀ − I| (Frobenius) ≤ `tolerance` and det R > 0.
void RequireRotation(const Eigen::Matrix3d& r, double tolerance, const JsonLocation& at);
// What is wrong with `r` as a rotation (|R Rᵀ − I| > `tolerance`, or det R ≤ 0, with both
// figures), or "" when nothing; for readers of other formats (scenes/bop_results.h).
std::string RotationProblem(const Eigen::Matrix3d& r, double tolerance);

// {"R": [9 numbers, row-major], "t": [3 numbers, mm]}; R must be a rotation within 1e-6.
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Isometry3d& out);
void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, std::vector<double>& out);
void ReadJsonValue(const nlohmann::json& value,
                   const JsonLocation& at,
                   std::vector<std::string>& out);

nlohmann::json ToJson(const Eigen::Vector2d& v);
nlohmann::json ToJson(const Eigen::Vector3d& v);
nlohmann::json ToJson(const Eigen::Matrix3d& m);  // row-major
nlohmann::json ToJson(const Eigen::Isometry3d& pose);

// Reads the members of one JSON object, refusing unknown keys when Finish() is called.
class JsonObjectReader {
 public:
  // Throws when `object` is not a JSON object.
  JsonObjectReader(const nlohmann::json& object, JsonLocation at);

  // Reads `key` into `out` when present; leaves the default otherwise.
  template <typename T>
  JsonObjectReader& Optional(const std::string& key, T& out) {
    if (const nlohmann::json* value = Find(key)) ReadJsonValue(*value, at_.Child(key), out);
    return *this;
  }
  // Reads `key` into `out`; throws when it is missing.
  template <typename T>
  JsonObjectReader& Required(const std::string& key, T& out) {
    ReadJsonValue(Get(key), at_.Child(key), out);
    return *this;
  }
  // Reads an array at `key` (when present), element by element, with `read_element`.
  template <typename T>
  JsonObjectReader& OptionalArray(
      const std::string& key,
      std::vector<T>& out,
      const std::function<T(const nlohmann::json&, const JsonLocation&)>& read_element) {
    const nlohmann::json* value = Find(key);
    if (value == nullptr) return *this;
    const JsonLocation at = at_.Child(key);
    if (!value->is_array()) ThrowJsonError(at, "expected an array, got " + JsonTypeName(*value));
    out.clear();
    for (size_t i = 0; i < value->size(); ++i)
      out.push_back(read_element((*value)[i], at.Child(i)));
    return *this;
  }
  // Reads a string at `key` that must be one of `allowed`.
  JsonObjectReader& OptionalChoice(const std::string& key,
                                   std::string& out,
                                   const std::vector<std::string>& allowed);

  // The raw value at `key`, marking it as read; nullptr when absent.
  const nlohmann::json* Find(const std::string& key);
  // The raw value at `key`, marking it as read; throws when absent.
  const nlohmann::json& Get(const std::string& key);
  bool Has(const std::string& key) const { return object_.contains(key); }
  const JsonLocation& At() const { return at_; }

  // Throws naming the first key that no Optional/Required/Find call asked for.
  void Finish() const;

 private:
  const nlohmann::json& object_;
  JsonLocation at_;
  std::set<std::string> read_;
};

}  // namespace palletlab::scenes
