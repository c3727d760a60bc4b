// The perceptual colour map (matplotlib's viridis, 17 samples, linearly interpolated): one table
// used both by the particle shader (as a 1D texture) and by the legend.
#pragma once

#include <glad/gl.h>
#include <glm/glm.hpp>

namespace sph::viewer {

glm::vec3 colormap_sample(float t);  // t in [0, 1], clamped

class ColormapTexture {
 public:
  ColormapTexture();
  ~ColormapTexture();
  ColormapTexture(const ColormapTexture&) = delete;
  ColormapTexture& operator=(const ColormapTexture&) = delete;
  void bind(int unit) const;

 private:
  GLuint texture_ = 0;
};

}  // namespace sph::viewer
