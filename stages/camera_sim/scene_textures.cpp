#include "stages/camera_sim/scene_textures.h"

#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace vtp {

int MarkerCells(cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary) {
  return cv::aruco::getPredefinedDictionary(dictionary)->markerSize + 2;
}

cv::Mat MarkerTexture(cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary, int id,
                      int quiet_zone_cells) {
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(dictionary);
  if (id < 0 || id >= dict->bytesList.rows) {
    throw std::invalid_argument("marker id " + std::to_string(id) +
                                " is not in the dictionary (ids 0.." +
                                std::to_string(dict->bytesList.rows - 1) + ")");
  }
  const int cells = dict->markerSize + 2;
  cv::Mat bits;
  dict->drawMarker(id, cells, bits, 1);  // one pixel per cell, 0 black, 255 white
  const int q = quiet_zone_cells;
  cv::Mat texture(cells + 2 * q, cells + 2 * q, CV_32FC1, cv::Scalar(kMarkerWhite));
  for (int r = 0; r < cells; ++r) {
    for (int c = 0; c < cells; ++c) {
      texture.at<float>(r + q, c + q) = bits.at<std::uint8_t>(r, c) ? kMarkerWhite : kMarkerBlack;
    }
  }
  return texture;
}

cv::Mat RandomTexture(std::uint64_t seed, int texels, double smooth_texels, double contrast) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.f, 1.f);
  cv::Mat noise(texels, texels, CV_32FC1);
  for (int r = 0; r < texels; ++r) {
    for (int c = 0; c < texels; ++c) noise.at<float>(r, c) = normal(rng);
  }
  cv::Mat smooth = noise;
  if (smooth_texels > 0)
    cv::GaussianBlur(noise, smooth, cv::Size(0, 0), smooth_texels, 0, cv::BORDER_REFLECT);
  cv::Scalar mean, stddev;
  cv::meanStdDev(smooth, mean, stddev);
  cv::Mat texture;
  smooth.convertTo(texture, CV_32FC1, contrast / std::max(stddev[0], 1e-9),
                   128 - mean[0] * contrast / std::max(stddev[0], 1e-9));
  cv::min(cv::max(texture, 0.0), 255.0, texture);
  return texture;
}

cv::Mat CheckerTexture(int squares, double contrast) {
  cv::Mat texture(squares, squares, CV_32FC1);
  for (int r = 0; r < squares; ++r) {
    for (int c = 0; c < squares; ++c) {
      texture.at<float>(r, c) = static_cast<float>(128 + ((r + c) % 2 ? contrast : -contrast));
    }
  }
  return texture;
}

}  // namespace vtp
