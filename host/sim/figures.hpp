// Figures and tables of a mission: map.png / map.svg (paper Fig. 3 labels, Fig. 5 viewpoint
// arrows, planned path, trajectory, faint ground-truth outline, scale bar, north up / east right),
// risk.png (Fig. 7 style), trajectory.csv, and campaign histograms. Cairo image and SVG surfaces.
//
// Palette of the cell labels (chosen to read like the paper's Fig. 3 and to stay distinct in
// print): unseen light grey #D9D9D9, empty white #FFFFFF, occluded lavender #B3A2D6,
// occplane orange #F39C34, occupied near-black #262626, viewed green #1A9E5A.
// All functions throw std::runtime_error when a file cannot be written.
#pragma once

#include <string>
#include <vector>

#include "host/sim/autonomy.hpp"
#include "host/sim/runner.hpp"
#include "host/sim/world.hpp"

namespace uvp::sim {

struct Rgb {
  double r, g, b;
};
// Colour of a cell label in map figures.
Rgb labelColour(CellLabel label);

// Everything drawn on the map; pointers/vectors may be empty.
struct MapFigureData {
  const Grid* grid = nullptr;
  std::vector<ViewpointMark> selected, discarded;
  std::vector<Vec2f> planned_path;
  const RunResult* run = nullptr;  // trajectory, outline samples, metrics for the caption
};

// Writes the map as PNG (path ends .png) or SVG (.svg).
void writeMapFigure(const World& world, const MapFigureData& data, const std::string& path);
// Risk map picture: values scaled to [0, max], colour bar, faint outline.
void writeRiskFigure(const World& world, const FloatLayer& layer, const std::string& path);
// time, true pose, reported pose, one row per trajectory sample.
void writeTrajectoryCsv(const RunResult& run, const std::string& path);
// CPU time of every autonomy step against mission time (soak trends).
void writeStepTimesCsv(const RunResult& run, const std::string& path);
// Every camera frame with the ground-truth scorer's verdict (the views_within_5deg denominator).
void writeCameraFramesCsv(const RunResult& run, const std::string& path);
// Two histograms side by side (e.g. coverage and min clearance over a campaign).
void writeHistogramFigure(const std::vector<double>& a, const std::string& a_title,
                          const std::vector<double>& b, const std::string& b_title,
                          const std::string& title, const std::string& path);


}  // namespace uvp::sim
