// The HTML page of `palletlab score` (DESIGN §4.4, §5): one self-contained file, readable
// offline — headline figures, the confusion matrix of thesis Table 6-2, error histograms and
// recall curves as inline SVG, per-part and per-stratum tables, a gallery of the worst frames
// with the recognised wireframes drawn over both images like thesis Fig. 5-11 (images embedded
// as base64 PNG), and the distribution of the results' timings. Its only script sorts tables and
// reports script errors into the page (#script-errors), which the tests check.
#pragma once

#include <string>
#include <vector>

#include "scenes/bop_results.h"
#include "scenes/dataset_reader.h"
#include "sim/scoring.h"

namespace palletlab::tools {

struct ReportHtmlOptions {
  std::string title = "palletlab score";  // page title and heading
  std::string results_name;               // where the results came from, shown in the heading
  std::string dataset_name;               // the dataset folder, shown in the heading
  int gallery_frames = 24;                // frames in the gallery, worst first; >= 0
  int histogram_bins = 20;                // bins of each error histogram; >= 1
  // Each gallery image shows the region around the frame's instances, drawn this many pixels
  // wide and embedded at no more than this resolution (keeps the file small). >= 16.
  int gallery_image_px = 384;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Ids of the page's sections, in page order (the tests look for each).
std::vector<std::string> ReportSectionIds();

// The page. `results` are the results the report scored (for the gallery's wireframes);
// `dataset` is the dataset it was scored against (images, poses, models).
std::string ReportHtml(const ReportHtmlOptions& options,
                       const sim::ScoreReport& report,
                       const std::vector<scenes::BopResult>& results,
                       const scenes::DatasetReader& dataset);

// RFC 4648 base64 of `bytes` (for data: URLs).
std::string Base64(const std::string& bytes);

// `text` with &, <, >, " and ' escaped for HTML text and attribute values.
std::string EscapeHtml(const std::string& text);

}  // namespace palletlab::tools
