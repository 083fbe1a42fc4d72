#include "tools/experiment_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tools/report_html.h"

namespace palletlab::tools {
namespace {

// One line of a chart; `markers_only` draws hollow circles without a line (the thesis's points).
struct ChartSeries {
  std::string name;
  std::string colour;
  std::vector<double> x;
  std::vector<double> y;
  bool markers_only = false;
};

// A line chart as inline SVG, y from 0 to y_max. Hand-written (a few dozen SVG elements): no
// plotting library is linked, and the page must be self-contained.
std::string LineChart(const std::string& title,
                      const std::string& x_label,
                      const std::string& y_label,
                      double y_max,
                      const std::vector<ChartSeries>& series,
                      std::vector<double> ticks = {}) {
  const double width = 440, height = 280, left = 52, right = 150, top = 26, bottom = 42;
  double x_min = 0, x_max = 0;
  bool first = true;
  for (const ChartSeries& s : series) {
    for (const double x : s.x) {
      x_min = first ? x : std::min(x_min, x);
      x_max = first ? x : std::max(x_max, x);
      first = false;
    }
  }
  if (!(x_max > x_min)) x_max = x_min + 1;
  if (!(y_max > 0)) y_max = 1;
  const auto px = [&](double x) {
    return left + (width - left - right) * (x - x_min) / (x_max - x_min);
  };
  const auto py = [&](double y) { return top + (height - top - bottom) * (1.0 - y / y_max); };
  std::string svg = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
      "role='img'><title>{2}</title><text x='{3}' y='16' font-size='13'>{2}</text>",
      width,
      height,
      EscapeHtml(title),
      left);
  for (int k = 0; k <= 4; ++k) {
    const double y = y_max * k / 4.0;
    svg += fmt::format(
        "<line x1='{0}' x2='{1}' y1='{2:.1f}' y2='{2:.1f}' stroke='#ddd'/><text x='{3}' "
        "y='{4:.1f}' font-size='10' text-anchor='end'>{5:.3g}</text>",
        left,
        width - right,
        py(y),
        left - 4,
        py(y) + 3,
        y);
  }
  if (ticks.empty() && !series.empty()) ticks = series.front().x;
  for (const double x : ticks) {
    svg +=
        fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='10' text-anchor='middle'>{:.3g}</text>",
                    px(x),
                    height - bottom + 14,
                    x);
  }
  svg += fmt::format(
      "<text x='{:.1f}' y='{:.1f}' font-size='11' text-anchor='middle'>{}</text>"
      "<text x='12' y='{:.1f}' font-size='11' transform='rotate(-90 12 {:.1f})' "
      "text-anchor='middle'>{}</text>",
      (left + width - right) / 2,
      height - 6,
      EscapeHtml(x_label),
      (top + height - bottom) / 2,
      (top + height - bottom) / 2,
      EscapeHtml(y_label));
  double legend_y = top + 8;
  for (const ChartSeries& s : series) {
    std::string points;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      points += fmt::format("{:.1f},{:.1f} ", px(s.x[i]), py(s.y[i]));
      svg += fmt::format("<circle cx='{:.1f}' cy='{:.1f}' r='{}' fill='{}' stroke='{}'/>",
                         px(s.x[i]),
                         py(s.y[i]),
                         s.markers_only ? 5 : 2.5,
                         s.markers_only ? "none" : s.colour,
                         s.colour);
    }
    if (!s.markers_only) {
      svg += fmt::format(
          "<polyline fill='none' stroke='{}' stroke-width='2' points='{}'/>", s.colour, points);
    }
    svg += fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='10' fill='{}'>{}{}</text>",
                       width - right + 8,
                       legend_y,
                       s.colour,
                       s.markers_only ? "○ " : "— ",
                       EscapeHtml(s.name));
    legend_y += 14;
  }
  return svg + "</svg>";
}

std::string Fixed(const nlohmann::json& value, int digits) {
  return value.is_number() ? fmt::format("{:.{}f}", value.get<double>(), digits) : "–";
}

// Correct / incorrect / no detection (% of targets) over a sweep, with the thesis's operating
// point (its defaults, full data set) as hollow markers at x_default.
std::string SweepChart(const std::string& title,
                       const std::string& x_label,
                       const char* x_field,
                       const nlohmann::json& sweep,
                       const nlohmann::json& thesis,
                       double x_default) {
  ChartSeries correct{"correct (ours)", "#2a8a2a", {}, {}},
      incorrect{"incorrect (ours)", "#c0392b", {}, {}}, none{"no detection (ours)", "#777", {}, {}};
  for (const nlohmann::json& point : sweep) {
    for (ChartSeries* s : {&correct, &incorrect, &none})
      s->x.push_back(point[x_field].get<double>());
    correct.y.push_back(point["correct_percent"].get<double>());
    incorrect.y.push_back(point["incorrect_percent"].get<double>());
    none.y.push_back(point["no_detection_percent"].get<double>());
  }
  const nlohmann::json& full = thesis["full_set"];
  const double pairs = full["pairs"].get<double>();
  const auto thesis_point = [&](const char* name, const char* colour, const char* field) {
    return ChartSeries{std::string("thesis default, ") + name,
                       colour,
                       {x_default},
                       {100.0 * full[field].get<double>() / pairs},
                       true};
  };
  double y_max = 0;
  for (const ChartSeries* s : {&correct, &incorrect, &none})
    for (const double y : s->y) y_max = std::max(y_max, y);
  y_max = std::max(60.0, std::ceil(y_max / 20.0) * 20.0);
  return LineChart(title,
                   x_label,
                   "% of parts",
                   y_max,
                   {correct,
                    incorrect,
                    none,
                    thesis_point("correct", "#2a8a2a", "correct"),
                    thesis_point("incorrect", "#c0392b", "incorrect"),
                    thesis_point("no det.", "#777", "no_detection")});
}

std::string SettingRow(const nlohmann::json& s) {
  std::string mssd;
  for (const nlohmann::json& point : s["mssd_mm_recall"]) {
    const double threshold = point["threshold_mm"].get<double>();
    if (threshold == 2.0 || threshold == 4.0 || threshold == 10.0)
      mssd += fmt::format("<td>{}</td>", Fixed(point["recall"], 3));
  }
  return fmt::format(
      "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} ({:.1f} %)</td><td>{} ({:.1f} "
      "%)</td><td>{} ({:.1f} %)</td><td>{}</td><td>{}</td>{}<td>{}</td><td>{}</td><td>{}</td></tr>",
      s["reject_threshold"].get<double>(),
      s["scale_mm"].get<double>(),
      s["symmetries"].get<bool>() ? "on" : "off",
      s["targets"].get<int>(),
      s["correct"].get<int>(),
      s["correct_percent"].get<double>(),
      s["incorrect"].get<int>(),
      s["incorrect_percent"].get<double>(),
      s["no_detection"].get<int>(),
      s["no_detection_percent"].get<double>(),
      Fixed(s["median_translation_mm"], 2),
      Fixed(s["median_rotation_deg"], 2),
      mssd,
      Fixed(s["ar_mssd"], 3),
      s["matching"].is_null() ? "–"
                              : fmt::format("{:.1f}", 1e3 * s["matching"]["mean_s"].get<double>()),
      s["matching"].is_null() ? "–"
                              : fmt::format("{:.1f}", 1e3 * s["matching"]["max_s"].get<double>()));
}

const char* kSettingHeader =
    "<tr><th>δ1</th><th>r mm</th><th>symmetries</th><th>parts</th><th>correct</th>"
    "<th>incorrect</th><th>no detection</th><th>median transl. mm</th><th>median rot. °</th>"
    "<th>MSSD recall 2 mm</th><th>4 mm</th><th>10 mm</th><th>AR MSSD</th><th>matching mean "
    "ms</th><th>max ms</th></tr>";

std::string SettingTable(const nlohmann::json& settings) {
  std::string html = std::string("<table>") + kSettingHeader;
  for (const nlohmann::json& s : settings) html += SettingRow(s);
  return html + "</table>";
}

std::string ConfusionTable(const nlohmann::json& confusion) {
  if (confusion.is_null() || confusion["obj_ids"].empty()) return "<p>No targets.</p>";
  std::vector<int> ids = confusion["obj_ids"].get<std::vector<int>>();
  std::map<std::pair<int, int>, int> cells;
  for (const nlohmann::json& cell : confusion["cells"]) {
    cells[{cell["true_obj_id"].get<int>(), cell["detected_obj_id"].get<int>()}] =
        cell["count"].get<int>();
  }
  const auto name = [&](int id) {
    const std::string key = std::to_string(id);
    return confusion["part_names"].contains(key) ? confusion["part_names"][key].get<std::string>()
                                                 : key;
  };
  std::string html = "<table class='confusion'><tr><th>part \\ detected</th>";
  for (const int id : ids)
    html += fmt::format("<th title='{0}'>{1}</th>", EscapeHtml(name(id)), id);
  html += "<th>no detection</th><th>total</th></tr>";
  for (const int row : ids) {
    if (row == 0) continue;
    html += fmt::format("<tr><th>{} {}</th>", row, EscapeHtml(name(row)));
    for (const int column : ids) {
      const auto it = cells.find({row, column});
      const int count = it == cells.end() ? 0 : it->second;
      html += fmt::format("<td class='{}'>{}</td>",
                          count == 0 ? "" : (row == column ? "diag" : "off"),
                          count == 0 ? std::string() : std::to_string(count));
    }
    const std::string key = std::to_string(row);
    html += fmt::format("<td>{}</td><td>{}</td></tr>",
                        confusion["no_detection"].value(key, 0),
                        confusion["entries"].value(key, 0));
  }
  return html + "</table>";
}

std::string ThesisConfusionTable(const nlohmann::json& thesis) {
  std::string html =
      "<table><tr><th>DIAC part</th><th>image pairs</th><th>correct</th><th>no "
      "detection</th></tr>";
  for (const nlohmann::json& row : thesis["table_6_2"]) {
    html += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{} ({:.0f} %)</td><td>{}</td></tr>",
        row["part"].get<int>(),
        row["pairs"].get<int>(),
        row["correct"].get<int>(),
        100.0 * row["correct"].get<double>() / row["pairs"].get<double>(),
        row["no_detection"].is_null() ? "?" : std::to_string(row["no_detection"].get<int>()));
  }
  return html + "</table>";
}

std::string TimingRow(const std::string& name,
                      const nlohmann::json& t,
                      double unit,
                      const char* unit_name) {
  if (t.is_null()) return fmt::format("<tr><td>{}</td><td colspan='5'>–</td></tr>", name);
  return fmt::format(
      "<tr><td>{0}</td><td>{1:.4g} {6}</td><td>{2:.4g} {6}</td><td>{3:.4g} {6}</td><td>{4:.4g} "
      "{6}</td><td>{5:.4g} {6}</td></tr>",
      name,
      unit * t["min_s"].get<double>(),
      unit * t["max_s"].get<double>(),
      unit * t["total_s"].get<double>(),
      unit * t["mean_s"].get<double>(),
      unit * t["sd_s"].get<double>(),
      unit_name);
}

std::string CumulativeChart(const nlohmann::json& symmetries) {
  ChartSeries on{"with symmetries", "#1f5fa8", {}, {}}, off{"without", "#d08000", {}, {}};
  const std::vector<double> with =
      symmetries["cumulative_matching_s_on"].get<std::vector<double>>();
  const std::vector<double> without =
      symmetries["cumulative_matching_s_off"].get<std::vector<double>>();
  for (size_t i = 0; i < with.size(); ++i) {
    on.x.push_back(static_cast<double>(i + 1));
    on.y.push_back(with[i]);
  }
  for (size_t i = 0; i < without.size(); ++i) {
    off.x.push_back(static_cast<double>(i + 1));
    off.y.push_back(without[i]);
  }
  const double y_max =
      std::max(with.empty() ? 0.0 : with.back(), without.empty() ? 0.0 : without.back());
  // A few x tick labels only: the series have a point per pair.
  std::vector<double> ticks;
  const size_t n = with.size();
  for (size_t k = 0; k <= 4 && n > 0; ++k)
    ticks.push_back(1.0 + std::round(static_cast<double>(n - 1) * static_cast<double>(k) / 4.0));
  return LineChart("Fig. 6-8: matching time integrated over the set",
                   "stereo pairs",
                   "seconds",
                   y_max * 1.05,
                   {on, off},
                   ticks);
}

}  // namespace

// Thesis chapter 6, copied as constants. Sources: §6.2 Table 6-1 (image pairs per part), §6.3.1
// and Table 6-2 (confusion; the text gives the totals; the diagonal and the "no detection"
// column are read from the table's OCR and reproduce those totals: 99 correct of 200, 93 of 152
// and 26 no detections in the reduced set; null where the OCR is ambiguous — the off-diagonal
// cells are not recoverable), §6.3.3 Table 6-3 (seconds on a Sun IPX), §6.4 Fig. 6-8 (17 %
// gain), §6.5 Fig. 6-9 and §6.6 Fig. 6-10 (curves only in the figures: their trends are quoted),
// Table 5-1 (defaults δ1 = 0.01, r = 4 mm). The DIAC part numbers are the thesis's; ours are
// DIAC-like parts with other ids (only spool / sleeve correspond to parts 29 / 17, §6.3.2).
nlohmann::json ThesisFiguresJson() {
  const auto part = [](int number, int pairs, int correct, int no_detection) {
    return nlohmann::json{
        {"part", number},
        {"pairs", pairs},
        {"correct", correct},
        {"no_detection",
         no_detection < 0 ? nlohmann::json(nullptr) : nlohmann::json(no_detection)}};
  };
  return {
      {"defaults", {{"reject_threshold", 0.01}, {"scale_mm", 4.0}}},
      {"full_set",
       {{"pairs", 200},
        {"correct", 99},
        {"incorrect", 57},
        {"no_detection", 58},
        {"two_objects", 12},
        {"three_objects", 1}}},
      {"reduced_set",
       {{"excluded_parts", {7, 16, 18, 24}},
        {"pairs", 152},
        {"correct", 93},
        {"incorrect", 43},
        {"no_detection", 26},
        {"prismatic_correct_percent", 75},
        {"cylindrical_correct_percent", 42}}},
      {"table_6_2",
       {part(7, 16, 3, 11),
        part(8, 24, 11, -1),
        part(9, 16, 15, 1),
        part(10, 24, 19, 4),
        part(11, 16, 15, -1),
        part(14, 16, 8, 3),
        part(16, 8, 0, 7),
        part(17, 16, 6, 4),
        part(18, 8, 0, 7),
        part(24, 16, 3, 7),
        part(27, 8, 6, -1),
        part(28, 16, 7, 7),
        part(29, 16, 6, 1)}},
      {"table_6_3",
       {{"machine", "Sun IPX"},
        {"stereo_vision",
         {{"min_s", 16.0}, {"max_s", 20.4}, {"total_s", 3383}, {"mean_s", 16.9}, {"sd_s", 1.2}}},
        {"recognition",
         {{"min_s", 0.06}, {"max_s", 23.7}, {"total_s", 697}, {"mean_s", 3.5}, {"sd_s", 4.3}}}}},
      {"fig_6_8", {{"time_gain", 0.17}}},
      {"fig_6_9",
       "As δ1 rises from 0 to 0.2 the correct detections decrease monotonically; the incorrect "
       "ones increase slightly (order of the constraints, §6.5); 0 may be the best choice."},
      {"fig_6_10",
       "r = 4 mm (the default) performs best; below it few features are similar (few correct and "
       "incorrect), above it correct ones drop and incorrect ones drop too, shifting to no "
       "detection (§6.6)."}};
}

std::vector<std::string> ExperimentSectionIds() {
  return {"summary", "confusion", "reject-threshold", "scale", "symmetries", "timing", "accuracy"};
}

std::string ExperimentReportHtml(const nlohmann::json& e) {
  const nlohmann::json& thesis = e["thesis"];
  const nlohmann::json& d = e["default"];
  const nlohmann::json& full = thesis["full_set"];
  const nlohmann::json& reduced = thesis["reduced_set"];
  std::string html = fmt::format(
      "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>palletlab experiment "
      "thesis</title><style>body{{font-family:sans-serif;max-width:1100px;margin:1em auto;"
      "padding:0 1em}}table{{border-collapse:collapse;margin:0.5em 0}}td,th{{border:1px solid "
      "#ccc;padding:2px 6px;text-align:right}}td.diag{{background:#cfc}}td.off{{background:#fcc}}"
      ".pair{{display:flex;gap:2em;flex-wrap:wrap}}.note{{color:#555;font-size:90%}}</style>"
      "</head><body><h1>palletlab experiment thesis</h1><p>Dataset {} ({} stereo pairs), "
      "observations: {}{}. Matcher defaults δ1 = 0.01, r = 4 mm (thesis Table 5-1). Identity "
      "with the thesis's definitions (§6.1; a frame can count as correct and incorrect at once), "
      "as % of the parts to find.</p>",
      EscapeHtml(e["dataset"].get<std::string>()),
      e["frames"].get<int>(),
      EscapeHtml(e["observations"].get<std::string>()),
      e["observations"] == "truth"
          ? fmt::format(" (ground-truth wireframe, noise σ {} mm)", e["noise_mm"].get<double>())
          : std::string(" (2-D stage + stereo on the images)"),
      "");

  // Summary: the default beside the thesis's full and reduced sets.
  const auto pct = [](const nlohmann::json& set, const char* field) {
    return 100.0 * set[field].get<double>() / set["pairs"].get<double>();
  };
  html += fmt::format(
      "<section id='summary'><h2>Summary (default setting)</h2><table><tr><th></th><th>ours</th>"
      "<th>thesis, full set (200 pairs)</th><th>thesis, reduced set (152)</th></tr>"
      "<tr><td>correct</td><td>{:.1f} %</td><td>{:.1f} %</td><td>{:.1f} %</td></tr>"
      "<tr><td>incorrect</td><td>{:.1f} %</td><td>{:.1f} %</td><td>{:.1f} %</td></tr>"
      "<tr><td>no detection</td><td>{:.1f} %</td><td>{:.1f} %</td><td>{:.1f} %</td></tr>"
      "<tr><td>median translation / rotation error</td><td>{} mm / {}°</td><td colspan='2'>not "
      "measured (no ground truth, §6.2)</td></tr></table>{}</section>",
      d["correct_percent"].get<double>(),
      pct(full, "correct"),
      pct(reduced, "correct"),
      d["incorrect_percent"].get<double>(),
      pct(full, "incorrect"),
      pct(reduced, "incorrect"),
      d["no_detection_percent"].get<double>(),
      pct(full, "no_detection"),
      pct(reduced, "no_detection"),
      Fixed(d["median_translation_mm"], 2),
      Fixed(d["median_rotation_deg"], 2),
      e["default_report"].is_string()
          ? fmt::format("<p>Full score report of the default setting: <a href='{0}'>{0}</a></p>",
                        EscapeHtml(e["default_report"].get<std::string>()))
          : std::string());

  html += fmt::format(
      "<section id='confusion'><h2>Table 6-2: confusion matrix (default setting)</h2><div "
      "class='pair'><div><h3>ours</h3>{}</div><div><h3>thesis (DIAC part numbers)</h3>{}<p "
      "class='note'>Diagonal and no-detection column of the thesis's Table 6-2 (its off-diagonal "
      "cells are not legible in our copy); totals 99 correct, 57 incorrect, 58 no detection of "
      "200 pairs.</p></div></div></section>",
      ConfusionTable(e["confusion"]),
      ThesisConfusionTable(thesis));

  html += fmt::format(
      "<section id='reject-threshold'><h2>Fig. 6-9: reject threshold δ1</h2>{}<p "
      "class='note'>Thesis: {}</p>{}</section>",
      SweepChart("Fig. 6-9: identity vs δ1 (r = 4 mm)",
                 "reject threshold δ1",
                 "reject_threshold",
                 e["reject_threshold_sweep"],
                 thesis,
                 0.01),
      EscapeHtml(thesis["fig_6_9"].get<std::string>()),
      SettingTable(e["reject_threshold_sweep"]));

  html += fmt::format(
      "<section id='scale'><h2>Fig. 6-10: scale r</h2>{}<p class='note'>Thesis: {}</p>{}"
      "</section>",
      SweepChart("Fig. 6-10: identity vs r (δ1 = 0.01)",
                 "scale r, mm",
                 "scale_mm",
                 e["scale_sweep"],
                 thesis,
                 4.0),
      EscapeHtml(thesis["fig_6_10"].get<std::string>()),
      SettingTable(e["scale_sweep"]));

  const nlohmann::json& sym = e["symmetries"];
  html += fmt::format(
      "<section id='symmetries'><h2>Fig. 6-8: with and without symmetries</h2>{}<p>Matching "
      "time over the set: {:.3f} s with symmetries, {:.3f} s without: gain {:.1f} % (thesis: "
      "{:.0f} %, §6.4). Each pair's fastest of {} alternate runs; the table below is of the "
      "first run.</p>{}</section>",
      CumulativeChart(sym),
      sym["cumulative_matching_s_on"].empty()
          ? 0.0
          : sym["cumulative_matching_s_on"].back().get<double>(),
      sym["cumulative_matching_s_off"].empty()
          ? 0.0
          : sym["cumulative_matching_s_off"].back().get<double>(),
      100.0 * sym["time_gain"].get<double>(),
      100.0 * thesis["fig_6_8"]["time_gain"].get<double>(),
      sym["timing_repeats"].get<int>(),
      SettingTable(nlohmann::json::array({sym["on"], sym["off"]})));

  const nlohmann::json& t = e["timing"];
  const nlohmann::json& t3 = thesis["table_6_3"];
  html +=
      "<section id='timing'><h2>Table 6-3: execution times per stereo pair</h2><table><tr>"
      "<th></th><th>minimum</th><th>maximum</th><th>total</th><th>mean</th><th>standard "
      "deviation</th></tr>";
  html += TimingRow("2-D stage (both images)", t["primitives"], 1e3, "ms");
  html += TimingRow("stereo (reconstruction)", t["stereo"], 1e3, "ms");
  html += TimingRow("stereo vision (2-D stage + stereo)", t["stereo_vision"], 1e3, "ms");
  html += TimingRow("recognition (matching)", t["matching"], 1e3, "ms");
  html += TimingRow("thesis: stereo vision (Sun IPX)", t3["stereo_vision"], 1.0, "s");
  html += TimingRow("thesis: recognition (Sun IPX)", t3["recognition"], 1.0, "s");
  html += fmt::format(
      "</table><p class='note'>Ours: one thread per stage on this machine{}, matching as the "
      "fastest of the Fig. 6-8 runs; the thesis's 200 "
      "pairs on a Sun IPX with interpreted TCL-Image scripts for stereo vision.</p></section>",
      e["observations"] == "truth" ? " (truth observations: no 2-D stage or stereo)" : "");

  nlohmann::json all = nlohmann::json::array();
  all.push_back(d);
  for (const nlohmann::json& s : e["reject_threshold_sweep"])
    if (s["name"] != d["name"]) all.push_back(s);
  for (const nlohmann::json& s : e["scale_sweep"])
    if (s["name"] != d["name"]) all.push_back(s);
  all.push_back(sym["off"]);
  html += fmt::format(
      "<section id='accuracy'><h2>Positional accuracy of every setting</h2><p "
      "class='note'>Errors over the correct parts, minimised over each part's symmetries; MSSD "
      "recall at absolute thresholds (pick-and-place tolerances); the thesis measured none "
      "(§6.2).</p>{}</section>",
      SettingTable(all));
  return html + "</body></html>\n";
}

}  // namespace palletlab::tools
