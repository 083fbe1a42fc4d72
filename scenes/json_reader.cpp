#include "scenes/json_reader.h"

#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace palletlab::scenes {
namespace {

// RFC 6901 escaping of one reference token.
std::string EscapePointerToken(const std::string& key) {
  std::string out;
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

double ReadNumber(const nlohmann::json& value, const JsonLocation& at) {
  if (!value.is_number()) ThrowJsonError(at, "expected a number, got " + JsonTypeName(value));
  const double number = value.get<double>();
  if (!std::isfinite(number)) ThrowJsonError(at, "expected a finite number");
  return number;
}

void ReadFixedArray(const nlohmann::json& value, const JsonLocation& at, double* out, size_t n) {
  if (!value.is_array() || value.size() != n) {
    ThrowJsonError(at,
                   "expected an array of " + std::to_string(n) + " numbers, got " +
                       (value.is_array() ? "an array of " + std::to_string(value.size())
                                         : JsonTypeName(value)));
  }
  for (size_t i = 0; i < n; ++i) out[i] = ReadNumber(value[i], at.Child(i));
}

}  // namespace

JsonLocation JsonLocation::Child(const std::string& key) const {
  return {file, path + "/" + EscapePointerToken(key)};
}

JsonLocation JsonLocation::Child(size_t index) const {
  return {file, path + "/" + std::to_string(index)};
}

std::string JsonLocation::Describe() const {
  return file + ": " + (path.empty() ? std::string("top level") : path);
}

void ThrowJsonError(const JsonLocation& at, const std::string& message) {
  throw std::runtime_error(at.Describe() + ": " + message);
}

std::string JsonTypeName(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return "an integer";
    case nlohmann::json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& file) {
  // A key given twice in one object: nlohmann keeps the last value without a word, so a pasted
  // block would silently win over the one above it. The callback sees every key as it is read;
  // the stack holds each open object's keys (nothing for an open array) and its path.
  struct Open {
    std::optional<std::set<std::string>> keys;  // nothing for an array
    std::string path;
  };
  std::vector<Open> open;
  std::string last_key;
  const auto callback = [&](int /*depth*/,
                            nlohmann::json::parse_event_t event,
                            nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    const std::string parent = open.empty() ? "" : open.back().path;
    const std::string here =
        open.empty() ? "" : parent + "/" + (open.back().keys ? EscapePointerToken(last_key) : "*");
    switch (event) {
      case Event::object_start:
        open.push_back({std::set<std::string>(), here});
        break;
      case Event::array_start:
        open.push_back({std::nullopt, here});
        break;
      case Event::object_end:
      case Event::array_end:
        open.pop_back();
        break;
      case Event::key:
        last_key = parsed.get<std::string>();
        if (!open.back().keys->insert(last_key).second) {
          throw std::runtime_error(file + ": " + (parent.empty() ? "/" : parent) + ": the key '" +
                                   last_key + "' is given twice");
        }
        break;
      case Event::value:
        break;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, callback);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(file + ": not valid JSON (byte " + std::to_string(e.byte) +
                             "): " + e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    throw std::runtime_error(file + ": a number out of range: " + e.what());
  }
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, double& out) {
  out = ReadNumber(value, at);
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, int& out) {
  if (!value.is_number_integer()) {
    ThrowJsonError(at, "expected an integer, got " + JsonTypeName(value));
  }
  const auto number = value.get<std::int64_t>();
  if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max()) {
    ThrowJsonError(at, "integer out of range");
  }
  out = static_cast<int>(number);
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, std::uint64_t& out) {
  if (!value.is_number_unsigned()) {
    ThrowJsonError(at, "expected a non-negative integer, got " + JsonTypeName(value));
  }
  out = value.get<std::uint64_t>();
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, bool& out) {
  if (!value.is_boolean()) ThrowJsonError(at, "expected true or false, got " + JsonTypeName(value));
  out = value.get<bool>();
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, std::string& out) {
  if (!value.is_string()) ThrowJsonError(at, "expected a string, got " + JsonTypeName(value));
  out = value.get<std::string>();
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Vector2d& out) {
  ReadFixedArray(value, at, out.data(), 2);
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Vector3d& out) {
  ReadFixedArray(value, at, out.data(), 3);
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Matrix3d& out) {
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> row_major;
  ReadFixedArray(value, at, row_major.data(), 9);
  out = row_major;
}

std::string RotationProblem(const Eigen::Matrix3d& r, double tolerance) {
  const double orthogonality = (r * r.transpose() - Eigen::Matrix3d::Identity()).norm();
  const double det = r.determinant();
  if (orthogonality <= tolerance && det > 0.0) return "";
  std::ostringstream message;
  message << "not a rotation matrix (|R Rᵀ − I| = " << orthogonality << ", det " << det << ")";
  return message.str();
}

void RequireRotation(const Eigen::Matrix3d& r, double tolerance, const JsonLocation& at) {
  const std::string problem = RotationProblem(r, tolerance);
  if (!problem.empty()) ThrowJsonError(at, problem);
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, Eigen::Isometry3d& out) {
  JsonObjectReader reader(value, at);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  reader.Required("R", rotation).Required("t", translation).Finish();
  RequireRotation(rotation, 1e-6, at.Child("R"));
  out = Eigen::Isometry3d::Identity();
  out.linear() = rotation;
  out.translation() = translation;
}

void ReadJsonValue(const nlohmann::json& value, const JsonLocation& at, std::vector<double>& out) {
  if (!value.is_array())
    ThrowJsonError(at, "expected an array of numbers, got " + JsonTypeName(value));
  out.clear();
  for (size_t i = 0; i < value.size(); ++i) out.push_back(ReadNumber(value[i], at.Child(i)));
}

void ReadJsonValue(const nlohmann::json& value,
                   const JsonLocation& at,
                   std::vector<std::string>& out) {
  if (!value.is_array())
    ThrowJsonError(at, "expected an array of strings, got " + JsonTypeName(value));
  out.clear();
  for (size_t i = 0; i < value.size(); ++i) {
    std::string element;
    ReadJsonValue(value[i], at.Child(i), element);
    out.push_back(element);
  }
}

nlohmann::json ToJson(const Eigen::Vector2d& v) { return nlohmann::json::array({v.x(), v.y()}); }

nlohmann::json ToJson(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

nlohmann::json ToJson(const Eigen::Matrix3d& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.push_back(m(r, c));
  }
  return out;
}

nlohmann::json ToJson(const Eigen::Isometry3d& pose) {
  return {{"R", ToJson(Eigen::Matrix3d(pose.linear()))},
          {"t", ToJson(Eigen::Vector3d(pose.translation()))}};
}

JsonObjectReader::JsonObjectReader(const nlohmann::json& object, JsonLocation at)
    : object_(object), at_(std::move(at)) {
  if (!object_.is_object()) ThrowJsonError(at_, "expected an object, got " + JsonTypeName(object_));
}

JsonObjectReader& JsonObjectReader::OptionalChoice(const std::string& key,
                                                   std::string& out,
                                                   const std::vector<std::string>& allowed) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) return *this;
  std::string choice;
  ReadJsonValue(*value, at_.Child(key), choice);
  std::string list;
  for (const std::string& a : allowed) {
    if (a == choice) {
      out = choice;
      return *this;
    }
    list += (list.empty() ? "" : ", ") + a;
  }
  ThrowJsonError(at_.Child(key), "unknown value '" + choice + "' (expected one of: " + list + ")");
}

const nlohmann::json* JsonObjectReader::Find(const std::string& key) {
  read_.insert(key);
  const auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

const nlohmann::json& JsonObjectReader::Get(const std::string& key) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) ThrowJsonError(at_, "missing required key '" + key + "'");
  return *value;
}

void JsonObjectReader::Finish() const {
  for (const auto& [key, value] : object_.items()) {
    if (read_.contains(key)) continue;
    std::string known;
    for (const std::string& k : read_) known += (known.empty() ? "" : ", ") + k;
    ThrowJsonError(at_.Child(key), "unknown key '" + key + "' (known keys here: " + known + ")");
  }
}

}  // namespace palletlab::scenes
