// sumo-gui under Xvfb with the bridge's --gui-view (SumoEnvironment with gui_view): the view follows the
// ego at about 150 m of road, a screenshot shows the red ego at the centre, the ego turns orange while
// the TTC cost is 1, an executed lane change adds a cyan ring, and plain sumo with gui_view turns the view
// off without failing an episode.
// ctest labels: gui, sumo. LC_GUI_SCREENSHOT_OUT=FILE keeps a copy of the screenshot.
#include <gtest/gtest.h>
#include <libsumo/libtraci.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "child_process.hpp"
#include "gui_view.hpp"
#include "png_image.hpp"
#include "sumo_environment.hpp"
#include "xvfb_display.hpp"

namespace lc::test {
namespace {

namespace fs = std::filesystem;

std::string scenario_sumocfg() { return std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg"; }

ResetParams params(std::uint64_t seed, double density) {
  ResetParams p;
  p.seed = seed;
  p.density_veh_per_km = density;
  return p;
}

// Pixels of the ego's red (vType colour 255,0,0 as drawn, with shading).
bool is_ego_red(const std::uint8_t* p) { return p[0] > 170 && p[1] < 70 && p[2] < 70; }

class GuiViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    work_dir = (fs::temp_directory_path() / ("lc_gui_" + std::string(info->name()) + "_" + std::to_string(::getpid())))
                   .string();
    fs::create_directories(work_dir);
    display = std::make_unique<XvfbDisplay>(work_dir + "/xvfb.log");
    ::setenv("DISPLAY", display->name().c_str(), 1);
  }

  // Starts sumo-gui (or sumo) on a free port and connects an environment with gui_view on. The delay
  // (ms per simulated second) lets sumo-gui redraw, and so re-centre the tracked ego, on every step.
  void start(const std::string& binary, const std::string& delay = "100") {
    const int port = free_tcp_port();
    sumo = std::make_unique<ChildProcess>(
        std::vector<std::string>{binary, "-c", scenario_sumocfg(), "--remote-port", std::to_string(port), "--start",
                                 "true", "--quit-on-end", "true", "--delay", delay},
        work_dir + "/sumo.log");
    ASSERT_TRUE(sumo->wait_listening(port, 30.0)) << binary << " did not listen; see " << work_dir << "/sumo.log";
    SumoEnvConfig config;
    config.sumo_port = port;
    config.sumocfg_path = scenario_sumocfg();
    config.work_dir = work_dir;
    config.connect_retries = 5;
    config.extra_sumo_args = {"--delay", delay};
    config.gui_view = true;
    env = std::make_unique<SumoEnvironment>(config);
    env->connect();
  }

  void TearDown() override {
    if (env) env->close();
    env.reset();
    sumo.reset();
    display.reset();
    if (!work_dir.empty() && !HasFailure()) fs::remove_all(work_dir);
  }

  std::string work_dir;                   // per-test folder: logs, route files, screenshot
  std::unique_ptr<XvfbDisplay> display;   // the X server
  std::unique_ptr<ChildProcess> sumo;     // sumo-gui or sumo
  std::unique_ptr<SumoEnvironment> env;   // the environment under test
};

TEST(ZoomForWidth, ScalesInverselyWithTheWantedWidth) {
  EXPECT_DOUBLE_EQ(zoom_for_width(100.0, 1200.0, 150.0), 800.0);
  EXPECT_DOUBLE_EQ(zoom_for_width(800.0, 150.0, 300.0), 400.0);
  EXPECT_THROW(zoom_for_width(0.0, 100.0, 150.0), std::invalid_argument);
  EXPECT_THROW(zoom_for_width(100.0, 100.0, -1.0), std::invalid_argument);
}

TEST_F(GuiViewTest, ViewFollowsTheEgoAndAScreenshotShowsItRedAtTheCentre) {
  start("sumo-gui");
  for (int episode = 0; episode < 2; ++episode) {  // the view is set up again after every reset (reload)
    StepResult r = env->reset(params(3 + episode, 10.0));
    for (int i = 0; i < 30; ++i) r = env->step(Action{0.0, kKeepLane});
    EXPECT_EQ(libtraci::GUI::getTrackedVehicle("View #0"), "ego") << "episode " << episode;
    const auto box = libtraci::GUI::getBoundary("View #0");
    ASSERT_EQ(box.value.size(), 2u);
    const double width_m = box.value[1].x - box.value[0].x;
    EXPECT_NEAR(width_m, 150.0, 15.0) << "episode " << episode << ": the view should span about 150 m of road";
    std::printf("episode %d: zoom %.1f, view %.1f m across, centred at x = %.1f m, ego front at %.1f m\n", episode,
                libtraci::GUI::getZoom("View #0"), width_m, 0.5 * (box.value[0].x + box.value[1].x), r.ego_pos_m);
    const double centre_x_m = 0.5 * (box.value[0].x + box.value[1].x);
    EXPECT_NEAR(centre_x_m, r.ego_pos_m, 10.0) << "episode " << episode << ": the view should be centred on the ego";
  }
  const std::string shot = work_dir + "/view.png";
  libtraci::GUI::screenshot("View #0", shot);
  env->step(Action{0.0, kKeepLane});  // sumo-gui writes the screenshot at the end of the step
  for (int i = 0; i < 100 && !(fs::exists(shot) && fs::file_size(shot) > 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(shot)) << "sumo-gui wrote no screenshot";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the write finish
  const RgbImage image = read_png(shot);
  ASSERT_GT(image.width, 300);  // the default window: a view of about 590 x 156 px under Xvfb
  ASSERT_GT(image.height, 100);
  long red = 0, red_near_centre = 0;
  double sum_x = 0.0, sum_y = 0.0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      if (!is_ego_red(image.at(x, y))) continue;
      ++red;
      sum_x += x;
      sum_y += y;
      if (std::abs(x - image.width / 2) < image.width / 10 && std::abs(y - image.height / 2) < image.height / 10)
        ++red_near_centre;
    }
  // A 5 m car across 150 m of a view 590 px wide is about 20 px long and 8 px wide.
  EXPECT_GE(red_near_centre, 40) << "the ego should be drawn red near the centre of " << shot;
  ASSERT_GT(red, 0);
  EXPECT_NEAR(sum_x / static_cast<double>(red), image.width / 2.0, image.width / 10.0) << "the red pixels should be centred";
  EXPECT_NEAR(sum_y / static_cast<double>(red), image.height / 2.0, image.height / 10.0) << "the red pixels should be centred";
  if (const char* out = std::getenv("LC_GUI_SCREENSHOT_OUT")) fs::copy_file(shot, out, fs::copy_options::overwrite_existing);
}

TEST_F(GuiViewTest, EgoTurnsOrangeWhileTheCostIsOneAndRedAfter) {
  start("sumo-gui");
  StepResult r = env->reset(params(5, 18.0));
  bool saw_cost = false, saw_recovery = false;
  for (int i = 0; i < 600 && !(saw_cost && saw_recovery) && !r.terminated && !r.truncated; ++i) {
    // Close in on the leader until the cost is 1, then brake until it is 0 again.
    r = env->step(Action{saw_cost ? -9.8 : 5.0, kKeepLane});
    const libsumo::TraCIColor c = libtraci::Vehicle::getColor("ego");
    if (r.cost > 0.0 && !saw_cost) {
      saw_cost = true;
      EXPECT_EQ(c.r, 255);
      EXPECT_EQ(c.g, 140) << "the ego should be orange while the cost is 1";
      EXPECT_EQ(c.b, 0);
    } else if (saw_cost && r.cost == 0.0) {
      saw_recovery = true;
      EXPECT_EQ(c.r, 255);
      EXPECT_EQ(c.g, 0) << "the ego should be red again once the cost is 0";
    }
  }
  EXPECT_TRUE(saw_cost) << "no step had cost 1 (closing in on the leader at density 18)";
  EXPECT_TRUE(saw_recovery) << "the cost never went back to 0 while braking";
}

TEST_F(GuiViewTest, AnExecutedLaneChangeGetsARing) {
  start("sumo-gui");
  StepResult r = env->reset(params(9, 10.0));
  const std::size_t polygons_before = libtraci::Polygon::getIDList().size();
  bool changed = false;
  for (int i = 0; i < 100 && !changed && !r.terminated && !r.truncated; ++i) {
    r = env->step(Action{0.0, r.lane_change_allowed ? kChangeLane : kKeepLane});
    changed = r.lane_change_executed;
  }
  ASSERT_TRUE(changed) << "no lane change was executed within 100 steps";
  const std::vector<std::string> polygons = libtraci::Polygon::getIDList();
  EXPECT_EQ(polygons.size(), polygons_before + 1) << "the lane change should add one highlight ring";
  if (!polygons.empty()) {
    const libsumo::TraCIColor c = libtraci::Polygon::getColor(polygons.back());
    EXPECT_EQ(c.r, 0);
    EXPECT_EQ(c.g, 200) << "the ring should be cyan";
    EXPECT_EQ(c.b, 255);
  }
}

TEST_F(GuiViewTest, PlainSumoTurnsTheViewOffAndServesTheEpisode) {
  start("sumo");
  StepResult r = env->reset(params(7, 10.0));
  for (int i = 0; i < 20; ++i) r = env->step(Action{0.0, kKeepLane});
  EXPECT_EQ(r.episode_step, 20);
  EXPECT_NE(libtraci::Vehicle::getColor("ego").g, 140) << "no cost colour is set without a GUI";
  env->reset(params(8, 10.0));  // and the next reset is served as well
}

}  // namespace
}  // namespace lc::test
