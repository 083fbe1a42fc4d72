// A quick picture of a part for people (the cad issue's `palletlab models --draw`): an
// orthographic, flat-shaded view of the mesh with its recognition features drawn on top —
// visible edges solid, hidden edges faint, seams dotted, circles in their own colour. Needs no
// ray tracer: a small z-buffer rasteriser does hidden-line removal.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::cad {

struct LineDrawingOptions {
  int width_px = 640;
  int height_px = 480;
  // Direction the viewer looks along, in the part frame (need not be unit). The default is an
  // isometric-like view from above the front right.
  Eigen::Vector3d view_direction = Eigen::Vector3d(-1.0, -1.6, -1.1);
  double margin_px = 24.0;
  // Draw hidden feature edges faintly (else omit them).
  bool show_hidden = true;
  // Largest step along a feature when testing its visibility, px.
  double sample_step_px = 0.5;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// An 8-bit RGB image, row-major, 3 bytes per pixel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

// Renders `mesh` with `model`'s features (both in the part frame).
RgbImage DrawLineDrawing(const LineDrawingOptions& options,
                         const TriangleMesh& mesh,
                         const WireframeModel& model);

// Writes an image as PNG (atomically: temporary file, then rename); throws std::runtime_error
// naming the file.
void WritePng(const RgbImage& image, const std::filesystem::path& file);

}  // namespace palletlab::cad
