// Footprint-averaged foreground and background at an edge (beam_surfaces.hpp).
#include "validate/beam_surfaces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/beam.hpp"

namespace mfcalib::validate {
namespace {

struct Return {
  double weight, amplitude, range;  ///< footprint weight, reflectivity x cos / r^2, metres
};
struct Echo {
  double amplitude = 0.0, range = 0.0;
};

// The echo of returns [begin, end) (sorted by range or not): the peak of their waveform, each return
// a Gaussian pulse of range sigma sigma_r scaled by weight x amplitude, as the simulator's echo.hpp
// forms it, per unit of the surface's footprint share `share`; its range the weighted mean range.
// The peak, not a closed form: a dim lid seen at grazing incidence spreads its returns evenly over a
// metre, whose peak is 28% below that of a Gaussian spread of the same variance.
Echo echoOf(const std::vector<Return>& r, std::size_t begin, std::size_t end, double share, double sigma_r) {
  double e = 0, w = 0, wr = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = begin; k < end; ++k) {
    e += r[k].weight * r[k].amplitude, w += r[k].weight, wr += r[k].weight * r[k].range;
    lo = std::min(lo, r[k].range), hi = std::max(hi, r[k].range);
  }
  Echo out;
  out.range = wr / w;
  if (!(e > 0) || !(share > 0)) return out;
  const double k2 = 0.5 / (sigma_r * sigma_r);
  const auto wave = [&](double x) {
    double v = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      const double u = x - r[k].range;
      v += r[k].weight * r[k].amplitude * std::exp(-u * u * k2);
    }
    return v;
  };
  // Coarse scan at sigma_r / 8 (the peak is then within 0.8% of its height), then golden-section
  // search in the two steps around it, one waveform evaluation per step, to 1e-4 sigma_r.
  const double step = sigma_r / 8.0;
  double best_x = lo, best = wave(lo);
  for (double x = lo + step; x <= hi + 0.5 * step; x += step) {
    const double v = wave(x);
    if (v > best) best = v, best_x = x;
  }
  constexpr double kInvPhi = 0.6180339887498949;
  double a = best_x - step, b = best_x + step;
  double m1 = b - kInvPhi * (b - a), m2 = a + kInvPhi * (b - a), w1 = wave(m1), w2 = wave(m2);
  while (b - a > 1e-4 * sigma_r) {
    if (w1 > w2) {
      b = m2, m2 = m1, w2 = w1;
      m1 = b - kInvPhi * (b - a), w1 = wave(m1);
    } else {
      a = m1, m1 = m2, w1 = w2;
      m2 = a + kInvPhi * (b - a), w2 = wave(m2);
    }
  }
  out.amplitude = std::max({best, w1, w2}) / share;
  return out;
}

}  // namespace

void FootprintSamplingOptions::check() const {
  if (half_steps < 1 || half_steps > 50) throw Error("beam study: footprint half_steps must be in [1, 50]");
  if (!(retro_gain >= 1.0)) throw Error("beam study: retro_gain must be >= 1");
  if (!(fg_tolerance_m >= 0.0)) throw Error("beam study: fg_tolerance_m must be >= 0");
  if (!(range_sigma_m > 0.0)) throw Error("beam study: range_sigma_m must be positive");
  if (!(echo_gap_sigmas > 0.0)) throw Error("beam study: echo_gap_sigmas must be positive");
  if (end_iterations < 0 || end_iterations > 50) throw Error("beam study: end_iterations must be in [0, 50]");
  if (across_half_steps < 1 || across_half_steps > 200 || along_half_steps < 1 || along_half_steps > 50)
    throw Error("beam study: footprint across_half_steps must be in [1, 200] and along_half_steps in [1, 50]");
}

namespace {

/// Sub-rays over a pulse's footprint, each with its Gaussian weight.
struct FootprintRays {
  std::vector<sim::Ray> rays;
  std::vector<double> weights;
};

FootprintRays sampleFootprint(const Isometry3d& T_world_lidar, const Eigen::Vector3d& d, const BeamModel& beam,
                              const FootprintSamplingOptions& options, const Eigen::Vector3d& outward) {
  // Footprint axes as the simulator builds them: vertical in the plane of the ray and z, turned by
  // the beam's orientation about the ray.
  Eigen::Vector3d v, h;
  sim::BeamSampler(beam, sim::BeamSamplingOptions{1, false}).axes(d, &v, &h);
  const double sv = beam.sigmaVerticalRad(), sh = beam.sigmaHorizontalRad();

  const int n = options.half_steps;
  const double extent = beam.tail_sigmas;  // the footprint ends at its clip, as the simulator's does
  const double step = extent / n;          // in sigmas
  FootprintRays out;
  const Eigen::Matrix3d R = T_world_lidar.linear();
  const auto addRay = [&](const Eigen::Vector3d& dir, double weight) {
    sim::Ray ray;
    ray.origin = T_world_lidar.translation().cast<float>();
    ray.direction = (R * dir).normalized().cast<float>();
    out.rays.push_back(ray);
    out.weights.push_back(weight);
  };
  const double e2 = extent * extent;
  Eigen::Vector3d across = outward - outward.dot(d) * d;
  if (across.norm() > 1e-9) {
    // Edge-aligned: angular offsets alpha across and beta along, equal cells, each weighted by the
    // elliptical Gaussian at its centre (expressed on the footprint's axes).
    across.normalize();
    const Eigen::Vector3d along = d.cross(across);
    const double s_across = calib::beamSigmaAcross(d, across, beam), s_along = calib::beamSigmaAcross(d, along, beam);
    const int na = options.across_half_steps, nb = options.along_half_steps;
    for (int i = -na; i < na; ++i)
      for (int j = -nb; j < nb; ++j) {
        const double alpha = (i + 0.5) * extent / na * s_across;
        const double beta = (j + 0.5) * extent / nb * s_along;
        const Eigen::Vector3d p = alpha * across + beta * along;
        const double m2 = std::pow(p.dot(v) / sv, 2) + std::pow(p.dot(h) / sh, 2);
        if (m2 > e2) continue;
        addRay(d + std::tan(alpha) * across + std::tan(beta) * along, std::exp(-0.5 * m2));
      }
  } else {
    // Midpoints of the grid's cells: no row or column of samples lies on the edge itself, where a
    // sub-ray of the simulator lands with probability zero but a grid row would hit the foreground's
    // grazing rim (a board's top face, a crate's lid) with the largest Gaussian weight of all.
    for (int i = -n; i < n; ++i)
      for (int j = -n; j < n; ++j) {
        const double a = (i + 0.5) * step, b = (j + 0.5) * step;
        if (a * a + b * b > e2) continue;  // an elliptical footprint
        addRay(d + std::tan(a * sv) * v + std::tan(b * sh) * h, std::exp(-0.5 * (a * a + b * b)));
      }
  }
  return out;
}

/// The strongest of the background's echoes: each range cluster is its own echo.
Echo strongestEcho(std::vector<Return> bg, double w_bg, const FootprintSamplingOptions& options) {
  std::sort(bg.begin(), bg.end(), [](const Return& a, const Return& b) { return a.range < b.range; });
  Echo strongest;
  for (std::size_t begin = 0, k = 1; k <= bg.size(); ++k)
    if (k == bg.size() || bg[k].range - bg[k - 1].range > options.echo_gap_sigmas * options.range_sigma_m) {
      const Echo e = echoOf(bg, begin, k, w_bg, options.range_sigma_m);
      if (e.amplitude > strongest.amplitude) strongest = e;
      begin = k;
    }
  return strongest;
}

}  // namespace

bool footprintSurfaces(const sim::RayCaster& caster, const Isometry3d& T_world_lidar, const Eigen::Vector3d& edge_dir,
                       std::uint32_t fg_object, const BeamModel& beam, const FootprintSamplingOptions& options,
                       calib::EdgeSurfaces* surfaces, double* fg_range_m, const Eigen::Vector3d& outward) {
  const FootprintRays fp = sampleFootprint(T_world_lidar, edge_dir.normalized(), beam, options, outward);
  std::vector<sim::Hit> hits(fp.rays.size());
  caster.intersect(fp.rays.data(), hits.data(), fp.rays.size());
  // The foreground's range at the edge: the central sub-ray's hit on it, else the nearest fg hit.
  double r_edge = 0.0;
  for (const sim::Hit& hit : hits)
    if (hit.hit && hit.object_id == fg_object && (r_edge == 0.0 || hit.distance < r_edge)) r_edge = hit.distance;
  if (!(r_edge > 0.0)) return false;

  // Off the foreground, the footprint may see several surfaces at different ranges (a far wall
  // and the sky, a post and the wall behind it): each range cluster is its own echo, and the
  // strongest one competes with the foreground. Sub-rays into the sky count in the background's
  // share of the footprint but add no energy.
  std::vector<Return> fg, bg;
  double w_bg = 0.0;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const sim::Hit& hit = hits[k];
    const bool on_fg = hit.hit && (hit.object_id == fg_object || hit.distance < r_edge + options.fg_tolerance_m);
    if (!on_fg) w_bg += fp.weights[k];
    if (!hit.hit) continue;
    bool retro = false;
    const double rho = caster.reflectivity(hit, &retro);
    const double cos_i = std::abs(static_cast<double>(hit.normal.dot(fp.rays[k].direction)));
    const double r = hit.distance;
    const double amp = (retro ? rho * options.retro_gain : rho * cos_i) / (r * r);
    (on_fg ? fg : bg).push_back({fp.weights[k], amp, r});
  }
  if (fg.empty()) return false;
  double w_fg = 0.0;
  for (const Return& x : fg) w_fg += x.weight;
  const Echo f = echoOf(fg, 0, fg.size(), w_fg, options.range_sigma_m);
  *surfaces = {};
  *fg_range_m = f.range;
  surfaces->fg_reflectivity = f.amplitude * f.range * f.range;
  if (bg.empty()) {
    surfaces->bg_absent = true;
    return true;
  }
  const Echo strongest = strongestEcho(std::move(bg), w_bg, options);
  surfaces->bg_range = strongest.range;
  surfaces->bg_reflectivity = strongest.amplitude * strongest.range * strongest.range;
  return true;
}

bool predictAtEdge(const sim::RayCaster& caster, const Isometry3d& T_world_lidar, const Eigen::Vector3d& edge_dir,
                   const Eigen::Vector3d& outward, const Eigen::Vector3d& ray, std::uint32_t fg_object,
                   const BeamModel& beam, const FootprintSamplingOptions& options,
                   const calib::BeamCorrectionOptions& prediction, EdgePrediction* out) {
  const Eigen::Vector3d d = edge_dir.normalized();
  const Eigen::Vector3d o = (outward - outward.dot(d) * d).normalized();
  EdgePrediction p;
  if (!footprintSurfaces(caster, T_world_lidar, d, fg_object, beam, options, &p.surfaces, &p.fg_range_m, o)) return false;
  p.inflation_m = calib::predictedInflation(p.fg_range_m, outward, ray, beam, prediction, p.surfaces);
  // g(x) = model(surfaces at x) - x, x the footprint centre's offset beyond the edge (metres at the
  // foreground's range). g(0) is the edge-centred prediction. Where no sub-ray reaches the
  // foreground any more, it cannot be reported: g < 0 there (for inflation; > 0 for erosion).
  struct Sample {
    double x, g;
    EdgePrediction at;
    bool found;  // a sub-ray reached the foreground
  };
  const double sign = p.inflation_m >= 0.0 ? 1.0 : -1.0;
  int budget = options.end_iterations;
  const auto sample = [&](double x) {
    Sample s{x, -sign * std::abs(x), p, false};
    --budget;
    calib::EdgeSurfaces sf;
    double r = 0.0;
    const Eigen::Vector3d centre = (d + std::tan(x / p.fg_range_m) * o).normalized();
    if (!footprintSurfaces(caster, T_world_lidar, centre, fg_object, beam, options, &sf, &r, o)) return s;
    s.at.surfaces = sf;
    s.at.fg_range_m = r;
    s.at.inflation_m = calib::predictedInflation(r, outward, ray, beam, prediction, sf);
    s.g = s.at.inflation_m - x;
    s.found = true;
    ++p.refinements;
    return s;
  };
  if (budget < 2 || p.inflation_m == 0.0) {
    *out = p;
    return true;
  }
  // Bracket: g(0) has the sign of the edge-centred prediction; widen until g changes sign.
  Sample a{0.0, p.inflation_m, p, true};
  Sample b = sample(p.inflation_m);
  for (int k = 0; k < 3 && budget > 0 && b.g * sign > 0.0; ++k) b = sample(1.5 * b.x);
  if (b.g * sign > 0.0) {
    EdgePrediction q = b.found ? b.at : p;  // no change of sign: the farthest prediction that saw the fg
    q.refinements = p.refinements;
    *out = q;
    return true;
  }
  // Regula falsi with the Illinois step (halve the weight of an end kept twice).
  int kept = 0;
  while (budget > 0 && std::abs(b.x - a.x) > 1e-4 * std::abs(p.inflation_m) + 1e-7) {
    const double x = b.x - b.g * (b.x - a.x) / (b.g - a.g);
    const Sample c = sample(x);
    if ((c.g > 0.0) == (b.g > 0.0)) {
      b = c;
      if (++kept >= 2) a.g *= 0.5;
    } else {
      a = b;
      b = c;
      kept = 0;
    }
  }
  const Sample& best = std::abs(a.g) < std::abs(b.g) && a.found && a.x != 0.0 ? a : b;
  EdgePrediction q = best.at;
  q.refinements = p.refinements;
  q.bracketed = true;
  *out = q;
  return true;
}

}  // namespace mfcalib::validate
