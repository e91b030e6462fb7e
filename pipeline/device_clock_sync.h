#pragma once
/// @file
/// DeviceClockSync: maps a device's frame timestamps (its own clock, in ticks) to the host
/// steady clock, online, one frame at a time.
///
/// The model. The device stamps frame i with ticks d_i of a clock of nominal rate f (ticks
/// per second) that has an unknown offset and a drift of up to ~±100 ppm. The host sees the
/// frame at r_i = s_i + L + j_i, where s_i is the (host) time the device sampled it, L the
/// known fixed part of the transport (`min_latency_ns`: the frame's time on the wire at the
/// baud rate, the USB polling interval, ...) and j_i >= 0 the rest: jitter, queueing,
/// bursts after a stall. Over a window of seconds the clocks are affine, so with x_i =
/// d_i / f (the device's time in ns, unwrapped, since a segment origin) and the residual
/// y_i = r_i - x_i, every point (x_i, y_i) lies on or above one line y = c + m·x (c: the
/// offset plus L, m: the drift), and the fastest frames lie on it.
///
/// The method: the lower envelope, not a mean. Because the delay is one-sided, the line is
/// estimated as a supporting line of the lower convex hull of the window's points (the
/// linear-programming estimator of Moon, Skelly & Towsley, "Estimation and removal of clock
/// skew from network delay measurements", 1999; in TICSync's terms, the "maximum-lower-
/// bound" half of Harrison & Newman's convex-hull bounds, as the host sees only one-way
/// delays). The line chosen is the hull edge over x_a = newest x - `anchor_ns`: a line
/// under every point of the window, so its slope is pinned by the points on both sides of
/// x_a, its height at x_a is the envelope's, and its error at the newest point is bounded
/// by the delay of the fastest frame of the last `anchor_ns` (with ~1000 frames, ~0). The
/// sample time returned is x + c + m·x - L, never later than r - L.
///
/// Bookkeeping. Points are kept per bin of `bin_ns` of device time (the lowest point of
/// each bin only: the envelope needs nothing else, and the hull is recomputed only when a
/// bin's minimum changes), for `window_ns` of device time: older bins are forgotten, so
/// the fit follows a drift that changes (temperature) with an error ~ ½·(drift rate)·
/// anchor². Ticks wrap at `wrap_ticks` (0: never; a u32 counter: 1 << 32); a host gap
/// longer than half a wrap is bridged by counting the wraps the host time implies.
///
/// Outliers and resets. Once the window spans `settle_ns`, a frame more than
/// `outlier_ns` below the line (it arrived before it could have been sent: a bad stamp)
/// is rejected; at any time a frame more than `max_delay_ns` above or below the line,
/// or a device time that goes backwards (no wrap), is rejected too. Rejected frames are
/// not fitted and are returned as r - L (the only bound the host trusts). After
/// `reset_after` rejections in a row the device is taken to have reset (a restart, a
/// time jump, or a sudden drift change): the estimate restarts from those frames, and
/// `resets` counts it. A host stall longer than `max_delay_ns` looks the same and also
/// restarts the estimate (harmless: the next frames are fitted again).
///
/// The limit (what no estimator of this kind can see). A delay every frame shares is
/// indistinguishable from an offset of the device clock: if the fastest frames are never
/// faster than L + X (the jitter's minimum is never reached, or `min_latency_ns` is set
/// too low by X), every estimate is late by X, exactly and forever. Only a better L
/// (measured, or from the transport's specification) removes it. Likewise the first
/// seconds after a (re)start are only as good as the fastest frame seen so far.
///
/// Not thread-safe: one instance per device, called from the thread that reads it.

#include <cstdint>
#include <deque>
#include <vector>

namespace vtp {

class DeviceClockSync {
 public:
  struct Options {
    double ticks_per_s = 1e6;                   ///< the device clock's nominal rate
    std::uint64_t wrap_ticks = 0;               ///< ticks wrap modulo this (0: no wrap)
    std::int64_t min_latency_ns = 0;            ///< L: the fixed transport latency, known
    std::int64_t window_ns = 10'000'000'000;    ///< points older than this are forgotten
    std::int64_t anchor_ns = 1'000'000'000;     ///< the line is the hull edge this far back
    std::int64_t bin_ns = 10'000'000;           ///< one point (the lowest) per bin
    std::int64_t settle_ns = 1'000'000'000;     ///< span before early outliers are rejected
    std::int64_t outlier_ns = 500'000;          ///< below the settled line by more: rejected
    std::int64_t max_delay_ns = 1'000'000'000;  ///< off the line by more: rejected
    int reset_after = 4;                        ///< rejections in a row that mean a reset
  };

  struct Counters {
    std::uint64_t frames = 0;          ///< calls of HostNs
    std::uint64_t fitted = 0;          ///< frames that entered the fit
    std::uint64_t early_outliers = 0;  ///< rejected: below the line (impossible delay)
    std::uint64_t late_outliers = 0;   ///< rejected: far above the line, or time backwards
    std::uint64_t resets = 0;          ///< restarts after `reset_after` rejections
    std::uint64_t wraps = 0;           ///< tick wrap-arounds unwrapped
  };

  DeviceClockSync() : DeviceClockSync(Options{}) {}
  explicit DeviceClockSync(Options options);

  /// The host steady time (ns) at which the device sampled the frame stamped
  /// `device_ticks`, received at `receive_host_ns`; never later than receive - L.
  std::int64_t HostNs(std::uint64_t device_ticks, std::int64_t receive_host_ns);

  /// Forgets everything but the counters (e.g. after reopening the device).
  void Reset();

  const Counters& counters() const { return counters_; }
  const Options& options() const { return options_; }
  /// The device clock's rate error against the host's, as fitted (ppm; + = fast).
  double drift_ppm() const;
  /// Bins in the window, and the vertices of their lower hull.
  std::size_t window_bins() const { return bins_.size(); }
  std::size_t hull_size() const { return hull_.size(); }

 private:
  struct Point {
    double x = 0;  ///< device time since the segment origin, ns
    double y = 0;  ///< receive time - x - origin, ns
  };
  struct Pending {
    std::uint64_t ticks = 0;
    std::int64_t receive_ns = 0;
  };

  void Start(std::uint64_t ticks, std::int64_t receive_ns);
  /// The unwrapped device time (ns since the origin) of `ticks`, or false if it went
  /// backwards (no wrap). Does not commit the new last tick.
  bool Unwrap(std::uint64_t ticks, std::int64_t receive_ns, std::uint64_t* rel_ticks,
              std::uint64_t* wraps) const;
  void Fit(const Point& p, std::uint64_t rel_ticks, std::uint64_t ticks, std::int64_t receive_ns);
  void Rehull() const;
  /// The fitted residual line at `x` (requires a point in the window).
  double LineAt(double x) const;
  std::int64_t Estimate(double x) const;

  Options options_;
  Counters counters_;
  bool started_ = false;
  std::int64_t origin_host_ns_ = 0;   ///< receive time of the segment's first frame
  std::uint64_t last_ticks_ = 0;      ///< raw ticks of the last fitted frame
  std::uint64_t last_rel_ticks_ = 0;  ///< its unwrapped ticks since the origin
  std::int64_t last_receive_ns_ = 0;
  std::deque<Point> bins_;           ///< the lowest point per bin, in x order
  mutable std::vector<Point> hull_;  ///< lower hull of bins_, rebuilt when used
  mutable bool hull_dirty_ = false;
  double newest_x_ = 0;
  std::vector<Pending> rejected_;  ///< the rejections in a row, replayed on a reset
};

}  // namespace vtp
