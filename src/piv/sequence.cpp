// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/sequence.hpp"

#include <memory>

#include "core/error.hpp"
#include "core/memory.hpp"

namespace demcal::piv {

int FrameResult::valid_count() const {
  int n = 0;
  for (const auto& p : points) n += p.valid();
  return n;
}

namespace {

struct Loaded {
  Image image;
  std::unique_ptr<BSplineImage> spline;
};

std::shared_ptr<Loaded> load(const std::function<Image(int)>& image, int k, const PivSettings& s) {
  auto l = std::make_shared<Loaded>();
  Image raw = image(k);
  if (k == 0) {
    // Up to three frames live at once (the reference, the previous and the current), each as
    // grey values, a blurred copy, B-spline coefficients and the pixel values with their gradient.
    constexpr double kBytesPerPixel = 4 + 4 + 8 + 4 + 16;
    require_memory(3 * kBytesPerPixel * static_cast<double>(raw.width) * raw.height,
                   "PIV of " + std::to_string(raw.width) + " x " + std::to_string(raw.height) + " px images",
                   "3 frames at once, 36 bytes per pixel each; crop the images");
  }
  l->image = gaussian_blur(raw, s.gauss_sigma);
  l->spline = std::make_unique<BSplineImage>(l->image, s.interpolation);
  return l;
}

}  // namespace

SequenceResult track_sequence(int count, const std::function<Image(int)>& image, const SequenceSettings& s,
                              const std::function<void(const FrameResult&)>& progress) {
  if (count < 2) throw InputError("PIV: a sequence needs at least 2 images, got " + std::to_string(count));
  if (!(s.cc_min > -1 && s.cc_min <= 1)) throw InputError("PIV: cc_min must be in (-1, 1]");
  PivSettings ps = s.piv;
  SequenceResult out;
  std::shared_ptr<Loaded> ref = load(image, 0, ps), prev = ref;
  out.grid = make_grid(ref->image.width, ref->image.height, ps);
  const std::size_t n = out.grid.subsets.size();

  FrameResult first;
  first.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    first.points[i].x0 = out.grid.subsets[i].x, first.points[i].y0 = out.grid.subsets[i].y;
    first.points[i].zncc = 1, first.points[i].flag = Flag::Valid;
  }
  out.frames.push_back(first);
  if (progress) progress(first);

  int r = 0;                                        // reference frame index
  std::vector<TrackedPoint> at_ref = first.points;  // totals at the reference frame
  std::vector<char> lost(n, 0);
  PivField guess = out.grid;  // last increment from the reference: the next guess
  for (int k = 1; k < count; ++k) {
    std::shared_ptr<Loaded> cur = load(image, k, ps);
    if (cur->image.width != ref->image.width || cur->image.height != ref->image.height)
      throw InputError("PIV: image " + std::to_string(k) + " is " + std::to_string(cur->image.width) + " x " +
                       std::to_string(cur->image.height) + ", the first is " + std::to_string(ref->image.width) +
                       " x " + std::to_string(ref->image.height));
    bool updated = false;
    for (;;) {
      PivField g = guess;
      for (std::size_t i = 0; i < n; ++i) {  // subsets where the material points are in the reference
        g.subsets[i].x = at_ref[i].x0 + at_ref[i].u;
        g.subsets[i].y = at_ref[i].y0 + at_ref[i].v;
      }
      PivField res = correlate(ref->image, *ref->spline, cur->image, *cur->spline, g, ps, true);
      double min_cc = 1;
      for (std::size_t i = 0; i < n; ++i)
        if (!lost[i] && res.subsets[i].valid()) min_cc = std::min(min_cc, res.subsets[i].zncc);
      if (min_cc < s.cc_min && r < k - 1) {  // update the reference to the previous frame and redo
        r = k - 1;
        ref = prev;
        at_ref = out.frames.back().points;
        for (std::size_t i = 0; i < n; ++i) {
          if (!at_ref[i].valid()) lost[i] = 1;
          guess.subsets[i] = Subset{};
        }
        updated = true;
        continue;
      }
      FrameResult fr;
      fr.frame = k;
      fr.reference = r;
      fr.reference_updated = updated;
      fr.seeding = res.seeding;
      fr.points.resize(n);
      const auto& last = out.frames.back().points;
      for (std::size_t i = 0; i < n; ++i) {
        TrackedPoint& p = fr.points[i];
        const Subset& q = res.subsets[i];
        p.x0 = out.grid.subsets[i].x, p.y0 = out.grid.subsets[i].y;
        p.u = at_ref[i].u + q.u, p.v = at_ref[i].v + q.v;
        p.du = p.u - last[i].u, p.dv = p.v - last[i].v;
        p.zncc = q.zncc;
        p.flag = q.flag;
        p.lost = lost[i];
      }
      guess = res;
      out.frames.push_back(std::move(fr));
      break;
    }
    if (progress) progress(out.frames.back());
    prev = cur;
  }
  return out;
}

}  // namespace demcal::piv
