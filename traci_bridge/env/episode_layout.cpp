#include "episode_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace lc {
namespace {

// SplitMix64: a small generator whose output is fixed by its definition on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  // Next 64 random bits.
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;  // generator state
};

// A stretch of road where a placed vehicle's front bumper may be: [lo_m, hi_m].
struct Segment {
  double lo_m;  // lowest front position, m
  double hi_m;  // highest front position, m
};

std::string format_m(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", value);
  return buf;
}

// Allowed front positions: a bumper-to-bumper gap of at least buffer_m to the ego, behind or ahead.
std::vector<Segment> free_segments(const LayoutConfig& config) {
  const double len = config.vehicle_length_m;
  std::vector<Segment> segments;
  const double behind_hi = config.ego_start_pos_m - len - config.buffer_m;  // other front <= ego rear - buffer
  const double ahead_lo = config.ego_start_pos_m + config.buffer_m + len;   // other rear >= ego front + buffer
  const double road_hi = config.road_length_m - 1.0;                        // keep clear of the road's end
  if (behind_hi >= len) segments.push_back({len, behind_hi});
  if (road_hi >= ahead_lo) segments.push_back({ahead_lo, road_hi});
  return segments;
}

}  // namespace

double free_road_length_m(const LayoutConfig& config) {
  double available_m = 0.0;
  for (const auto& s : free_segments(config)) available_m += s.hi_m - s.lo_m;
  return available_m;
}

int max_vehicles_per_lane(const LayoutConfig& config) {
  // n vehicles fit when available / n >= min_spacing (the placement's rule below).
  const double available_m = free_road_length_m(config);
  int n = static_cast<int>(std::floor(available_m / config.min_spacing_m));
  while (n > 0 && available_m / n < config.min_spacing_m) --n;
  while (available_m / (n + 1) >= config.min_spacing_m) ++n;
  return n;
}

int traffic_count(const ResetParams& params, const LayoutConfig& config) {
  if (!std::isfinite(params.density_veh_per_km) || params.density_veh_per_km < 0.0)
    throw EnvError("bad_request", "reset: density_veh_per_km must be a finite number >= 0");
  const double per_road = params.density_veh_per_km * config.road_length_m / 1000.0;
  if (params.density_per_lane) return config.lanes * static_cast<int>(std::lround(per_road));
  return static_cast<int>(std::lround(per_road));
}

EpisodeLayout make_episode_layout(const ResetParams& params, const LayoutConfig& config) {
  const int total = traffic_count(params, config);
  SplitMix64 rng(params.seed);
  EpisodeLayout layout;
  layout.sumo_seed = static_cast<std::int64_t>(rng.next() % 2147483647ULL);
  layout.ego_lane = static_cast<int>(rng.next() % static_cast<std::uint64_t>(config.lanes));
  layout.ego_pos_m = config.ego_start_pos_m;

  // Vehicles per lane: equal shares, the remainder to lanes drawn from the seed.
  std::vector<int> per_lane(config.lanes, total / config.lanes);
  for (int extra = total % config.lanes; extra > 0;) {
    const int lane = static_cast<int>(rng.next() % static_cast<std::uint64_t>(config.lanes));
    if (per_lane[lane] == total / config.lanes) {
      ++per_lane[lane];
      --extra;
    }
  }

  const std::vector<Segment> segments = free_segments(config);
  const double available_m = free_road_length_m(config);

  for (int lane = 0; lane < config.lanes; ++lane) {
    const int n = per_lane[lane];
    if (n == 0) continue;
    // Stratified placement: one vehicle per slot of width w, jittered inside its slot so that
    // neighbours are at least min_spacing_m apart.
    const double slot_m = available_m / n;
    if (slot_m < config.min_spacing_m) {
      throw EnvError("bad_request", "reset: density " + format_m(params.density_veh_per_km) +
                                        " veh/km does not fit: " + std::to_string(n) + " vehicles on lane " +
                                        std::to_string(lane) + " need " + format_m(config.min_spacing_m) +
                                        " m each, " + format_m(available_m) + " m are free");
    }
    for (int i = 0; i < n; ++i) {
      double u = i * slot_m + rng.uniform() * (slot_m - config.min_spacing_m);
      double pos = 0.0;
      for (const auto& s : segments) {
        const double span = s.hi_m - s.lo_m;
        if (u <= span) {
          pos = s.lo_m + u;
          break;
        }
        u -= span;
        pos = s.hi_m;
      }
      layout.traffic.push_back({"veh_" + std::to_string(lane) + "_" + std::to_string(i), lane, pos});
    }
  }

  const double density_lane = params.density_per_lane ? params.density_veh_per_km
                                                      : params.density_veh_per_km / config.lanes;
  layout.inflow_per_s_per_lane = std::min(1.0, density_lane / 1000.0 * config.flow_speed_mps);
  return layout;
}

std::string route_file_xml(const EpisodeLayout& layout, const LayoutConfig& config, const std::string& ego_type) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<routes>\n";
  out << "    <route id=\"main\" edges=\"" << config.edge_id << "\"/>\n";
  const std::string speed = format_m(config.depart_speed_mps);
  out << "    <vehicle id=\"ego\" type=\"" << ego_type << "\" route=\"main\" depart=\"0\" departLane=\""
      << layout.ego_lane << "\" departPos=\"" << format_m(layout.ego_pos_m) << "\" departSpeed=\"" << speed
      << "\" insertionChecks=\"none\"/>\n";
  for (const auto& v : layout.traffic) {
    out << "    <vehicle id=\"" << v.id << "\" type=\"traffic\" route=\"main\" depart=\"0\" departLane=\""
        << v.lane << "\" departPos=\"" << format_m(v.pos_m) << "\" departSpeed=\"" << speed
        << "\" insertionChecks=\"none\"/>\n";
  }
  char prob[32];
  std::snprintf(prob, sizeof prob, "%.6f", layout.inflow_per_s_per_lane);
  // SUMO quits on a flow probability of 0 ("Invalid repetition probability"): a rate that rounds to 0 has no flow.
  if (layout.inflow_per_s_per_lane > 0.0 && std::string(prob) != "0.000000") {
    for (int lane = 0; lane < config.lanes; ++lane) {
      out << "    <flow id=\"inflow_" << lane << "\" type=\"traffic\" route=\"main\" begin=\""
          << format_m(config.flow_begin_s) << "\" end=\"1000000\" probability=\"" << prob
          << "\" departLane=\"" << lane << "\" departPos=\"base\" departSpeed=\"max\"/>\n";
    }
  }
  out << "</routes>\n";
  return out.str();
}

}  // namespace lc
