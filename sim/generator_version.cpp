#include "sim/generator_version.h"

namespace palletlab::sim {

std::string GeneratorVersion() {
  return std::string("palletlab ") + PALLETLAB_VERSION + ", renderer revision " +
         std::to_string(kRendererRevision);
}

}  // namespace palletlab::sim
