#pragma once
/// @file
/// In-process payloads of the tactile path: plain, fixed-capacity structs, so a frame
/// moves through a ring without allocating. Algorithms take a TaxelGrid view instead,
/// so that they (and their benchmarks) work on arrays of any size.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace vtp {

/// Largest array a frame holds (32 × 32 taxels).
inline constexpr int kMaxTaxels = 1024;

/// What a frame's values mean.
enum class TactileUnit : std::uint8_t {
  kRawCounts,   ///< ADC counts as the sensor reports them
  kPressurePa,  ///< calibrated pressure on each taxel, Pa
};

/// The sensor's surface: flat, or wrapped around a cylinder along the column axis.
enum class TactileLayout : std::uint8_t { kFlat, kCylinder };

/// One reading of a tactile array, row-major.
struct TactileFrame {
  static constexpr std::string_view kTypeName = "TactileFrame";
  std::uint32_t sensor_id = 0;
  std::int32_t rows = 0;
  std::int32_t cols = 0;
  double pitch_m = 0;
  TactileUnit unit = TactileUnit::kRawCounts;
  TactileLayout layout = TactileLayout::kFlat;
  double radius_m = 0;  ///< cylinder radius (kCylinder only)
  std::array<float, kMaxTaxels> values{};

  int size() const { return rows * cols; }
  float& at(int row, int col) { return values[static_cast<std::size_t>(row * cols + col)]; }
  float at(int row, int col) const { return values[static_cast<std::size_t>(row * cols + col)]; }
};

/// A read-only view of a rows × cols taxel array, row-major.
struct TaxelGrid {
  int rows = 0;
  int cols = 0;
  double pitch_m = 0;
  std::span<const float> values;

  float at(int row, int col) const { return values[static_cast<std::size_t>(row * cols + col)]; }
  static TaxelGrid Of(const TactileFrame& f) {
    return {f.rows, f.cols, f.pitch_m,
            std::span<const float>(f.values.data(), static_cast<std::size_t>(f.size()))};
  }
};

/// What a simulator knows to be true about the contacts on an array at one instant.
/// Positions are on the sensor surface, metres from the centre of taxel (0, 0): x along
/// columns, y along rows (on a cylinder, x is arc length).
struct ContactTruth {
  static constexpr std::string_view kTypeName = "ContactTruth";
  static constexpr int kMaxContacts = 4;
  struct Contact {
    double x_m = 0;
    double y_m = 0;
    double force_n = 0;
    double orientation_rad = 0;  ///< major axis from +x, in (−π/2, π/2]
    double area_m2 = 0;
    bool slipping = false;
    std::int32_t id = 0;   ///< which indenter of the simulator (0 = the primary one)
    double shear_x_n = 0;  ///< tangential load on the sensor
    double shear_y_n = 0;
    double velocity_x_m_s = 0;  ///< centre velocity on the surface
    double velocity_y_m_s = 0;
  };
  std::int32_t count = 0;
  std::array<Contact, kMaxContacts> contacts{};
};

/// Contact features of one frame (ContactFeatures), tracked across frames (ShearSlip).
struct ContactSet {
  static constexpr std::string_view kTypeName = "ContactSet";
  static constexpr int kMaxContacts = 8;
  struct Contact {
    std::int32_t id = 0;  ///< stable across frames while tracked
    double x_m = 0;       ///< pressure-weighted centroid (frame of ContactTruth)
    double y_m = 0;
    double force_n = 0;          ///< total normal force
    double orientation_rad = 0;  ///< major axis from +x, in (−π/2, π/2]
    double eccentricity = 0;     ///< 0 round … 1 line
    double area_m2 = 0;
    double peak_pressure_pa = 0;
    double phi_rad = 0;       ///< object angle on a cylindrical sensor, else 0
    std::int32_t taxels = 0;  ///< taxels in the segment
    double shear_x_m = 0;     ///< centroid displacement since contact was made
    double shear_y_m = 0;
    double velocity_x_m_s = 0;  ///< centroid velocity
    double velocity_y_m_s = 0;
  };
  std::uint32_t sensor_id = 0;
  std::int32_t count = 0;
  std::array<Contact, kMaxContacts> contacts{};
};

/// The object's stiffness class from the force increment ΔF within Δt after touching
/// (optical paper: soft when ΔF < 0.08 N in 0.1 s).
enum class StiffnessClass : std::uint8_t { kUnknown, kSoft, kHard };

/// Flags of the tactile state machine (optical paper): SEARCH, MOVE, TOUCH, SLIP, OVER.
enum TactileFlag : std::uint32_t {
  kFlagSearch = 1u << 0,  ///< no contact yet
  kFlagMove = 1u << 1,    ///< moving toward contact
  kFlagTouch = 1u << 2,   ///< in contact
  kFlagSlip = 1u << 3,    ///< slipping
  kFlagOver = 1u << 4,    ///< force above the high limit
};

/// An event: contact made or broken, slip started or ended, a flag changed.
struct TactileEvent {
  static constexpr std::string_view kTypeName = "TactileEvent";
  enum class Kind : std::uint8_t { kContactMade, kContactBroken, kSlipStarted, kSlipEnded, kOver };
  std::uint32_t sensor_id = 0;
  Kind kind = Kind::kContactMade;
  std::int32_t contact_id = 0;
  std::uint32_t flags = 0;  ///< TactileFlag bits after the event
  double force_n = 0;
};

}  // namespace vtp
