#pragma once
// Reading the browser tests' screenshots: decoding, an element's box, and counting its pixels.
// Set GAITLAB_LIVE_LOOK_DIR to keep the screenshots for a look.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/app/chromium.h"

namespace gaitlab_test {

inline cv::Mat DecodePng(const std::vector<unsigned char>& png) {
  if (png.empty()) return {};
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<unsigned char*>(png.data())),
      cv::IMREAD_COLOR);
}

/// An element's box in a screenshot of `viewport`, from the page's own layout.
inline cv::Rect Box(Chromium& browser, const std::string& id, cv::Size viewport) {
  const nlohmann::json r =
      browser.Evaluate("(() => { const b = document.getElementById('" + id +
                       "').getBoundingClientRect(); return [b.x, b.y, b.width, b.height]; })()");
  if (!r.is_array()) return {};
  return cv::Rect(static_cast<int>(r[0]), static_cast<int>(r[1]), static_cast<int>(r[2]),
                  static_cast<int>(r[3])) &
         cv::Rect(cv::Point(0, 0), viewport);
}

/// Pixels of `region` within 40 per channel of an sRGB colour.
inline int CountColour(const cv::Mat& region, int r, int g, int b) {
  int n = 0;
  for (int y = 0; y < region.rows; ++y) {
    for (int x = 0; x < region.cols; ++x) {
      const cv::Vec3b p = region.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - r) <= 40 && std::abs(p[1] - g) <= 40 && std::abs(p[0] - b) <= 40) ++n;
    }
  }
  return n;
}

/// Pixels darker than `below` (235: anything but the white of a background).
inline int Drawn(const cv::Mat& region, int below = 235) {
  cv::Mat gray;
  cv::cvtColor(region, gray, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(gray < below);
}

inline int Changed(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff, gray;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(gray > 40);
}

inline void KeepForLook(const std::vector<unsigned char>& png, const std::string& name) {
  const char* dir = std::getenv("GAITLAB_LIVE_LOOK_DIR");
  if (dir == nullptr) return;
  std::filesystem::create_directories(dir);
  std::ofstream(std::filesystem::path(dir) / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
}

}  // namespace gaitlab_test
