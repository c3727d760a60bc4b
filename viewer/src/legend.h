// The colour legend: the field's name and unit, the colour map as a bar, and its range.
#pragma once

#include "session.h"

namespace sph::viewer {

// Draws an ImGui overlay in the bottom-right corner (call between NewFrame and Render).
void draw_legend(const Session& session);

}  // namespace sph::viewer
