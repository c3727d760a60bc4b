#include "screenshot.h"

#include <glad/gl.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "stb_image_write.h"

namespace sph::viewer {

bool write_screenshot(const std::string& path, int width, int height, std::string* error) {
  const size_t row = 3 * static_cast<size_t>(width);
  std::vector<uint8_t> pixels(row * static_cast<size_t>(height));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  // GL's first row is the bottom one; PNG's is the top one
  std::vector<uint8_t> tmp(row);
  for (int y = 0; y < height / 2; ++y) {
    uint8_t* a = pixels.data() + row * static_cast<size_t>(y);
    uint8_t* b = pixels.data() + row * static_cast<size_t>(height - 1 - y);
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
  if (!stbi_write_png(path.c_str(), width, height, 3, pixels.data(), static_cast<int>(row))) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace sph::viewer
