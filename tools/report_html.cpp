#include "tools/report_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "scenes/image_png.h"
#include "scenes/pinhole_camera.h"

namespace palletlab::tools {
namespace {

std::string Percent(double fraction) {
  return std::isfinite(fraction) ? fmt::format("{:.1f} %", 100.0 * fraction) : "–";
}

std::string Number(double value, int decimals = 2) {
  return std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : "–";
}

// A sortable value for a table cell (NaN sorts last as a huge number).
std::string SortKey(double value) {
  return std::isfinite(value) ? fmt::format("{:.9g}", value) : "1e300";
}

const char* kStyle = R"(
body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1400px}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#eee;cursor:pointer}td.name,th.name{text-align:left}
td.diag{background:#cfc}td.off{background:#fcc}td.none{background:#eee}
.cards{display:flex;flex-wrap:wrap;gap:.8em}
.card{border:1px solid #ccc;border-radius:4px;padding:.4em .8em;min-width:9em}
.card b{display:block;font-size:1.4em}
.charts{display:flex;flex-wrap:wrap;gap:1em}
.frame{border:1px solid #ccc;margin:.6em 0;padding:.4em}
.frame svg{margin-right:.4em;background:#000}
.legend span{margin-right:1em}
#script-errors{color:#b00}
)";

// Table sorting by clicking a header (the only script); errors go into #script-errors.
const char* kScript = R"(
window.onerror = function (message, source, line) {
  document.getElementById('script-errors').textContent += message + ' (line ' + line + ')\n';
};
function sortTable(th) {
  var table = th.closest('table'), body = table.tBodies[0];
  var column = Array.prototype.indexOf.call(th.parentNode.children, th);
  var ascending = th.getAttribute('data-ascending') !== 'true';
  th.setAttribute('data-ascending', ascending ? 'true' : 'false');
  var rows = Array.prototype.slice.call(body.rows);
  rows.sort(function (a, b) {
    var x = a.cells[column].getAttribute('data-sort'), y = b.cells[column].getAttribute('data-sort');
    var nx = parseFloat(x), ny = parseFloat(y), r;
    if (!isNaN(nx) && !isNaN(ny)) r = nx - ny; else r = String(x).localeCompare(String(y));
    return ascending ? r : -r;
  });
  rows.forEach(function (row) { body.appendChild(row); });
}
document.querySelectorAll('table.sortable th').forEach(function (th) {
  th.addEventListener('click', function () { sortTable(th); });
});
document.getElementById('script-status').textContent = 'ok';
)";

struct Series {
  std::string name;
  std::string colour;
  std::vector<double> x;
  std::vector<double> y;
};

// A line chart of recall (0..1) over thresholds, as inline SVG.
std::string RecallChart(const std::string& title,
                        const std::string& x_label,
                        const std::vector<Series>& series) {
  const double width = 360, height = 240, left = 46, right = 12, top = 24, bottom = 40;
  double x_max = 0;
  for (const Series& s : series) {
    for (double x : s.x) x_max = std::max(x_max, x);
  }
  if (!(x_max > 0)) x_max = 1;
  auto px = [&](double x) { return left + (width - left - right) * x / x_max; };
  auto py = [&](double y) { return top + (height - top - bottom) * (1.0 - y); };
  std::string svg = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
      "role='img'><title>{2}</title><text x='{3}' y='16' font-size='13'>{2}</text>",
      width,
      height,
      EscapeHtml(title),
      left);
  for (int k = 0; k <= 4; ++k) {
    const double y = k / 4.0;
    svg += fmt::format(
        "<line x1='{0}' x2='{1}' y1='{2:.1f}' y2='{2:.1f}' stroke='#ddd'/><text x='{3}' "
        "y='{4:.1f}' "
        "font-size='10' text-anchor='end'>{5:.2f}</text>",
        left,
        width - right,
        py(y),
        left - 4,
        py(y) + 3,
        y);
  }
  for (int k = 0; k <= 5; ++k) {
    const double x = x_max * k / 5.0;
    svg +=
        fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='10' text-anchor='middle'>{:.3g}</text>",
                    px(x),
                    height - bottom + 14,
                    x);
  }
  svg += fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='11' text-anchor='middle'>{}</text>",
                     (left + width - right) / 2,
                     height - 6,
                     EscapeHtml(x_label));
  double legend_y = top + 12;
  for (const Series& s : series) {
    std::string points;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.y[i])) points += fmt::format("{:.1f},{:.1f} ", px(s.x[i]), py(s.y[i]));
    }
    svg += fmt::format(
        "<polyline fill='none' stroke='{0}' stroke-width='2' points='{1}'/>"
        "<text x='{2:.1f}' y='{3:.1f}' font-size='10' fill='{0}'>{4}</text>",
        s.colour,
        points,
        width - right - 110,
        legend_y,
        EscapeHtml(s.name));
    legend_y += 12;
  }
  return svg + "</svg>";
}

// A histogram as inline SVG; values beyond the 95th percentile ×1.2 fall in the last bin.
std::string Histogram(const std::string& title,
                      const std::string& x_label,
                      const std::vector<double>& raw_values,
                      int bins) {
  std::vector<double> values;
  for (double v : raw_values) {
    if (std::isfinite(v)) values.push_back(v);
  }
  const double width = 360, height = 200, left = 40, right = 12, top = 24, bottom = 40;
  std::string svg = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
      "role='img'><title>{2}</title><text x='{3}' y='16' font-size='13'>{2} ({4} values)</text>",
      width,
      height,
      EscapeHtml(title),
      left,
      values.size());
  if (values.empty()) {
    return svg + fmt::format(
                     "<text x='{}' y='{}' font-size='12'>no values</text></svg>", left, height / 2);
  }
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  double x_max = sorted[static_cast<size_t>(0.95 * (sorted.size() - 1))] * 1.2;
  if (!(x_max > 0)) x_max = std::max(sorted.back(), 1e-9);
  std::vector<int> counts(bins, 0);
  for (double v : values) {
    const int bin = std::min(bins - 1, static_cast<int>(v / x_max * bins));
    ++counts[std::max(0, bin)];
  }
  const int count_max = *std::max_element(counts.begin(), counts.end());
  const double bar = (width - left - right) / bins;
  for (int b = 0; b < bins; ++b) {
    const double h = (height - top - bottom) * counts[b] / std::max(1, count_max);
    svg += fmt::format(
        "<rect x='{:.1f}' y='{:.1f}' width='{:.1f}' height='{:.1f}' fill='#4682b4'><title>{}"
        "</title></rect>",
        left + b * bar + 0.5,
        height - bottom - h,
        bar - 1,
        h,
        counts[b]);
  }
  svg += fmt::format(
      "<text x='{0}' y='{1:.1f}' font-size='10' text-anchor='end'>{2}</text>"
      "<text x='{0}' y='{3:.1f}' font-size='10' text-anchor='end'>0</text>",
      left - 4,
      top + 4,
      count_max,
      height - bottom);
  for (int k = 0; k <= 4; ++k) {
    svg += fmt::format(
        "<text x='{:.1f}' y='{:.1f}' font-size='10' text-anchor='middle'>{}{:.3g}</text>",
        left + (width - left - right) * k / 4.0,
        height - bottom + 14,
        k == 4 ? "≥" : "",
        x_max * k / 4.0);
  }
  svg += fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='11' text-anchor='middle'>{}</text>",
                     (left + width - right) / 2,
                     height - 6,
                     EscapeHtml(x_label));
  return svg + "</svg>";
}

std::string SummaryHeader(const std::string& first) {
  return "<thead><tr><th class='name'>" + first +
         "</th><th>targets</th><th>correct</th><th>incorrect</th><th>no detection</th>"
         "<th>% correct</th><th>AR</th><th>AR VSD</th><th>AR MSSD</th><th>AR MSPD</th>"
         "<th>MSSD &lt; 10 mm</th><th>median rot. (°)</th><th>median transl. "
         "(mm)</th></tr></thead>";
}

std::string SummaryRow(const std::string& name,
                       const sim::RecallSummary& s,
                       const sim::ScoringOptions& options) {
  double recall_10mm = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < options.mssd_thresholds_mm.size(); ++k) {
    if (std::abs(options.mssd_thresholds_mm[k] - 10.0) < 1e-9) recall_10mm = s.mssd_mm_recall[k];
  }
  const double correct = s.targets ? static_cast<double>(s.correct) / s.targets : std::nan("");
  std::string row =
      "<tr><td class='name' data-sort='" + EscapeHtml(name) + "'>" + EscapeHtml(name) + "</td>";
  auto cell = [&](double key, const std::string& text) {
    row += "<td data-sort='" + SortKey(key) + "'>" + text + "</td>";
  };
  cell(s.targets, std::to_string(s.targets));
  cell(s.correct, std::to_string(s.correct));
  cell(s.incorrect, std::to_string(s.incorrect));
  cell(s.no_detection, std::to_string(s.no_detection));
  cell(correct, Percent(correct));
  cell(s.ar, Number(s.ar, 3));
  cell(s.ar_vsd, Number(s.ar_vsd, 3));
  cell(s.ar_mssd, Number(s.ar_mssd, 3));
  cell(s.ar_mspd, Number(s.ar_mspd, 3));
  cell(recall_10mm, Percent(recall_10mm));
  cell(s.median_rotation_deg, Number(s.median_rotation_deg, 3));
  cell(s.median_translation_mm, Number(s.median_translation_mm, 3));
  return row + "</tr>";
}

Eigen::Isometry3d PoseOf(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& t_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = t_mm;
  return pose;
}

scenes::PinholeCamera CameraOfView(const scenes::PinholeCamera& rig_camera,
                                   const scenes::SceneCamera& view) {
  scenes::PinholeCamera camera = rig_camera;
  camera.intrinsics = {view.cam_K(0, 0), view.cam_K(1, 1), view.cam_K(0, 2), view.cam_K(1, 2)};
  camera.world_from_cam = PoseOf(view.cam_R_w2c, view.cam_t_w2c_mm).inverse();
  return camera;
}

// SVG path of the wireframe (non-seam edges, circles) at world_from_part, drawn with distortion.
std::string WireframePath(const cad::WireframeModel& wireframe,
                          const Eigen::Isometry3d& world_from_part,
                          const scenes::PinholeCamera& camera) {
  std::string path;
  auto polyline = [&](const std::vector<Eigen::Vector3d>& points_in_part) {
    bool pen_down = false;
    for (const Eigen::Vector3d& point : points_in_part) {
      const std::optional<Eigen::Vector2d> pixel = scenes::Project(camera, world_from_part * point);
      if (!pixel || !pixel->allFinite() || pixel->cwiseAbs().maxCoeff() > 1e5) {
        pen_down = false;
        continue;
      }
      path += fmt::format("{}{:.1f} {:.1f}", pen_down ? "L" : "M", pixel->x(), pixel->y());
      pen_down = true;
    }
  };
  for (const cad::WireframeEdge& edge : wireframe.edges) {
    if (edge.seam) continue;
    const Eigen::Vector3d& a = wireframe.vertices_mm[edge.start];
    const Eigen::Vector3d& b = wireframe.vertices_mm[edge.end];
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k <= 8; ++k) points.push_back(a + (b - a) * (k / 8.0));
    polyline(points);
  }
  for (const cad::Circle3d& circle : wireframe.circles) {
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k <= 48; ++k) {
      const double a = 2.0 * std::numbers::pi * k / 48.0;
      points.push_back(circle.centre_mm + circle.radius_mm * (std::cos(a) * u + std::sin(a) * v));
    }
    polyline(points);
  }
  return path;
}

// The crop (cx, cy, cw, ch) of the image, area-averaged down (OpenCV) when it is larger than
// `max_px` on a side (it is shown at that size; more pixels would only cost bytes).
scenes::GrayImage CroppedAndScaled(
    const scenes::GrayImage& image, int cx, int cy, int cw, int ch, int max_px) {
  const cv::Mat source(
      image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat region = source(cv::Rect(cx, cy, cw, ch));
  cv::Mat shown;
  const double scale = std::min(1.0, static_cast<double>(max_px) / std::max(cw, ch));
  if (scale < 1.0) {
    cv::resize(region, shown, cv::Size(), scale, scale, cv::INTER_AREA);
  } else {
    shown = region.clone();
  }
  scenes::GrayImage out = scenes::MakeImage<std::uint8_t>(shown.cols, shown.rows);
  for (int y = 0; y < shown.rows; ++y) {
    for (int x = 0; x < shown.cols; ++x) out.At(x, y) = shown.at<std::uint8_t>(y, x);
  }
  return out;
}

}  // namespace

void ReportHtmlOptions::Check() const {
  if (gallery_frames < 0)
    throw std::invalid_argument("ReportHtmlOptions::gallery_frames must be >= 0");
  if (histogram_bins < 1)
    throw std::invalid_argument("ReportHtmlOptions::histogram_bins must be >= 1");
  if (gallery_image_px < 16)
    throw std::invalid_argument("ReportHtmlOptions::gallery_image_px must be >= 16");
}

std::vector<std::string> ReportSectionIds() {
  return {"headline", "confusion", "recalls", "errors", "parts", "strata", "gallery", "timing"};
}

std::string Base64(const std::string& bytes) {
  // Hand-written: OpenCV's base64 is internal to its persistence code, and this is 15 lines.
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  if (i < bytes.size()) {
    unsigned n = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ReportHtml(const ReportHtmlOptions& options,
                       const sim::ScoreReport& report,
                       const std::vector<scenes::BopResult>& results,
                       const scenes::DatasetReader& dataset) {
  options.Check();
  const sim::ScoringOptions& scoring = report.options;
  const sim::RecallSummary& overall = report.overall;
  auto name_of = [&](int obj_id) {
    const auto it = report.part_names.find(obj_id);
    return it == report.part_names.end()
               ? (obj_id == 0 ? std::string("(no target)") : "obj " + std::to_string(obj_id))
               : it->second;
  };
  std::string html = "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>" +
                     EscapeHtml(options.title) + "</title><style>" + kStyle +
                     "</style></head><body>";
  html += "<pre id='script-errors'></pre><span id='script-status' hidden></span>";
  html += "<h1>" + EscapeHtml(options.title) + "</h1><p>Dataset <code>" +
          EscapeHtml(options.dataset_name) + "</code>, results <code>" +
          EscapeHtml(options.results_name) + "</code>: " + std::to_string(report.results_total) +
          " estimates over " + std::to_string(report.frames.size()) + " frames and " +
          std::to_string(overall.targets) + " targets (instances with visible fraction ≥ " +
          Number(scoring.min_visib_fract, 2) + "). Scored in " + Number(report.seconds, 1) +
          " s.</p>";

  // Headline.
  const double targets = std::max(1, overall.targets);
  html += "<section id='headline'><h2>Headline</h2><div class='cards'>";
  auto card = [&](const std::string& label, const std::string& value, const std::string& note) {
    html += "<div class='card'>" + EscapeHtml(label) + "<b>" + value + "</b>" + note + "</div>";
  };
  card("correct (thesis §6.1)",
       Percent(overall.correct / targets),
       fmt::format("{} of {}", overall.correct, overall.targets));
  card("incorrect", std::to_string(overall.incorrect), "wrong parts accepted");
  card("no detection", std::to_string(overall.no_detection), "targets");
  card(
      "BOP AR", Number(overall.ar, 3), scoring.compute_vsd ? "(VSD+MSSD+MSPD)/3" : "(MSSD+MSPD)/2");
  card("AR VSD", Number(overall.ar_vsd, 3), "");
  card("AR MSSD", Number(overall.ar_mssd, 3), "");
  card("AR MSPD", Number(overall.ar_mspd, 3), "");
  card("median rotation error", Number(overall.median_rotation_deg, 3) + " °", "over symmetries");
  card("median translation error", Number(overall.median_translation_mm, 3) + " mm", "");
  html +=
      "</div><p>Thesis §6.3.1 for comparison: 49.5 % correct, 57 wrong, 58 no detection on "
      "200 real pairs; it never measured pose accuracy.</p></section>";

  // Confusion matrix (thesis Table 6-2).
  html +=
      "<section id='confusion'><h2>Confusion matrix</h2><p>The number of times that in an "
      "image of part i (row) part j (column) was detected (thesis Table 6-2).</p><table>"
      "<thead><tr><th class='name'>true \\ detected</th>";
  std::vector<int> columns;
  for (int obj_id : report.confusion.obj_ids) {
    if (obj_id != 0) columns.push_back(obj_id);
  }
  for (int obj_id : columns)
    html += "<th title='" + EscapeHtml(name_of(obj_id)) + "'>" + std::to_string(obj_id) + "</th>";
  html += "<th>no detection</th><th>entries</th></tr></thead><tbody>";
  for (int row : report.confusion.obj_ids) {
    html += "<tr><td class='name'>" + (row ? std::to_string(row) + " " : "") +
            EscapeHtml(name_of(row)) + "</td>";
    for (int column : columns) {
      const auto it = report.confusion.count.find({row, column});
      const int count = it == report.confusion.count.end() ? 0 : it->second;
      html += "<td class='" +
              std::string(count == 0      ? ""
                          : row == column ? "diag"
                                          : "off") +
              "'>" + (count ? std::to_string(count) : "") + "</td>";
    }
    const auto none = report.confusion.no_detection.find(row);
    const auto entries = report.confusion.entries.find(row);
    html += "<td class='none'>" +
            (none == report.confusion.no_detection.end() ? std::string()
                                                         : std::to_string(none->second)) +
            "</td><td>" +
            (entries == report.confusion.entries.end() ? std::string("0")
                                                       : std::to_string(entries->second)) +
            "</td></tr>";
  }
  html += "</tbody></table></section>";

  // Recall curves.
  html += "<section id='recalls'><h2>Recall curves</h2><div class='charts'>";
  html += RecallChart("MSSD recall (BOP thresholds)",
                      "threshold / part diameter",
                      {{"MSSD", "#1f77b4", scoring.mssd_thresholds, overall.mssd_recall}});
  const double width_scale = dataset.ReadCalibration().rig.left.width_px / 640.0;
  std::vector<double> mspd_px;
  for (double px : scoring.mspd_thresholds_px) mspd_px.push_back(px * width_scale);
  html += RecallChart("MSPD recall (BOP thresholds)",
                      "threshold, px",
                      {{"MSPD", "#ff7f0e", mspd_px, overall.mspd_recall}});
  if (scoring.compute_vsd) {
    html += RecallChart("VSD recall (mean over τ)",
                        "VSD error threshold",
                        {{"VSD", "#2ca02c", scoring.vsd_thresholds, overall.vsd_recall}});
  }
  html += RecallChart("MSSD recall at absolute thresholds",
                      "threshold, mm",
                      {{"MSSD", "#d62728", scoring.mssd_thresholds_mm, overall.mssd_mm_recall}});
  html += "</div></section>";

  // Error histograms.
  std::vector<double> rotation, translation, add, adds, mssd, mspd, vsd;
  const size_t vsd_mid = scoring.vsd.taus.size() / 2;
  for (const sim::TargetScore& target : report.targets) {
    if (!target.pose) continue;
    rotation.push_back(target.pose->rotation_deg);
    translation.push_back(target.pose->translation_mm);
    add.push_back(target.pose->add_mm);
    adds.push_back(target.pose->adds_mm);
    mssd.push_back(target.pose->mssd_mm);
    mspd.push_back(target.pose->mspd_px);
    if (vsd_mid < target.pose->vsd.size()) vsd.push_back(target.pose->vsd[vsd_mid]);
  }
  html += "<section id='errors'><h2>Pose errors of the correct targets</h2><div class='charts'>";
  html += Histogram(
      "rotation error", "degrees (minimised over symmetries)", rotation, options.histogram_bins);
  html += Histogram("translation error", "mm", translation, options.histogram_bins);
  html += Histogram("MSSD", "mm", mssd, options.histogram_bins);
  html += Histogram("MSPD", "px", mspd, options.histogram_bins);
  html += Histogram("ADD", "mm", add, options.histogram_bins);
  html += Histogram("ADD-S", "mm", adds, options.histogram_bins);
  if (scoring.compute_vsd) {
    html += Histogram(fmt::format("VSD at τ = {:.2f} × diameter", scoring.vsd.taus[vsd_mid]),
                      "VSD error",
                      vsd,
                      options.histogram_bins);
  }
  html += "</div></section>";

  // Per part, then the other strata.
  html += "<section id='parts'><h2>Per part</h2><table class='sortable'>" + SummaryHeader("part") +
          "<tbody>";
  for (const sim::Stratum& stratum : report.strata) {
    if (stratum.axis == "part") html += SummaryRow(stratum.label, stratum.summary, scoring);
  }
  html += "</tbody><tfoot>" + SummaryRow("all", overall, scoring) + "</tfoot></table></section>";
  html += "<section id='strata'><h2>Strata</h2>";
  std::vector<std::string> axes;
  for (const sim::Stratum& stratum : report.strata) {
    if (stratum.axis != "part" && std::find(axes.begin(), axes.end(), stratum.axis) == axes.end())
      axes.push_back(stratum.axis);
  }
  for (const std::string& axis : axes) {
    html += "<h3>" + EscapeHtml(axis) + "</h3><table class='sortable'>" +
            SummaryHeader(EscapeHtml(axis)) + "<tbody>";
    for (const sim::Stratum& stratum : report.strata) {
      if (stratum.axis == axis) html += SummaryRow(stratum.label, stratum.summary, scoring);
    }
    html += "</tbody></table>";
  }
  html += "</section>";

  // Gallery, worst first: most wrong or missed, then lowest average recall.
  std::vector<const sim::FrameScore*> order;
  for (const sim::FrameScore& frame : report.frames) order.push_back(&frame);
  std::stable_sort(
      order.begin(), order.end(), [](const sim::FrameScore* a, const sim::FrameScore* b) {
        const int bad_a = a->incorrect + a->no_detection, bad_b = b->incorrect + b->no_detection;
        if (bad_a != bad_b) return bad_a > bad_b;
        return a->average_recall < b->average_recall;
      });
  const size_t shown = std::min(order.size(), static_cast<size_t>(options.gallery_frames));
  html += fmt::format(
      "<section id='gallery'><h2>Frames, worst first ({} of {})</h2><p class='legend'>"
      "<span style='color:#0c0'>━ correct</span><span style='color:#f22'>━ incorrect</span><span "
      "style='color:#0cc'>━ duplicate</span>"
      "<span style='color:#aaa'>━ ignored (matched a non-target)</span><span style='color:#ff0;"
      "background:#444'>┅ ground truth</span></p>",
      shown,
      order.size());
  const scenes::StereoCalibration calibration = dataset.ReadCalibration();
  std::map<int, cad::WireframeModel> wireframes;
  for (const cad::Part& part : dataset.ReadModels()) wireframes[part.obj_id] = part.wireframe;
  for (size_t i = 0; i < shown; ++i) {
    const sim::FrameScore& frame = *order[i];
    const scenes::FrameTruth truth = dataset.ReadFrame(frame.im_id);
    std::string parts_in_frame;
    for (const scenes::GtPose& gt : truth.left.gt)
      parts_in_frame += (parts_in_frame.empty() ? "" : ", ") + name_of(gt.obj_id);
    html += fmt::format(
        "<div class='frame' id='frame-{}'><b>frame {}</b> (scene {}; {}): {} targets, {} correct, "
        "{} incorrect, {} no detection, AR {}{}<br>",
        frame.im_id,
        frame.im_id,
        frame.scene_id,
        EscapeHtml(parts_in_frame),
        frame.targets,
        frame.correct,
        frame.incorrect,
        frame.no_detection,
        Number(frame.average_recall, 3),
        frame.time_s >= 0 ? fmt::format(", {:.3f} s", frame.time_s) : std::string());
    const scenes::PinholeCamera left = CameraOfView(calibration.rig.left, truth.left.camera);
    const Eigen::Isometry3d world_from_left = left.world_from_cam;
    for (const auto* view : {&truth.left, &truth.right}) {
      const scenes::PinholeCamera camera = CameraOfView(
          view == &truth.left ? calibration.rig.left : calibration.rig.right, view->camera);
      // Crop to the instances (their unoccluded boxes, padded), so small parts are visible.
      const int w = view->gray.width_px, h = view->gray.height_px;
      int x0 = w, y0 = h, x1 = 0, y1 = 0;
      for (const scenes::GtInfo& info : view->gt_info) {
        if (info.bbox_obj[2] <= 0 || info.bbox_obj[3] <= 0) continue;
        x0 = std::min(x0, info.bbox_obj[0]);
        y0 = std::min(y0, info.bbox_obj[1]);
        x1 = std::max(x1, info.bbox_obj[0] + info.bbox_obj[2]);
        y1 = std::max(y1, info.bbox_obj[1] + info.bbox_obj[3]);
      }
      if (x1 <= x0 || y1 <= y0) {
        x0 = 0;
        y0 = 0;
        x1 = w;
        y1 = h;
      }
      const int side = std::max({x1 - x0, y1 - y0, std::min({w, h, 96})});
      const int crop = std::min(std::max(w, h), side + std::max(16, side / 3));
      const int cw = std::min(w, crop), ch = std::min(h, crop);
      const int cx = std::clamp((x0 + x1) / 2 - cw / 2, 0, w - cw);
      const int cy = std::clamp((y0 + y1) / 2 - ch / 2, 0, h - ch);
      html += fmt::format(
          "<svg xmlns='http://www.w3.org/2000/svg' viewBox='{0} {1} {2} {3}' width='{4}' "
          "height='{5}'><image x='{0}' y='{1}' width='{2}' height='{3}' "
          "href='data:image/png;base64,{6}'/>",
          cx - 0.5,
          cy - 0.5,
          cw,
          ch,
          options.gallery_image_px,
          options.gallery_image_px * ch / cw,
          Base64(scenes::EncodePng(
              CroppedAndScaled(view->gray, cx, cy, cw, ch, options.gallery_image_px))));
      const double stroke = 1.5 * std::max(cw, ch) / options.gallery_image_px;
      for (size_t g = 0; g < truth.world.size(); ++g) {
        const auto wire = wireframes.find(truth.world[g].obj_id);
        if (wire == wireframes.end()) continue;
        html += fmt::format(
            "<path d='{}' fill='none' stroke='#ff0' stroke-width='{:.1f}' stroke-dasharray='{:.1f} "
            "{:.1f}' opacity='0.8'/>",
            WireframePath(wire->second, truth.world[g].world_from_part, camera),
            stroke,
            3 * stroke,
            3 * stroke);
      }
      for (size_t k = 0; k < frame.estimates.size(); ++k) {
        const scenes::BopResult& result = results[frame.estimates[k]];
        const auto wire = wireframes.find(result.obj_id);
        if (wire == wireframes.end()) continue;
        const sim::EstimateStatus status = frame.estimate_status[k];
        const char* colour = status == sim::EstimateStatus::kCorrect     ? "#0c0"
                             : status == sim::EstimateStatus::kIncorrect ? "#f22"
                             : status == sim::EstimateStatus::kDuplicate ? "#0cc"
                                                                         : "#aaa";
        html += fmt::format(
            "<path d='{}' fill='none' stroke='{}' stroke-width='{:.1f}'><title>{} (score {:.3g})"
            "</title></path>",
            WireframePath(wire->second,
                          world_from_left * PoseOf(result.cam_R_m2c, result.cam_t_m2c_mm),
                          camera),
            colour,
            stroke,
            EscapeHtml(name_of(result.obj_id)),
            result.score);
      }
      html += "</svg>";
    }
    html += "</div>";
  }
  html += "</section>";

  // Timing.
  std::vector<double> times;
  for (const sim::FrameScore& frame : report.frames) {
    if (frame.time_s >= 0) times.push_back(frame.time_s);
  }
  html += "<section id='timing'><h2>Timing per image</h2>";
  if (times.empty()) {
    html += "<p>The results carry no timings (time −1).</p>";
  } else {
    std::vector<double> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    const double mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / sorted.size();
    html += fmt::format(
        "<p>{} images: mean {:.3f} s, median {:.3f} s, max {:.3f} s (thesis Table 6-3: "
        "recognition 3.5 s mean, 23.7 s max on a Sun IPX).</p>",
        sorted.size(),
        mean,
        sorted[sorted.size() / 2],
        sorted.back());
    html += Histogram("time per image", "seconds", times, options.histogram_bins);
  }
  html += "</section><script>" + std::string(kScript) + "</script></body></html>\n";
  return html;
}

}  // namespace palletlab::tools
