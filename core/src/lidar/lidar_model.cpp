// The built-in LiDAR model table (core/lidar_model.hpp). Every default names its source; the ones
// that are assumptions say so, and docs/simulator.md repeats them with the measured fields of view.
#include "mfcalib/core/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "mfcalib/core/error.hpp"

namespace mfcalib {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFwhmToSigma = 2.3548200450309493;  // 2 sqrt(2 ln 2)
constexpr double kSpeedOfLight = 299792458.0;

Eigen::Vector3d elevated(double elevation_deg) {
  const double e = elevation_deg * kPi / 180.0;
  return {std::cos(e), 0.0, std::sin(e)};
}

/// `count` incident beams in one vertical column, evenly spaced, the outer ones at +-half_span.
std::vector<Eigen::Vector3d> beamColumn(int count, double half_span_deg) {
  std::vector<Eigen::Vector3d> beams;
  for (int b = 0; b < count; ++b)
    beams.push_back(elevated(count == 1 ? 0.0 : half_span_deg * (2.0 * b - (count - 1)) / (count - 1)));
  return beams;
}

// Livox sensors: 0.28 x 0.03 degree beam (Livox datasheets list 0.28 deg vertical x 0.03 deg
// horizontal for Avia, Mid-40, Mid-70 and Horizon), treated as FWHM (sensor-facts.md).
BeamModel livoxBeam() {
  BeamModel b;
  b.divergence_vertical_deg = 0.28;
  b.divergence_horizontal_deg = 0.03;
  return b;
}

LidarModel avia() {
  LidarModel m;
  m.name = "avia";
  m.description = "Livox Avia: 3-prism Risley rosette, 6 channels, 70.4 x 77.2 deg, 240k pts/s";
  m.kind = LidarModel::Kind::kRisley;
  m.points_per_second = 240000.0;  // datasheet (first or strongest return)
  m.fov_horizontal_deg = 70.4;     // datasheet (non-repetitive scanning)
  m.fov_vertical_deg = 77.2;
  m.range_sigma_m = 0.02;  // datasheet: 2 cm (1 sigma at 20 m)
  m.min_range_m = 1.0;     // datasheet blind zone (about 1 m)
  m.max_range_m = 450.0;   // datasheet: 450 m at 80% reflectivity
  m.detection_range_10pct_m = 190.0;  // datasheet: 190 m at 10% reflectivity
  m.pulse_width_ns = 4.0;  // assumption: not published; typical 905 nm ToF pulse
  m.beam = livoxBeam();
  // HELIOS++ prism parameters (sensor-facts.md).
  m.prisms = {{30.8856, 1.51, -131.5463, 0.0, true},
              {29.7735, 1.51, 40.8032, 0.0, true},
              {3.1351, 1.51, 213.1611, 0.0, true}};
  // Assumption: the six channels' incident directions are not public. A vertical column of six
  // beams 1.232 deg apart (outer ones at +-3.08 deg) widens the on-axis 70.4 deg circle of these
  // prisms to the datasheet's 77.2 deg along z while keeping about 70.6 deg along y.
  m.incident_beams = beamColumn(6, 3.08);
  m.sources =
      "rate, FOV, range precision, blind zone, divergence: Livox Avia datasheet; prisms: HELIOS++; "
      "assumed: incident beam column (+-3.08 deg), pulse width 4 ns, divergence as FWHM";
  return m;
}

LidarModel mid40() {
  LidarModel m;
  m.name = "mid40";
  m.description = "Livox Mid-40: 2-prism Risley rosette, 38.4 deg circle, 100k pts/s";
  m.kind = LidarModel::Kind::kRisley;
  m.points_per_second = 100000.0;  // datasheet
  m.fov_horizontal_deg = 38.4;     // datasheet: 38.4 deg circular
  m.fov_vertical_deg = 38.4;
  m.range_sigma_m = 0.02;  // datasheet: 2 cm at 20 m
  m.min_range_m = 1.0;     // datasheet: 1 m minimal detection range
  m.max_range_m = 260.0;   // datasheet: 260 m at 80%
  m.detection_range_10pct_m = 90.0;  // datasheet: 90 m at 10%
  m.beam = livoxBeam();
  m.prisms = {{18.7481, 1.51, -121.5657, 0.0, true}, {17.9634, 1.51, 77.7430, 0.0, true}};
  m.incident_beams = {Eigen::Vector3d::UnitX()};  // one laser
  m.sources = "rate, FOV, precision, ranges, divergence: Livox Mid-40 datasheet; prisms: HELIOS++; "
              "assumed: pulse width 4 ns";
  return m;
}

LidarModel mid70() {
  LidarModel m = mid40();
  m.name = "mid70";
  m.description = "Livox Mid-70: 2-prism Risley rosette, 70.4 deg circle, 100k pts/s";
  m.fov_horizontal_deg = 70.4;  // datasheet: 70.4 deg circular
  m.fov_vertical_deg = 70.4;
  m.min_range_m = 0.05;  // datasheet: 5 cm minimal detection range
  // Assumption: prism parameters are not public. The Mid-40 design with both wedges scaled by
  // 1.742 (32.659 / 31.292 deg) and the same rotation rates gives the 70.4 deg circle.
  m.prisms = {{32.6592, 1.51, -121.5657, 0.0, true}, {31.2922, 1.51, 77.7430, 0.0, true}};
  m.sources = "rate, FOV, precision, ranges, divergence: Livox Mid-70 datasheet; "
              "assumed: prisms (Mid-40 wedges x 1.742, Mid-40 rates), pulse width 4 ns";
  return m;
}

LidarModel horizon() {
  LidarModel m;
  m.name = "horizon";
  m.description = "Livox Horizon: 5-channel Risley line scan, 81.7 x 25.1 deg, 240k pts/s";
  m.kind = LidarModel::Kind::kRisley;
  m.points_per_second = 240000.0;  // datasheet
  m.fov_horizontal_deg = 81.7;     // datasheet
  m.fov_vertical_deg = 25.1;
  m.range_sigma_m = 0.02;  // datasheet: 2 cm at 20 m
  m.min_range_m = 0.5;     // datasheet: 0.5 m minimal detection range
  m.max_range_m = 260.0;   // datasheet: 260 m at 80%
  m.detection_range_10pct_m = 90.0;  // datasheet: 90 m at 10%
  m.beam = livoxBeam();
  // Assumption (prisms not public): two equal wedges counter-rotating at exactly opposite rates
  // sweep a horizontal line (81.7 deg); a thin third wedge at a non-commensurate rate spreads each
  // channel's line by a few degrees; five channels stacked vertically (+-9.41 deg) fill 25.1 deg.
  m.prisms = {{32.8, 1.51, -50.0, 0.0, true}, {32.8, 1.51, 50.0, 0.0, true}, {5.0, 1.51, 213.1611, 0.0, true}};
  m.incident_beams = beamColumn(5, 9.41);
  m.sources = "rate, FOV, precision, ranges, divergence: Livox Horizon datasheet; "
              "assumed: prisms, rates and beam column (tuned to the FOV), pulse width 4 ns";
  return m;
}

LidarModel spinning(const std::string& name, const std::string& description, std::vector<double> rings,
                    double divergence_deg, double range_sigma_m, double detection_range_m,
                    const std::string& sources) {
  LidarModel m;
  m.name = name;
  m.description = description;
  m.kind = LidarModel::Kind::kSpinning;
  std::sort(rings.begin(), rings.end(), std::greater<double>());  // top to bottom
  m.ring_elevations_deg = rings;
  m.rotation_hz = 10.0;
  // 1800 firings per revolution (0.2 deg azimuth step at 10 Hz), all rings per firing.
  m.points_per_second = static_cast<double>(rings.size()) * 1800.0 * m.rotation_hz;
  m.fov_horizontal_deg = 360.0;
  m.fov_vertical_deg = rings.front() - rings.back();
  m.range_sigma_m = range_sigma_m;
  m.min_range_m = 0.5;
  m.max_range_m = 200.0;
  m.detection_range_10pct_m = detection_range_m;
  m.pulse_width_ns = 6.0;  // assumption
  m.beam.divergence_vertical_deg = divergence_deg;
  m.beam.divergence_horizontal_deg = divergence_deg;
  m.sources = sources;
  return m;
}

std::vector<double> uniformRings(int count, double top_deg, double bottom_deg) {
  std::vector<double> r;
  for (int i = 0; i < count; ++i) r.push_back(top_deg + (bottom_deg - top_deg) * i / (count - 1));
  return r;
}

/// Pandar64-like: 64 rings from +14.9 to -24.9 degrees, 48 of them 1/6 degree apart near the horizon.
std::vector<double> pandar64LikeRings() {
  std::vector<double> r = {14.9, 11.0, 8.0, 5.0, 3.0, 2.0};
  for (int i = 0; i < 48; ++i) r.push_back(1.8333 - i / 6.0);  // +1.83 .. -6.0
  for (double e : {-7.0, -8.0, -9.0, -10.0, -11.0, -12.0, -13.0, -14.0, -19.0, -24.9}) r.push_back(e);
  return r;
}

/// 128 rings from +15 to -25 degrees, 96 of them 1/8 degree apart near the horizon.
std::vector<double> rings128() {
  std::vector<double> r = uniformRings(16, 15.0, 2.5);
  for (int i = 0; i < 96; ++i) r.push_back(2.375 - i * 0.125);  // +2.375 .. -9.5
  for (double e : uniformRings(16, -10.5, -25.0)) r.push_back(e);
  return r;
}

std::map<std::string, LidarModel> buildTable() {
  std::map<std::string, LidarModel> t;
  for (const LidarModel& m : {avia(), mid40(), mid70(), horizon()}) t[m.name] = m;
  t["spin16"] = spinning("spin16", "generic 16-ring spinning LiDAR (VLP-16-like, -15..+15 deg, 2 deg apart)",
                         uniformRings(16, 15.0, -15.0), 0.17, 0.03, 100.0,
                         "rings: VLP-16 datasheet; assumed: divergence 0.17 deg, 10% range 100 m");
  t["spin32"] = spinning("spin32", "generic 32-ring spinning LiDAR (HDL-32E-like, +10.67..-30.67 deg)",
                         uniformRings(32, 10.67, -30.67), 0.15, 0.02, 100.0,
                         "rings: HDL-32E datasheet (1.33 deg spacing); assumed: divergence, ranges");
  t["spin64"] = spinning("spin64", "generic 64-ring spinning LiDAR (Pandar64-like, +14.9..-24.9 deg, finer near 0)",
                         pandar64LikeRings(), 0.15, 0.02, 200.0,
                         "extent: Pandar64 datasheet; assumed: ring spacing (1/6 deg band), divergence");
  t["spin128"] = spinning("spin128", "generic 128-ring spinning LiDAR (+15..-25 deg, 1/8 deg near 0)",
                          rings128(), 0.1, 0.02, 200.0, "assumed: the whole ring table and divergence");
  return t;
}

const std::map<std::string, LidarModel>& table() {
  static const std::map<std::string, LidarModel> t = buildTable();
  return t;
}

}  // namespace

double BeamModel::sigmaVerticalRad() const {
  const double full = divergence_vertical_deg * kPi / 180.0;
  return divergence_is_fwhm ? full / kFwhmToSigma : full / 4.0;
}

double BeamModel::sigmaHorizontalRad() const {
  const double full = divergence_horizontal_deg * kPi / 180.0;
  return divergence_is_fwhm ? full / kFwhmToSigma : full / 4.0;
}

double BeamModel::sigmaAlongRad(double angle_from_vertical_rad) const {
  const double sv = sigmaVerticalRad() * std::cos(angle_from_vertical_rad);
  const double sh = sigmaHorizontalRad() * std::sin(angle_from_vertical_rad);
  return std::sqrt(sv * sv + sh * sh);
}

double LidarModel::pulseResolutionM() const { return kSpeedOfLight * pulse_width_ns * 1e-9 / 2.0; }

int LidarModel::channels() const {
  return static_cast<int>(kind == Kind::kRisley ? incident_beams.size() : ring_elevations_deg.size());
}

void LidarModel::check() const {
  const std::string who = "lidar model '" + name + "': ";
  auto fail = [&](const std::string& what) { throw Error(who + what); };
  if (!(points_per_second > 0.0)) fail("points_per_second must be positive");
  if (!(range_sigma_m >= 0.0)) fail("range_sigma_m must be >= 0");
  if (!(min_range_m >= 0.0 && max_range_m > min_range_m)) fail("need 0 <= min_range_m < max_range_m");
  if (!(pulse_width_ns > 0.0)) fail("pulse_width_ns must be positive");
  if (!(detection_range_10pct_m > 0.0)) fail("detection_range_10pct_m must be positive");
  if (!(beam.divergence_vertical_deg >= 0.0 && beam.divergence_horizontal_deg >= 0.0))
    fail("beam divergences must be >= 0");
  if (!(beam.tail_sigmas >= 1.0 && beam.tail_sigmas <= 6.0)) fail("beam.tail_sigmas must be in [1, 6]");
  if (kind == Kind::kRisley) {
    if (prisms.empty()) fail("a Risley model needs at least one prism");
    if (incident_beams.empty()) fail("a Risley model needs at least one incident beam");
    for (const RisleyPrism& p : prisms)
      if (!(p.refractive_index > 1.0) || !(p.wedge_deg >= 0.0 && p.wedge_deg < 60.0))
        fail("prism wedge must be in [0, 60) deg and refractive index > 1");
    for (const Eigen::Vector3d& b : incident_beams)
      if (!(b.norm() > 0.0) || !b.allFinite()) fail("incident beams must be non-zero finite vectors");
  } else {
    if (ring_elevations_deg.empty()) fail("a spinning model needs ring elevations");
    if (!(rotation_hz > 0.0)) fail("rotation_hz must be positive");
  }
}

const LidarModel& lidarModel(const std::string& name) {
  const auto& t = table();
  const auto it = t.find(name);
  if (it == t.end()) {
    std::ostringstream os;
    os << "unknown lidar model '" << name << "' (known:";
    for (const auto& [key, model] : t) os << " " << key;
    os << ")";
    throw Error(os.str(), ExitCode::kUsage);
  }
  return it->second;
}

std::vector<std::string> lidarModelNames() {
  std::vector<std::string> names;
  for (const auto& [key, model] : table()) names.push_back(key);
  return names;
}

std::string returnModeName(ReturnMode m) {
  switch (m) {
    case ReturnMode::kStrongest: return "strongest";
    case ReturnMode::kFirst: return "first";
    case ReturnMode::kDual: return "dual";
  }
  return "strongest";
}

ReturnMode parseReturnMode(const std::string& name) {
  if (name == "strongest") return ReturnMode::kStrongest;
  if (name == "first") return ReturnMode::kFirst;
  if (name == "dual") return ReturnMode::kDual;
  throw Error("unknown return mode '" + name + "' (known: strongest, first, dual)", ExitCode::kUsage);
}

}  // namespace mfcalib
