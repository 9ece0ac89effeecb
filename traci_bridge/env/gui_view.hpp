// GuiView: what sumo-gui shows while the bridge serves with --gui-view (no TraCI call is made without it).
// After each reset the view tracks the ego and is zoomed so that view_width_m of road are visible; the
// ego is drawn red (its vType), orange while the TTC cost is 1, and an executed lane change puts a
// fading cyan ring around it for highlight_s.
#pragma once

#include <string>

namespace lc {

// How the view is set up.
struct GuiViewConfig {
  std::string view_id = "View #0";  // sumo-gui's first (default) view
  double view_width_m = 150.0;      // road length visible across the view, centred on the ego, m
  double highlight_s = 1.5;         // how long a lane change's ring stays (simulated time), s
};

// The zoom that makes a view showing visible_width_m at current_zoom show wanted_width_m instead
// (sumo-gui's zoom is inversely proportional to the visible width). Requires positive widths.
double zoom_for_width(double current_zoom, double visible_width_m, double wanted_width_m);

// Makes the libtraci GUI and colour calls. Every call throws what libtraci throws
// (libsumo::TraCIException when SUMO is plain sumo, which has no GUI domain).
class GuiView {
 public:
  // Stores the config.
  explicit GuiView(GuiViewConfig config);
  // After a reset: tracks vehicle_id in the view and zooms to view_width_m (3 GUI calls and a zoom read).
  void on_reset(const std::string& vehicle_id);
  // After a step: recolours the vehicle only when its cost changed; rings an executed lane change.
  void on_step(const std::string& vehicle_id, bool costly, bool lane_change_executed);
  // Zoom set by the last on_reset (sumo-gui's zoom value, percent of the whole network's view).
  double zoom() const { return zoom_; }

 private:
  GuiViewConfig config_;  // as given
  bool costly_ = false;   // the vehicle is drawn in the cost colour
  double zoom_ = 0.0;     // zoom set by the last on_reset
};

}  // namespace lc
