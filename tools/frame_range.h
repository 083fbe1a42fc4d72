// The "a:b" frame ranges of the commands' --frames options.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace palletlab::tools {

// "a:b" → [a, b). Throws std::invalid_argument naming --frames unless 0 <= a <= b.
std::pair<int, int> ParseFrameRange(const std::string& text);

// The ids in [a, b) of `frames` ("a:b"; empty keeps every id), in their order. Throws
// std::invalid_argument naming --frames on a malformed range, std::runtime_error naming `what`
// (e.g. the dataset folder) when no id is left.
std::vector<int> SelectFrames(std::vector<int> ids,
                              const std::string& frames,
                              const std::string& what);

}  // namespace palletlab::tools
