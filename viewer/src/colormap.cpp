#include "colormap.h"

#include <algorithm>
#include <array>

namespace sph::viewer {
namespace {

// viridis at t = i / 16 (matplotlib's table, 4 decimals)
constexpr std::array<glm::vec3, 17> kViridis = {{
    {0.2670f, 0.0049f, 0.3294f},
    {0.2823f, 0.0950f, 0.4173f},
    {0.2788f, 0.1755f, 0.4834f},
    {0.2590f, 0.2515f, 0.5247f},
    {0.2297f, 0.3224f, 0.5457f},
    {0.1994f, 0.3876f, 0.5546f},
    {0.1727f, 0.4488f, 0.5579f},
    {0.1490f, 0.5081f, 0.5573f},
    {0.1276f, 0.5669f, 0.5506f},
    {0.1206f, 0.6258f, 0.5335f},
    {0.1579f, 0.6838f, 0.5017f},
    {0.2461f, 0.7389f, 0.4520f},
    {0.3692f, 0.7889f, 0.3829f},
    {0.5160f, 0.8312f, 0.2943f},
    {0.6785f, 0.8637f, 0.1895f},
    {0.8456f, 0.8873f, 0.0997f},
    {0.9932f, 0.9062f, 0.1439f},
}};

}  // namespace

glm::vec3 colormap_sample(float t) {
  const float x = std::clamp(t, 0.0f, 1.0f) * static_cast<float>(kViridis.size() - 1);
  const size_t i = std::min(static_cast<size_t>(x), kViridis.size() - 2);
  return glm::mix(kViridis[i], kViridis[i + 1], x - static_cast<float>(i));
}

ColormapTexture::ColormapTexture() {
  // 256 texels resampled from the table, so GL_LINEAR between texels matches colormap_sample
  std::array<glm::vec3, 256> texels;
  for (size_t i = 0; i < texels.size(); ++i)
    texels[i] = colormap_sample(static_cast<float>(i) / static_cast<float>(texels.size() - 1));
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_1D, texture_);
  glTexImage1D(GL_TEXTURE_1D, 0, GL_RGB32F, static_cast<GLsizei>(texels.size()), 0, GL_RGB,
               GL_FLOAT, texels.data());
  glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
}

ColormapTexture::~ColormapTexture() {
  glDeleteTextures(1, &texture_);
}

void ColormapTexture::bind(int unit) const {
  glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(unit));
  glBindTexture(GL_TEXTURE_1D, texture_);
}

}  // namespace sph::viewer
