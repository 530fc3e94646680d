#pragma once
// A headless OpenGL renderer on OSMesa (Mesa's off-screen driver; llvmpipe, its software
// rasteriser, gives OpenGL 4.5 core without a display or a GPU).
//
// What a frame has: cloths with smooth per-vertex normals and two-sided lighting (the front and
// back colours of each cloth, optionally a (u, v) checkerboard), rigid bodies drawn from their
// shapes, a ground plane with a 1 m grid, a directional light with a soft-edged shadow map,
// a hemisphere ambient (sky above, a dimmer bounce below), a small specular highlight, distance
// fog into the background on the ground, and 4x multisample anti-aliasing (when the driver
// has fewer samples, as many as it has).
//
// The same scene always gives the same bytes (llvmpipe rasterises deterministically and
// everything computed here on the CPU is too). An OSMesa context is current on one thread at a
// time: use a renderer from one thread, or from one thread at a time.

#include <memory>
#include <string>

#include "largesteps/engine/render/image.h"
#include "largesteps/engine/render/render_scene.h"

namespace largesteps::engine::render {

class OsmesaRenderer {
 public:
  // Creates the OSMesa context (a core profile of OpenGL 3.3 or later, else a compatibility
  // context of at least 3.3) and the off-screen buffers for width x height frames. Throws
  // std::invalid_argument for a size below 1 or beyond the driver's limit and
  // std::runtime_error, saying why, when no suitable context can be created.
  OsmesaRenderer(int width, int height);
  ~OsmesaRenderer();
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  // One frame. Throws std::invalid_argument for a malformed view (a cloth without positions, a
  // particle index out of range, corner coordinates not one triple per triangle, a camera whose
  // position is its target or whose near and far planes are out of order).
  Image render(const RenderScene& scene);

  int width() const;
  int height() const;
  int samples() const;  // multisample count in use (1: none)
  // The driver, as "OpenGL 4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& description() const;

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace largesteps::engine::render
