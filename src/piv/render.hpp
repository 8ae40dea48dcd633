// SPDX-License-Identifier: GPL-3.0-or-later
// A camera image of a DEM snapshot seen through the front face of a quasi-2D box (what the lab's
// camera records), for running the PIV on simulations. Orthographic view along +y (the nearest
// grains, smallest y, in front); each sphere is drawn as a disc with its own fixed texture (a few
// soft light and dark spots at positions and strengths drawn from its id, plus a darkened rim),
// which moves with the grain as a sand grain's surface does. The texture does not turn with the
// grain: demcal does not integrate orientations, only spins. 3 x 3 supersampling per pixel.
// Image rows run down: pixel (c, r) shows x = x0 + c / px_per_m, z = z1 - r / px_per_m.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "piv/image.hpp"
#include "piv/scale.hpp"

namespace demcal::piv {

struct RenderView {
  double x0 = 0, x1 = 0.1, z0 = 0, z1 = 0.1;  // m, the window seen
  double px_per_m = 5000;
  float background = 25;  // grey level of the voids
};

Image render_front_view(const std::vector<Vec3>& x, const std::vector<double>& radius,
                        const std::vector<std::int64_t>& id, const RenderView& view);

// The image-to-physical mapping of that view (for to_displacement_grid).
ImageScale view_scale(const RenderView& view);

}  // namespace demcal::piv
