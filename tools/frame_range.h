// The "a:b" frame ranges of the commands' --frames options.
#pragma once

#include <string>
#include <utility>

namespace palletlab::tools {

// "a:b" → [a, b). Throws std::invalid_argument naming --frames unless 0 <= a <= b.
std::pair<int, int> ParseFrameRange(const std::string& text);

}  // namespace palletlab::tools
