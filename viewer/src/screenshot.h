// Reads the current framebuffer back and writes it as a PNG (stb_image_write).
#pragma once

#include <string>

namespace sph::viewer {

// Reads the back buffer of size width x height (call after drawing, before swapping).
bool write_screenshot(const std::string& path, int width, int height, std::string* error);

}  // namespace sph::viewer
