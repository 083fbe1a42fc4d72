#include "cad/tessellation.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace palletlab::cad {

int CircleSegments(double radius_mm, double max_sagitta_mm) {
  if (!(radius_mm > 0.0) || !(max_sagitta_mm > 0.0)) {
    throw std::invalid_argument("cad/tessellation.cpp: CircleSegments needs radius_mm (" +
                                std::to_string(radius_mm) + ") and max_sagitta_mm (" +
                                std::to_string(max_sagitta_mm) + ") > 0");
  }
  // Closed form for the lower bound, then step up by 12 to absorb rounding.
  const double ratio = std::max(-1.0, 1.0 - max_sagitta_mm / radius_mm);
  const double bound = std::numbers::pi / std::acos(ratio);
  int segments = std::max(24, 12 * static_cast<int>(std::ceil(bound / 12.0)));
  while (CircleSagitta(radius_mm, segments) > max_sagitta_mm) segments += 12;
  return segments;
}

double CircleSagitta(double radius_mm, int segments) {
  return radius_mm * (1.0 - std::cos(std::numbers::pi / segments));
}

std::ostream& operator<<(std::ostream& os, const GeneratedSolid& solid) {
  return os << "GeneratedSolid{" << solid.mesh << ", " << solid.wireframe
            << ", exact_volume_mm3=" << solid.exact_volume_mm3 << "}";
}

}  // namespace palletlab::cad
