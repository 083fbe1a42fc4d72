// The page of `palletlab experiment thesis` (thesis chapter 6 reproduced with ground truth): one
// self-contained HTML file with inline SVG — Table 6-2 (confusion of the default setting),
// Fig. 6-9 (δ1 sweep), Fig. 6-10 (r sweep), Fig. 6-8 (matching time with and without
// symmetries), Table 6-3 (execution times) and the positional accuracy of every setting, each
// beside the thesis's own figures (ThesisFiguresJson, copied from the thesis's chapter 6).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace palletlab::tools {

// The thesis's figures the experiment is compared with, as JSON (see the .cpp for the sections).
nlohmann::json ThesisFiguresJson();

// Ids of the page's sections, in page order (the tests look for each).
std::vector<std::string> ExperimentSectionIds();

// The page for the experiment.json object written by the experiment command.
std::string ExperimentReportHtml(const nlohmann::json& experiment);

}  // namespace palletlab::tools
