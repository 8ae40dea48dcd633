// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <new>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/replaced_file.hpp"

namespace demcal::piv {

namespace {
Image load_image_unchecked(const std::string& path);
}

Image load_image(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("image '" + path + "': no such file");
  // OpenCV refuses images above its pixel limit by throwing, and a huge image may not fit in
  // memory: both are this file's problem, said with its name.
  try {
    return load_image_unchecked(path);
  } catch (const cv::Exception& e) {
    throw InputError("image '" + path + "': OpenCV cannot read it (" + e.err + ")");
  } catch (const std::bad_alloc&) {
    throw InputError("image '" + path + "': too large for this machine's memory");
  }
}

namespace {

Image load_image_unchecked(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (m.empty()) throw InputError("image '" + path + "': cannot read it (expected PNG, TIFF, JPEG or BMP)");
  require_memory(8.0 * m.total(),
                 "image '" + path + "' (" + std::to_string(m.cols) + " x " + std::to_string(m.rows) + " px)",
                 "its grey values as floats, twice while they are converted");
  if (m.channels() == 3)
    cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4)
    cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
  if (m.channels() != 1) throw InputError("image '" + path + "': " + std::to_string(m.channels()) + " channels");
  cv::Mat f;
  m.convertTo(f, CV_32F);
  Image im;
  im.width = f.cols;
  im.height = f.rows;
  im.pixels.resize(static_cast<std::size_t>(f.cols) * f.rows);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) im.pixels[static_cast<std::size_t>(y) * f.cols + x] = f.at<float>(y, x);
  return im;
}

}  // namespace

Image image_from_bytes(int width, int height, const unsigned char* grey) {
  if (width <= 0 || height <= 0) throw InputError("image from memory: width and height must be > 0");
  Image im;
  im.width = width;
  im.height = height;
  im.pixels.assign(grey, grey + static_cast<std::size_t>(width) * height);
  return im;
}

Image gaussian_blur(const Image& im, double sigma) {
  if (!(sigma > 0)) return im;
  cv::Mat src(im.height, im.width, CV_32F, const_cast<float*>(im.pixels.data())), dst;
  const int k = 2 * static_cast<int>(std::ceil(3 * sigma)) + 1;
  cv::GaussianBlur(src, dst, cv::Size(k, k), sigma, sigma, cv::BORDER_REFLECT_101);
  Image out = im;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) out.pixels[static_cast<std::size_t>(y) * im.width + x] = dst.at<float>(y, x);
  return out;
}

void save_image_png(const std::string& path, const Image& im) {
  cv::Mat m(im.height, im.width, CV_8U);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) m.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(im.at(x, y));
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", m, png)) throw OutputError("cannot encode the image " + path + " as PNG");
  replace_file(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), "image");
}

}  // namespace demcal::piv
