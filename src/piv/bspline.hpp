// B-spline interpolation of an image (Unser, Aldroubi & Eden 1991; Thevenaz, Blu & Unser 2000),
// cubic or quintic: the pixel values are prefiltered into B-spline coefficients (causal +
// anti-causal recursive filters, poles sqrt(3) - 2 for degree 3, and -0.4305753471 and
// -0.0430962882 for degree 5, mirror boundaries), so that the spline passes through every pixel
// centre; values and exact gradients anywhere are then a 4 x 4 (cubic) or 6 x 6 (quintic) weighted
// sum. Quintic has far smaller interpolation bias in sub-pixel correlation than cubic, which is
// far smaller than that of bilinear or Keys' bicubic convolution.
#pragma once
#include <vector>

#include "piv/image.hpp"

namespace demcal::piv {

class BSplineImage {
 public:
  explicit BSplineImage(const Image& im, int degree = 5);  // degree 3 or 5
  int width() const { return w_; }
  int height() const { return h_; }
  int degree() const { return degree_; }
  double value(double x, double y) const;
  double value(double x, double y, double& gx, double& gy) const;

 private:
  int w_, h_, degree_;
  std::vector<double> c_;  // coefficients, row-major
};

}  // namespace demcal::piv
