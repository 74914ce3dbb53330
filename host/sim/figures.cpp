#include "host/sim/figures.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace uvp::sim {

Rgb labelColour(CellLabel label) {
  switch (label) {
    case CellLabel::unseen: return {0xD9 / 255.0, 0xD9 / 255.0, 0xD9 / 255.0};
    case CellLabel::empty: return {1.0, 1.0, 1.0};
    case CellLabel::occluded: return {0xB3 / 255.0, 0xA2 / 255.0, 0xD6 / 255.0};
    case CellLabel::occplane: return {0xF3 / 255.0, 0x9C / 255.0, 0x34 / 255.0};
    case CellLabel::occupied: return {0x26 / 255.0, 0x26 / 255.0, 0x26 / 255.0};
    case CellLabel::viewed: return {0x1A / 255.0, 0x9E / 255.0, 0x5A / 255.0};
  }
  return {1.0, 0.0, 1.0};
}

namespace {

bool endsWith(const std::string& s, const std::string& suf) {
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}

// A Cairo canvas that is either a PNG image or an SVG file; finish() writes it.
class Canvas {
 public:
  Canvas(const std::string& path, int w, int h) : path_(path), svg_(endsWith(path, ".svg")) {
    surf_ = svg_ ? cairo_svg_surface_create(path.c_str(), w, h)
                 : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
    if (cairo_surface_status(surf_) != CAIRO_STATUS_SUCCESS) {
      cairo_surface_destroy(surf_);
      throw std::runtime_error(path + ": cannot create the figure surface");
    }
    cr_ = cairo_create(surf_);
    cairo_set_source_rgb(cr_, 1, 1, 1);
    cairo_paint(cr_);
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  ~Canvas() {
    if (cr_) cairo_destroy(cr_);
    if (surf_) cairo_surface_destroy(surf_);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  cairo_t* cr() { return cr_; }
  void finish() {
    cairo_surface_flush(surf_);
    cairo_status_t st = CAIRO_STATUS_SUCCESS;
    if (svg_) {
      cairo_destroy(cr_);
      cr_ = nullptr;
      cairo_surface_finish(surf_);
      st = cairo_surface_status(surf_);
    } else {
      st = cairo_surface_write_to_png(surf_, path_.c_str());
    }
    if (st != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(path_ + ": cannot write figure (" + cairo_status_to_string(st) + ")");
    }
  }

 private:
  std::string path_;
  bool svg_;
  cairo_surface_t* surf_ = nullptr;
  cairo_t* cr_ = nullptr;
};

void setRgb(cairo_t* cr, const Rgb& c, double a = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, a); }

void text(cairo_t* cr, double x, double y, const std::string& s, double size, bool bold = false,
          double align = 0.0) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  cairo_move_to(cr, x - align * ext.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

std::string fmt(double v, int prec) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

// Map frame: north up, east right.
struct MapView {
  double ppm = 10;           // pixels per metre
  double x0 = 0, y0 = 0;     // pixel of the area's north-west corner
  double e0 = 0, n1 = 0;     // area's west edge, north edge [m]
  double w_px = 0, h_px = 0; // area in pixels
  double x(double east) const { return x0 + (east - e0) * ppm; }
  double y(double north) const { return y0 + (n1 - north) * ppm; }
};

constexpr double kMarginL = 30, kMarginT = 56, kMarginB = 60, kLegendW = 200;

MapView makeView(const World& w) {
  MapView v;
  const double ext = std::max(w.area_size_ne.x(), w.area_size_ne.y());
  v.ppm = std::clamp(900.0 / ext, 4.0, 30.0);
  v.e0 = w.area_origin_ne.y();
  v.n1 = w.area_origin_ne.x() + w.area_size_ne.x();
  v.x0 = kMarginL;
  v.y0 = kMarginT;
  v.w_px = w.area_size_ne.y() * v.ppm;
  v.h_px = w.area_size_ne.x() * v.ppm;
  return v;
}

double niceLength(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= target) return m * p;
  }
  return 10 * p;
}

void drawScaleBarAndNorth(cairo_t* cr, const MapView& v) {
  const double len_m = niceLength(v.w_px / v.ppm / 6.0);
  const double bx = v.x0, by = v.y0 + v.h_px + 30;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, bx, by - 6, len_m * v.ppm, 6);
  cairo_fill(cr);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, bx + len_m * v.ppm, by - 6, len_m * v.ppm, 6);
  cairo_stroke(cr);
  text(cr, bx, by + 14, "0", 11, false, 0.5);
  text(cr, bx + len_m * v.ppm, by + 14, fmt(len_m, 0), 11, false, 0.5);
  text(cr, bx + 2 * len_m * v.ppm, by + 14, fmt(2 * len_m, 0) + " m", 11, false, 0.5);
  // North arrow at the bottom right of the area.
  const double nx = v.x0 + v.w_px - 16, ny = v.y0 + v.h_px + 40;
  cairo_move_to(cr, nx, ny - 30);
  cairo_line_to(cr, nx - 7, ny - 12);
  cairo_line_to(cr, nx + 7, ny - 12);
  cairo_close_path(cr);
  cairo_fill(cr);
  cairo_move_to(cr, nx, ny - 12);
  cairo_line_to(cr, nx, ny);
  cairo_stroke(cr);
  text(cr, nx + 10, ny - 16, "N", 12, true);
  text(cr, nx - 14, ny + 14, "north up, east right", 10, false, 1.0);
}

void drawOutline(cairo_t* cr, const World& w, const MapView& v, double alpha) {
  cairo_set_line_width(cr, 1.5);
  double dash[] = {6.0, 3.0};
  cairo_set_dash(cr, dash, 2, 0);
  for (const auto& s : w.structures) {
    const auto& p = s.polygon;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const V2& q = p.vertex(i);
      if (i == 0) cairo_move_to(cr, v.x(q.y()), v.y(q.x()));
      else cairo_line_to(cr, v.x(q.y()), v.y(q.x()));
    }
    cairo_close_path(cr);
    cairo_set_source_rgba(cr, 0.25, 0.25, 0.25, alpha);
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
}

void clipToArea(cairo_t* cr, const MapView& v) {
  cairo_rectangle(cr, v.x0, v.y0, v.w_px, v.h_px);
  cairo_clip(cr);
}

void arrow(cairo_t* cr, double x, double y, double heading_rad, double len, double head) {
  // Heading clockwise from north: screen dx = sin, dy = -cos.
  const double dx = std::sin(heading_rad), dy = -std::cos(heading_rad);
  const double ex = x + dx * len, ey = y + dy * len;
  cairo_move_to(cr, x, y);
  cairo_line_to(cr, ex, ey);
  cairo_stroke(cr);
  const double px = -dy, py = dx;
  cairo_move_to(cr, ex, ey);
  cairo_line_to(cr, ex - dx * head + px * head * 0.5, ey - dy * head + py * head * 0.5);
  cairo_line_to(cr, ex - dx * head - px * head * 0.5, ey - dy * head - py * head * 0.5);
  cairo_close_path(cr);
  cairo_fill(cr);
}

// A grid's labels as an image of one pixel per cell, north row first.
cairo_surface_t* labelImage(const Grid& g) {
  const GridGeometry& geo = g.geometry();
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, geo.cells_east, geo.cells_north);
  unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  for (std::int32_t row = 0; row < geo.cells_north; ++row) {
    const std::int32_t n = geo.cells_north - 1 - row;
    auto* px = reinterpret_cast<std::uint32_t*>(data + row * stride);
    for (std::int32_t e = 0; e < geo.cells_east; ++e) {
      const Rgb c = labelColour(g.cell(CellCoord{n, e}).label);
      px[e] = (static_cast<std::uint32_t>(c.r * 255) << 16) | (static_cast<std::uint32_t>(c.g * 255) << 8) |
              static_cast<std::uint32_t>(c.b * 255);
    }
  }
  cairo_surface_mark_dirty(img);
  return img;
}

void drawImageOverArea(cairo_t* cr, cairo_surface_t* img, const MapView& v, const GridGeometry& geo) {
  cairo_save(cr);
  const double x = v.x(geo.origin_ne.y());
  const double y = v.y(geo.origin_ne.x() + geo.cells_north * geo.resolution_m);
  cairo_translate(cr, x, y);
  cairo_scale(cr, geo.resolution_m * v.ppm, geo.resolution_m * v.ppm);
  cairo_set_source_surface(cr, img, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_restore(cr);
}

void legendSwatch(cairo_t* cr, double x, double& y, const Rgb& c, const std::string& label) {
  setRgb(cr, c);
  cairo_rectangle(cr, x, y - 10, 14, 12);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_set_line_width(cr, 0.7);
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, x + 22, y, label, 12);
  y += 20;
}

void legendLine(cairo_t* cr, double x, double& y, const Rgb& c, double width, const std::string& label,
                bool dashed = false) {
  setRgb(cr, c);
  cairo_set_line_width(cr, width);
  if (dashed) {
    double d[] = {6.0, 3.0};
    cairo_set_dash(cr, d, 2, 0);
  }
  cairo_move_to(cr, x, y - 4);
  cairo_line_to(cr, x + 16, y - 4);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, x + 22, y, label, 12);
  y += 20;
}

const Rgb kTrajColour{0.12, 0.31, 0.82};
const Rgb kNavColour{0.45, 0.65, 0.95};
const Rgb kPathColour{0.80, 0.10, 0.70};
const Rgb kSelectedColour{0.84, 0.15, 0.16};
const Rgb kDiscardedColour{0.50, 0.50, 0.50};
const Rgb kMissedColour{0.95, 0.0, 0.0};

}  // namespace

void writeMapFigure(const World& world, const MapFigureData& d, const std::string& path) {
  const MapView v = makeView(world);
  const int W = static_cast<int>(std::ceil(v.x0 + v.w_px + 20 + kLegendW));
  const int H = static_cast<int>(std::ceil(v.y0 + v.h_px + kMarginB));
  Canvas cv(path, W, std::max(H, 560));
  cairo_t* cr = cv.cr();

  // Title.
  cairo_set_source_rgb(cr, 0, 0, 0);
  std::string title = world.name;
  if (d.run) {
    const Metrics& m = d.run->metrics;
    title += "  seed " + std::to_string(m.seed) + "  coverage " + fmt(100 * m.coverage, 1) + "%  " +
             endReasonName(m.end_reason) + " at " + fmt(m.mission_time_s, 0) + " s";
  }
  text(cr, kMarginL, 24, title, 15, true);
  text(cr, kMarginL, 44, "Cell labels (paper Fig. 3), viewpoints (Fig. 5), planned path, trajectory", 11);

  // Labels, or an unseen area when there is no grid.
  if (d.grid && d.grid->configured()) {
    setRgb(cr, labelColour(CellLabel::unseen));
    cairo_rectangle(cr, v.x0, v.y0, v.w_px, v.h_px);
    cairo_fill(cr);
    cairo_surface_t* img = labelImage(*d.grid);
    cairo_save(cr);
    clipToArea(cr, v);
    drawImageOverArea(cr, img, v, d.grid->geometry());
    cairo_restore(cr);
    cairo_surface_destroy(img);
  } else {
    setRgb(cr, labelColour(CellLabel::unseen));
    cairo_rectangle(cr, v.x0, v.y0, v.w_px, v.h_px);
    cairo_fill(cr);
  }

  cairo_save(cr);
  clipToArea(cr, v);
  drawOutline(cr, world, v, 0.45);
  // Outline samples the camera never saw: small red dots.
  if (d.run) {
    setRgb(cr, kMissedColour, 0.8);
    for (std::size_t i = 0; i < d.run->outline.size(); ++i) {
      if (d.run->outline_seen[i]) continue;
      const V2& p = d.run->outline[i].point;
      cairo_arc(cr, v.x(p.y()), v.y(p.x()), 1.8, 0, 2 * M_PI);
      cairo_fill(cr);
    }
  }
  // Discarded then selected viewpoints (arrows = the heading each viewpoint asks for).
  const double alen = std::clamp(1.6 * v.ppm, 10.0, 28.0);
  cairo_set_line_width(cr, 1.0);
  setRgb(cr, kDiscardedColour, 0.8);
  for (const auto& vp : d.discarded) arrow(cr, v.x(vp.position_ne.y()), v.y(vp.position_ne.x()), vp.heading_rad, alen * 0.8, 5);
  cairo_set_line_width(cr, 1.8);
  setRgb(cr, kSelectedColour);
  for (const auto& vp : d.selected) arrow(cr, v.x(vp.position_ne.y()), v.y(vp.position_ne.x()), vp.heading_rad, alen, 7);
  // Planned path.
  if (d.planned_path.size() >= 2) {
    setRgb(cr, kPathColour, 0.9);
    cairo_set_line_width(cr, 2.2);
    for (std::size_t i = 0; i < d.planned_path.size(); ++i) {
      const Vec2f& p = d.planned_path[i];
      if (i == 0) cairo_move_to(cr, v.x(p.y()), v.y(p.x()));
      else cairo_line_to(cr, v.x(p.y()), v.y(p.x()));
    }
    cairo_stroke(cr);
  }
  // Trajectory: reported (dashed, light) under the ground truth.
  if (d.run && d.run->trajectory.size() >= 2) {
    const auto& tr = d.run->trajectory;
    for (int pass = 0; pass < 2; ++pass) {
      const bool truth = pass == 1;
      setRgb(cr, truth ? kTrajColour : kNavColour);
      cairo_set_line_width(cr, truth ? 1.6 : 1.0);
      if (!truth) {
        double dash[] = {4.0, 3.0};
        cairo_set_dash(cr, dash, 2, 0);
      }
      for (std::size_t i = 0; i < tr.size(); ++i) {
        const V2& p = truth ? tr[i].truth_ne : tr[i].nav_ne;
        if (i == 0) cairo_move_to(cr, v.x(p.y()), v.y(p.x()));
        else cairo_line_to(cr, v.x(p.y()), v.y(p.x()));
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    const V2& s = tr.front().truth_ne;
    const V2& e = tr.back().truth_ne;
    setRgb(cr, kTrajColour);
    cairo_arc(cr, v.x(s.y()), v.y(s.x()), 5, 0, 2 * M_PI);
    cairo_fill(cr);
    cairo_rectangle(cr, v.x(e.y()) - 4, v.y(e.x()) - 4, 8, 8);
    cairo_fill(cr);
  }
  cairo_restore(cr);

  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, v.x0, v.y0, v.w_px, v.h_px);
  cairo_stroke(cr);
  drawScaleBarAndNorth(cr, v);

  // Legend.
  double lx = v.x0 + v.w_px + 20, ly = v.y0 + 12;
  text(cr, lx, ly, "Cell labels", 12, true);
  ly += 20;
  for (int l = 0; l < kCellLabelCount; ++l) {
    legendSwatch(cr, lx, ly, labelColour(static_cast<CellLabel>(l)), labelName(static_cast<CellLabel>(l)));
  }
  ly += 8;
  text(cr, lx, ly, "Overlays", 12, true);
  ly += 20;
  legendLine(cr, lx, ly, kSelectedColour, 2.0, "selected viewpoint");
  legendLine(cr, lx, ly, kDiscardedColour, 1.0, "discarded viewpoint");
  legendLine(cr, lx, ly, kPathColour, 2.2, "planned path");
  legendLine(cr, lx, ly, kTrajColour, 1.6, "trajectory (truth)");
  legendLine(cr, lx, ly, kNavColour, 1.0, "trajectory (reported)", true);
  legendLine(cr, lx, ly, Rgb{0.25, 0.25, 0.25}, 1.5, "true outline", true);
  legendSwatch(cr, lx, ly, kMissedColour, "outline not seen");
  if (d.run) {
    const Metrics& m = d.run->metrics;
    ly += 8;
    text(cr, lx, ly, "Metrics (ground truth)", 12, true);
    ly += 18;
    const std::string lines[] = {
        "coverage " + fmt(100 * m.coverage, 1) + " %",
        "views <= 5 deg " + fmt(100 * m.views_within_5deg, 1) + " %",
        "path " + fmt(m.path_length_m, 1) + " m",
        "time " + fmt(m.mission_time_s, 0) + " s",
        "collisions " + std::to_string(m.collisions),
        "min clearance " + (std::isfinite(m.min_clearance_m) ? fmt(m.min_clearance_m, 2) + " m" : std::string("-")),
    };
    for (const auto& s : lines) {
      text(cr, lx, ly, s, 11);
      ly += 16;
    }
  }
  cv.finish();
}

namespace {
Rgb riskColour(double t) {
  // white -> yellow -> orange -> red -> dark red
  static const Rgb stops[] = {{1, 1, 1}, {1, 0.93, 0.45}, {0.99, 0.6, 0.2}, {0.89, 0.17, 0.11}, {0.45, 0.0, 0.05}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  return {stops[i].r + f * (stops[i + 1].r - stops[i].r), stops[i].g + f * (stops[i + 1].g - stops[i].g),
          stops[i].b + f * (stops[i + 1].b - stops[i].b)};
}
}  // namespace

void writeRiskFigure(const World& world, const FloatLayer& layer, const std::string& path) {
  const MapView v = makeView(world);
  const int W = static_cast<int>(std::ceil(v.x0 + v.w_px + 20 + 110));
  const int H = static_cast<int>(std::ceil(v.y0 + v.h_px + kMarginB));
  Canvas cv(path, W, H);
  cairo_t* cr = cv.cr();
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, kMarginL, 24, world.name + ": risk map (paper Fig. 7)", 15, true);
  const GridGeometry& g = layer.geometry;
  float vmax = 0.0f;
  for (float x : layer.values) {
    if (std::isfinite(x)) vmax = std::max(vmax, x);
  }
  text(cr, kMarginL, 44, "risk of each cell (0 .. " + fmt(vmax, 2) + "), true outline dashed", 11);
  if (g.cellCount() > 0 && layer.values.size() == static_cast<std::size_t>(g.cellCount())) {
    cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, g.cells_east, g.cells_north);
    unsigned char* data = cairo_image_surface_get_data(img);
    const int stride = cairo_image_surface_get_stride(img);
    for (std::int32_t row = 0; row < g.cells_north; ++row) {
      const std::int32_t n = g.cells_north - 1 - row;
      auto* px = reinterpret_cast<std::uint32_t*>(data + row * stride);
      for (std::int32_t e = 0; e < g.cells_east; ++e) {
        const float x = layer.values[static_cast<std::size_t>(g.indexOf(CellCoord{n, e}))];
        const Rgb c = riskColour(vmax > 0 && std::isfinite(x) ? x / vmax : 0.0);
        px[e] = (static_cast<std::uint32_t>(c.r * 255) << 16) |
                (static_cast<std::uint32_t>(c.g * 255) << 8) | static_cast<std::uint32_t>(c.b * 255);
      }
    }
    cairo_surface_mark_dirty(img);
    cairo_save(cr);
    clipToArea(cr, v);
    drawImageOverArea(cr, img, v, g);
    cairo_restore(cr);
    cairo_surface_destroy(img);
  }
  cairo_save(cr);
  clipToArea(cr, v);
  drawOutline(cr, world, v, 0.6);
  cairo_restore(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, v.x0, v.y0, v.w_px, v.h_px);
  cairo_stroke(cr);
  drawScaleBarAndNorth(cr, v);
  // Colour bar.
  const double bx = v.x0 + v.w_px + 24, by = v.y0 + 10, bh = std::min(300.0, v.h_px - 20);
  for (int i = 0; i < 100; ++i) {
    setRgb(cr, riskColour(1.0 - i / 99.0));
    cairo_rectangle(cr, bx, by + bh * i / 100.0, 18, bh / 100.0 + 0.6);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, bx, by, 18, bh);
  cairo_stroke(cr);
  text(cr, bx + 24, by + 10, fmt(vmax, 2), 11);
  text(cr, bx + 24, by + bh, "0", 11);
  text(cr, bx, by + bh + 18, "risk", 11);
  cv.finish();
}

void writeTrajectoryCsv(const RunResult& run, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << "time_s,true_north_m,true_east_m,true_depth_m,true_yaw_deg,nav_north_m,nav_east_m,nav_depth_m,"
       "nav_yaw_deg,surge_mps\n";
  char buf[256];
  for (const auto& s : run.trajectory) {
    std::snprintf(buf, sizeof buf, "%.2f,%.3f,%.3f,%.3f,%.2f,%.3f,%.3f,%.3f,%.2f,%.3f\n", s.t_s,
                  s.truth_ne.x(), s.truth_ne.y(), s.truth_depth_m, s.truth_yaw_rad * 180.0 / M_PI,
                  s.nav_ne.x(), s.nav_ne.y(), s.nav_depth_m, s.nav_yaw_rad * 180.0 / M_PI, s.surge_mps);
    f << buf;
  }
  if (!f) throw std::runtime_error(path + ": write failed");
}

void writeStepTimesCsv(const RunResult& run, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << "time_s,step_cpu_us\n";
  char buf[64];
  for (const auto& s : run.step_times) {
    std::snprintf(buf, sizeof buf, "%.1f,%u\n", s.first, static_cast<unsigned>(s.second));
    f << buf;
  }
  if (!f) throw std::runtime_error(path + ": write failed");
}

void writeCameraFramesCsv(const RunResult& run, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << "time_s,true_north_m,true_east_m,true_yaw_deg,surge_mps,yaw_rate_deg_s,on_structure,"
       "axis_to_normal_deg,samples_new,activity\n";
  char buf[320];
  for (const auto& s : run.frames_log) {
    std::snprintf(buf, sizeof buf, "%.2f,%.3f,%.3f,%.2f,%.3f,%.2f,%d,%.2f,%d,%s\n", s.t_s, s.truth_ne.x(),
                  s.truth_ne.y(), s.truth_yaw_rad * 180.0 / M_PI, s.surge_mps,
                  s.yaw_rate_rad_s * 180.0 / M_PI, s.on_structure ? 1 : 0,
                  s.on_structure ? s.axis_angle_deg : 0.0, s.samples_new, s.activity.c_str());
    f << buf;
  }
  if (!f) throw std::runtime_error(path + ": write failed");
}

namespace {
void histogramPanel(cairo_t* cr, double x0, double y0, double w, double h, const std::vector<double>& data,
                    const std::string& title) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, x0, y0 - 10, title + "  (n = " + std::to_string(data.size()) + ")", 12, true);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, x0, y0, w, h);
  cairo_stroke(cr);
  std::vector<double> finite;
  for (double x : data) {
    if (std::isfinite(x)) finite.push_back(x);
  }
  if (finite.empty()) {
    text(cr, x0 + w / 2, y0 + h / 2, "no data", 12, false, 0.5);
    return;
  }
  double lo = *std::min_element(finite.begin(), finite.end());
  double hi = *std::max_element(finite.begin(), finite.end());
  if (hi - lo < 1e-9) {
    lo -= 0.5 * std::max(1e-3, std::abs(lo) * 0.01);
    hi += 0.5 * std::max(1e-3, std::abs(hi) * 0.01);
  }
  const int bins = 20;
  std::vector<int> count(bins, 0);
  for (double x : finite) count[std::min(bins - 1, static_cast<int>((x - lo) / (hi - lo) * bins))]++;
  const int cmax = *std::max_element(count.begin(), count.end());
  cairo_set_source_rgb(cr, 0.25, 0.45, 0.75);
  for (int b = 0; b < bins; ++b) {
    const double bh = (h - 10) * count[b] / cmax;
    cairo_rectangle(cr, x0 + w * b / bins + 1, y0 + h - bh, w / bins - 2, bh);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, x0, y0 + h + 16, fmt(lo, 3), 11);
  text(cr, x0 + w, y0 + h + 16, fmt(hi, 3), 11, false, 1.0);
  text(cr, x0 - 4, y0 + 12, std::to_string(cmax), 11, false, 1.0);
  text(cr, x0 - 4, y0 + h, "0", 11, false, 1.0);
}
}  // namespace

void writeHistogramFigure(const std::vector<double>& a, const std::string& a_title, const std::vector<double>& b,
                          const std::string& b_title, const std::string& title, const std::string& path) {
  Canvas cv(path, 900, 380);
  cairo_t* cr = cv.cr();
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, 40, 26, title, 15, true);
  histogramPanel(cr, 50, 80, 380, 240, a, a_title);
  histogramPanel(cr, 500, 80, 380, 240, b, b_title);
  cv.finish();
}

}  // namespace uvp::sim
