#pragma once
/// @file
/// ContactFrameWindow: the average of the last N frames, taxel by taxel (the visuo-tactile
/// paper's 20-frame windowed average). A running sum in double per taxel, updated by
/// adding the newest frame and subtracting the one that leaves, so the cost per frame
/// does not grow with N. Sums of floats in double are exact unless the values span more
/// than about 2^24 in magnitude, so for pressures the running sum does not drift.
///
/// A boxcar of N frames delays a signal by (N − 1)/2 frames (its group delay): with
/// N = 20 at 1.9 kHz that is 9.5 frames, 5 ms. Until N frames have arrived the average
/// is over the frames seen so far. Allocates only at construction.

#include <span>
#include <vector>

namespace vtp {

class ContactFrameWindow {
 public:
  ContactFrameWindow(int frames, int max_taxels);

  /// Adds a frame and returns the average (valid until the next call). A frame of a
  /// different size from the previous one restarts the window.
  std::span<const float> Push(std::span<const float> values);

  /// Frames in the current average (≤ frames()).
  int filled() const { return filled_; }
  int frames() const { return frames_; }
  bool full() const { return filled_ == frames_; }
  void Reset();

 private:
  int frames_;
  int max_taxels_;
  int size_ = 0;
  int filled_ = 0;
  int next_ = 0;                // ring slot the next frame goes to
  std::vector<float> history_;  // frames_ × max_taxels_
  std::vector<double> sum_;
  std::vector<float> average_;
};

}  // namespace vtp
