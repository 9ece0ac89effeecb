#include "gui_view.hpp"

#include <libsumo/libtraci.h>

#include <stdexcept>
#include <utility>

namespace lc {
namespace {

const libsumo::TraCIColor kNormalColor(255, 0, 0, 255);     // the ego's vType colour (sumo_net/vtypes.add.xml)
const libsumo::TraCIColor kCostColor(255, 140, 0, 255);     // orange: TTC cost 1
const libsumo::TraCIColor kLaneChangeColor(0, 200, 255, 255);  // cyan ring: an executed lane change
constexpr int kRingAlphaMax = 200;                          // the ring's opacity at its start (fades out)

}  // namespace

double zoom_for_width(double current_zoom, double visible_width_m, double wanted_width_m) {
  if (!(current_zoom > 0.0) || !(visible_width_m > 0.0) || !(wanted_width_m > 0.0))
    throw std::invalid_argument("zoom_for_width: zoom and widths must be positive");
  return current_zoom * visible_width_m / wanted_width_m;
}

GuiView::GuiView(GuiViewConfig config) : config_(std::move(config)) {}

void GuiView::on_reset(const std::string& vehicle_id) {
  costly_ = false;  // a new vehicle after the load: drawn in its vType colour
  libtraci::GUI::trackVehicle(config_.view_id, vehicle_id);
  const double zoom = libtraci::GUI::getZoom(config_.view_id);
  const libsumo::TraCIPositionVector box = libtraci::GUI::getBoundary(config_.view_id);
  if (box.value.size() < 2) return;  // a view not laid out yet: tracked, zoomed after the next reset
  const double visible_m = box.value[1].x - box.value[0].x;
  if (!(zoom > 0.0) || !(visible_m > 0.0)) return;
  zoom_ = zoom_for_width(zoom, visible_m, config_.view_width_m);
  libtraci::GUI::setZoom(config_.view_id, zoom_);
}

void GuiView::on_step(const std::string& vehicle_id, bool costly, bool lane_change_executed) {
  if (costly != costly_) {
    libtraci::Vehicle::setColor(vehicle_id, costly ? kCostColor : kNormalColor);
    costly_ = costly;
  }
  if (lane_change_executed)
    libtraci::Vehicle::highlight(vehicle_id, kLaneChangeColor, -1.0, kRingAlphaMax, config_.highlight_s);
}

}  // namespace lc
