// The reset ranges: the densities validate_reset_params accepts are exactly those the layout can place,
// for several road layouts; messages name the field, the value and the range; tiny inflows write no
// flow SUMO would reject.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "episode_layout.hpp"
#include "reset_validation.hpp"

namespace lc {
namespace {

std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "bad_request");
    return e.what();
  }
  return "";
}

ResetParams with_density(double density, bool per_lane) {
  ResetParams p;
  p.seed = 11;
  p.density_veh_per_km = density;
  p.density_per_lane = per_lane;
  return p;
}

TEST(ResetValidation, TheProjectLayoutAcceptsBelow117Point5PerLaneAndUpTo200OverBothLanes) {
  const LayoutConfig config;
  EXPECT_DOUBLE_EQ(free_road_length_m(config), 884.0);
  EXPECT_EQ(max_vehicles_per_lane(config), 117);
  const DensityRange per_lane = density_range(true, config);
  EXPECT_DOUBLE_EQ(per_lane.high_veh_per_km, 117.5);
  EXPECT_FALSE(per_lane.high_included);
  EXPECT_EQ(per_lane.text(), "[0, 117.5)");
  const DensityRange both = density_range(false, config);
  EXPECT_DOUBLE_EQ(both.high_veh_per_km, 200.0);
  EXPECT_TRUE(both.high_included);
  EXPECT_EQ(both.text(), "[0, 200]");
}

TEST(ResetValidation, AcceptedDensitiesAreExactlyThoseTheLayoutPlaces) {
  std::vector<LayoutConfig> configs(4);
  configs[1].buffer_m = 120.0;
  configs[2].road_length_m = 400.0;
  configs[3].min_spacing_m = 20.0;
  configs[3].ego_start_pos_m = 300.0;
  for (std::size_t k = 0; k < configs.size(); ++k) {
    for (bool per_lane : {true, false}) {
      for (double d = 0.0; d <= 200.0; d += 0.25) {
        SCOPED_TRACE("config " + std::to_string(k) + " per_lane " + std::to_string(per_lane) + " density " +
                     std::to_string(d));
        const ResetParams p = with_density(d, per_lane);
        bool accepted = true, placed = true;
        try {
          validate_reset_params(p, configs[k]);
        } catch (const EnvError&) {
          accepted = false;
        }
        try {
          make_episode_layout(p, configs[k]);
        } catch (const EnvError&) {
          placed = false;
        }
        ASSERT_EQ(accepted, placed && d <= kMaxDensityVehPerKm);
      }
    }
  }
}

TEST(ResetValidation, MessagesNameTheFieldTheValueAndTheRange) {
  const LayoutConfig config;
  std::string m = error_message([&] { validate_reset_params(with_density(117.5, true), config); });
  EXPECT_NE(m.find("density_veh_per_km 117.5"), std::string::npos) << m;
  EXPECT_NE(m.find("[0, 117.5) veh/km for density_per_lane=true"), std::string::npos) << m;
  EXPECT_NE(m.find("at most 117 vehicles per lane fit"), std::string::npos) << m;
  m = error_message([&] { validate_reset_params(with_density(200.5, false), config); });
  EXPECT_NE(m.find("density_veh_per_km 200.5 is outside the accepted range [0, 200]"), std::string::npos) << m;
  m = error_message([&] { validate_reset_params(with_density(-0.001, false), config); });
  EXPECT_NE(m.find("density_veh_per_km -0.001"), std::string::npos) << m;
  m = error_message([&] { validate_reset_params(with_density(std::nan(""), true), config); });
  EXPECT_NE(m.find("density_veh_per_km nan"), std::string::npos) << m;
  for (double t : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    ResetParams p;
    p.time_limit_s = t;
    m = error_message([&] { validate_reset_params(p, config); });
    EXPECT_NE(m.find("time_limit_s"), std::string::npos) << m;
    EXPECT_NE(m.find("finite number > 0"), std::string::npos) << m;
  }
  ResetParams tiny;
  tiny.time_limit_s = std::numeric_limits<double>::denorm_min();
  EXPECT_NO_THROW(validate_reset_params(tiny, config));
  tiny.seed = std::numeric_limits<std::uint64_t>::max();
  tiny.ego_driver = EgoDriver::kSumo;
  EXPECT_NO_THROW(validate_reset_params(tiny, config));
}

TEST(ResetValidation, EgoLaneChangeModeOutside0To4095IsRefused) {
  const LayoutConfig config;
  for (int mode : {-1, 4096, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()}) {
    ResetParams p;
    p.ego_lane_change_mode = mode;
    const std::string m = error_message([&] { validate_reset_params(p, config); });
    EXPECT_NE(m.find("ego_lane_change_mode " + std::to_string(mode)), std::string::npos) << m;
    EXPECT_NE(m.find("an integer in [0, 4095]"), std::string::npos) << m;
  }
  for (int mode : {0, 512, 4095}) {
    ResetParams p;
    p.ego_lane_change_mode = mode;
    EXPECT_NO_THROW(validate_reset_params(p, config)) << mode;
  }
  EXPECT_EQ(ResetParams{}.ego_lane_change_mode, 0);
}

TEST(ResetValidation, AccelLagAlphaOutside0To1AndNegativeOrNonFiniteJerkWeightAreRefused) {
  const LayoutConfig config;
  const double inf = std::numeric_limits<double>::infinity();
  for (double alpha : {0.0, -0.1, 1.0 + 1e-12, 2.0, inf, std::nan("")}) {
    ResetParams p;
    p.accel_lag_alpha = alpha;
    const std::string m = error_message([&] { validate_reset_params(p, config); });
    EXPECT_NE(m.find("accel_lag_alpha "), std::string::npos) << m;
    EXPECT_NE(m.find("a number in (0, 1]"), std::string::npos) << m;
  }
  EXPECT_NE(error_message([] {
              ResetParams p;
              p.accel_lag_alpha = 1.5;
              validate_reset_params(p, LayoutConfig{});
            }).find("accel_lag_alpha 1.5 is outside"),
            std::string::npos);
  for (double weight : {-1e-9, -0.005, -inf, inf, std::nan("")}) {
    ResetParams p;
    p.jerk_weight = weight;
    const std::string m = error_message([&] { validate_reset_params(p, config); });
    EXPECT_NE(m.find("jerk_weight "), std::string::npos) << m;
    EXPECT_NE(m.find("a finite number >= 0"), std::string::npos) << m;
  }
  for (double alpha : {std::numeric_limits<double>::denorm_min(), 0.1, 0.5, 1.0})
    for (double weight : {0.0, 0.005, 0.05, 1e6}) {
      ResetParams p;
      p.accel_lag_alpha = alpha;
      p.jerk_weight = weight;
      EXPECT_NO_THROW(validate_reset_params(p, config)) << alpha << " " << weight;
      p.ego_driver = EgoDriver::kSumo;  // served with SUMO's driver too (it ignores the lag)
      EXPECT_NO_THROW(validate_reset_params(p, config)) << alpha << " " << weight;
    }
  ResetParams sumo_driver;
  sumo_driver.ego_driver = EgoDriver::kSumo;
  sumo_driver.accel_lag_alpha = 0.0;  // refused whoever drives
  EXPECT_NE(error_message([&] { validate_reset_params(sumo_driver, config); }).find("accel_lag_alpha 0 "),
            std::string::npos);
  EXPECT_EQ(ResetParams{}.accel_lag_alpha, 1.0);
  EXPECT_EQ(ResetParams{}.jerk_weight, 0.005);
}

TEST(ResetValidation, AnInflowThatRoundsToZeroWritesNoFlowAndAnyOtherWritesOne) {
  const LayoutConfig config;
  for (double d : {1e-320, 1e-9, 2.9e-5}) {
    const std::string xml = route_file_xml(make_episode_layout(with_density(d, true), config), config, "ego");
    EXPECT_EQ(xml.find("<flow"), std::string::npos) << d << "\n" << xml;
    EXPECT_EQ(xml.find("probability=\"0.000000\""), std::string::npos) << d;
  }
  const std::string xml = route_file_xml(make_episode_layout(with_density(3.1e-5, true), config), config, "ego");
  EXPECT_NE(xml.find("probability=\"0.000001\""), std::string::npos) << xml;
  const std::string usual = route_file_xml(make_episode_layout(with_density(15.0, true), config), config, "ego");
  EXPECT_NE(usual.find("probability=\"0.250050\""), std::string::npos) << "unchanged for the usual densities";
}

}  // namespace
}  // namespace lc
