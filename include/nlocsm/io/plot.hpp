#pragma once
// Small plots drawn into an RgbImage: line plots with axes, ticks and a legend, and a Gantt chart
// for pipeline schedules. Text uses stb_truetype with the DejaVu Sans font of Debian's
// fonts-dejavu-core; without that file the plots are drawn without text.

#include <string>
#include <vector>

#include "nlocsm/io/png_writer.hpp"

namespace nlocsm::io {

struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
  Rgb color{31, 119, 180};
  bool markers = true;
};

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool log_y = false;
  std::vector<std::pair<double, std::string>> hlines;  ///< reference levels (value, label)
};

RgbImage render(const LinePlot& plot, int width = 900, int height = 560);

struct GanttBox {
  int row = 0;
  double start = 0.0;
  double end = 0.0;
  std::string label;
  Rgb color{31, 119, 180};
};

struct GanttChart {
  std::string title;
  std::string x_label;
  std::vector<std::string> rows;
  std::vector<GanttBox> boxes;
};

RgbImage render(const GanttChart& chart, int width = 1100, int height = 420);

}  // namespace nlocsm::io
