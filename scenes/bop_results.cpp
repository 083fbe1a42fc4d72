#include "scenes/bop_results.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cad/file_io.h"
#include "scenes/json_reader.h"

namespace palletlab::scenes {
namespace {

constexpr const char* kHeader = "scene_id,im_id,obj_id,score,R,t,time";
constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;
// Largest |R Rᵀ − I| (Frobenius) of a results R: 1e-3 admits R rounded to 4 decimals.

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    fields.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return fields;
    start = end + 1;
  }
}

class LineParser {
 public:
  LineParser(const std::string& source, int line) : source_(source), line_(line) {}

  [[noreturn]] void Fail(const std::string& reason) const {
    throw std::runtime_error(source_ + ":" + std::to_string(line_) + ": " + reason);
  }

  double ParseDouble(std::string_view field, const char* column) const {
    double value = 0.0;
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (field.empty() || error != std::errc() || end != field.data() + field.size() ||
        !std::isfinite(value)) {
      Fail(std::string(column) + ": '" + std::string(field) + "' is not a finite number");
    }
    return value;
  }

  int ParseId(std::string_view field, const char* column) const {
    int value = 0;
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (field.empty() || error != std::errc() || end != field.data() + field.size() || value < 0) {
      Fail(std::string(column) + ": '" + std::string(field) + "' is not a non-negative integer");
    }
    return value;
  }

  // `count` space-separated numbers.
  std::vector<double> ParseNumbers(std::string_view field, size_t count, const char* column) const {
    std::vector<double> values;
    for (std::string_view token : Split(field, ' ')) {
      if (!token.empty()) values.push_back(ParseDouble(token, column));
    }
    if (values.size() != count) {
      Fail(std::string(column) + ": expected " + std::to_string(count) +
           " space-separated numbers, got " + std::to_string(values.size()));
    }
    return values;
  }

 private:
  const std::string& source_;
  int line_;
};

}  // namespace

std::string ResultsToCsv(const std::vector<BopResult>& results) {
  // Built by appends: GCC 12 warns falsely (-Wrestrict) on chains of std::string operator+.
  std::string text(kHeader);
  text.push_back('\n');
  for (const BopResult& r : results) {
    text.append(std::to_string(r.scene_id)).push_back(',');
    text.append(std::to_string(r.im_id)).push_back(',');
    text.append(std::to_string(r.obj_id)).push_back(',');
    text.append(Number(r.score)).push_back(',');
    for (int i = 0; i < 9; ++i) {
      if (i > 0) text.push_back(' ');
      text.append(Number(r.cam_R_m2c(i / 3, i % 3)));
    }
    text.push_back(',');
    for (int i = 0; i < 3; ++i) {
      if (i > 0) text.push_back(' ');
      text.append(Number(r.cam_t_m2c_mm[i]));
    }
    text.push_back(',');
    text.append(Number(r.time_s)).push_back('\n');
  }
  return text;
}

std::vector<BopResult> ResultsFromCsv(const std::string& text, const std::string& source) {
  std::vector<BopResult> results;
  std::vector<std::string_view> lines = Split(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();  // the final newline
  for (size_t index = 0; index < lines.size(); ++index) {
    std::string_view line = lines[index];
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const LineParser parser(source, static_cast<int>(index + 1));
    if (index == 0) {
      if (line != kHeader) parser.Fail("expected the header '" + std::string(kHeader) + "'");
      continue;
    }
    const std::vector<std::string_view> fields = Split(line, ',');
    if (fields.size() != 7) {
      parser.Fail("expected 7 comma-separated columns, got " + std::to_string(fields.size()));
    }
    BopResult r;
    r.scene_id = parser.ParseId(fields[0], "scene_id");
    r.im_id = parser.ParseId(fields[1], "im_id");
    r.obj_id = parser.ParseId(fields[2], "obj_id");
    r.score = parser.ParseDouble(fields[3], "score");
    const std::vector<double> rotation = parser.ParseNumbers(fields[4], 9, "R");
    for (int i = 0; i < 9; ++i) r.cam_R_m2c(i / 3, i % 3) = rotation[i];
    // A rotation, to the rounding of a text file: other methods write R with 6 or so digits,
    // and the pose errors mean nothing for a matrix that scales or mirrors.
    const std::string problem = RotationProblem(r.cam_R_m2c, kTextRotationTolerance);
    if (!problem.empty()) parser.Fail("R: " + problem);
    const std::vector<double> translation = parser.ParseNumbers(fields[5], 3, "t");
    for (int i = 0; i < 3; ++i) r.cam_t_m2c_mm[i] = translation[i];
    r.time_s = parser.ParseDouble(fields[6], "time");
    results.push_back(r);
  }
  if (lines.empty()) LineParser(source, 1).Fail("empty file (no header)");
  return results;
}

void WriteResultsCsv(const std::vector<BopResult>& results, const std::filesystem::path& file) {
  cad::WriteFileAtomically(file, ResultsToCsv(results));
}

std::vector<BopResult> ReadResultsCsv(const std::filesystem::path& file) {
  return ResultsFromCsv(cad::ReadFileCapped(file, kMaxCsvBytes), file.string());
}

std::ostream& operator<<(std::ostream& os, const BopResult& r) {
  const Eigen::IOFormat flat(Eigen::FullPrecision, Eigen::DontAlignCols, " ", " ");
  return os << "BopResult(scene_id=" << r.scene_id << ", im_id=" << r.im_id
            << ", obj_id=" << r.obj_id << ", score=" << r.score
            << ", R=" << r.cam_R_m2c.format(flat) << ", t=" << r.cam_t_m2c_mm.transpose()
            << ", time_s=" << r.time_s << ")";
}

}  // namespace palletlab::scenes
