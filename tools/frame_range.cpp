#include "tools/frame_range.h"

#include <algorithm>
#include <stdexcept>

namespace palletlab::tools {

std::pair<int, int> ParseFrameRange(const std::string& text) {
  const size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("");
    size_t used = 0;
    const int first = std::stoi(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("");
    const std::string end_text = text.substr(colon + 1);
    const int end = std::stoi(end_text, &used);
    if (used != end_text.size() || first < 0 || end < first) throw std::invalid_argument("");
    return {first, end};
  } catch (const std::exception&) {
    throw std::invalid_argument("--frames '" + text + "': expected a:b with 0 <= a <= b");
  }
}

std::vector<int> SelectFrames(std::vector<int> ids,
                              const std::string& frames,
                              const std::string& what) {
  if (!frames.empty()) {
    const std::pair<int, int> range = ParseFrameRange(frames);
    std::erase_if(ids, [&range](int id) { return id < range.first || id >= range.second; });
  }
  if (ids.empty()) throw std::runtime_error("no frames of " + what + " selected");
  return ids;
}

}  // namespace palletlab::tools
