// Grid (ProbabilityGrid) from and to numpy arrays, and map_server map files.

// Python.h first: it sets feature macros the standard headers read.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "nlocsm/io/map_io.hpp"
#include "nlocsm/probability_grid.hpp"

namespace nlocsm::python {
namespace {

using namespace pybind11::literals;

Eigen::Vector2d origin_from_object(const py::handle& obj) {
  const auto v = numbers_from_sequence(obj, 2, "origin", "(x, y)");
  return {v[0], v[1]};
}

// Array row j is grid row j (j = 0 the bottom row, at y = origin_y): the C++ class's order, so
// data[j, i] is cell (i, j) and the arrays round-trip without flips.
ProbabilityGrid grid_from_array(const GridDataArg& data, double resolution,
                                const OriginArg& origin_obj) {
  const Eigen::Vector2d origin = origin_from_object(origin_obj);
  const py::array arr = py::array::ensure(data);
  if (!arr) {
    throw py::type_error("map data must be a 2-D numpy array, got " + type_name(data) +
                         " that numpy cannot convert");
  }
  const py::dtype dt = arr.dtype();
  const bool cells = dt.kind() == 'u' && dt.itemsize() == 1;
  const bool probabilities = dt.kind() == 'f' && (dt.itemsize() == 4 || dt.itemsize() == 8);
  if (!cells && !probabilities) {
    throw py::type_error(
        "map data must be float32/float64 probabilities in [0, 1] or uint8 cells "
        "(round(p * 255)), got dtype " +
        dtype_text(dt));
  }
  if (arr.ndim() != 2) {
    throw py::value_error("map data must be 2-D (rows = y, columns = x), got shape " +
                          shape_text(arr));
  }
  if (arr.shape(0) == 0 || arr.shape(1) == 0) {
    throw py::value_error("the map is empty: data of shape " + shape_text(arr));
  }
  if (arr.shape(0) > INT_MAX || arr.shape(1) > INT_MAX) {
    throw py::value_error("map data of shape " + shape_text(arr) + " is too large");
  }
  const int height = static_cast<int>(arr.shape(0));
  const int width = static_cast<int>(arr.shape(1));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  if (cells) {
    const auto values = py::array_t<std::uint8_t, py::array::forcecast>::ensure(arr);
    if (!values) throw py::error_already_set();
    const auto a = values.unchecked<2>();
    for (py::ssize_t j = 0; j < height; ++j) {
      for (py::ssize_t i = 0; i < width; ++i) {
        out[static_cast<std::size_t>(j * width + i)] = a(j, i);
      }
    }
  } else {
    const auto values = py::array_t<double, py::array::forcecast>::ensure(arr);
    if (!values) throw py::error_already_set();
    const auto a = values.unchecked<2>();
    for (py::ssize_t j = 0; j < height; ++j) {
      for (py::ssize_t i = 0; i < width; ++i) {
        const double p = a(j, i);
        // The C++ class clamps and reads NaN as 0; from Python that hides a bug, so refuse.
        if (!(p >= 0.0 && p <= 1.0)) {
          throw py::value_error("map probabilities must be in [0, 1], got " + float_repr(p) +
                                " at data[" + std::to_string(j) + ", " + std::to_string(i) + "]");
        }
        out[static_cast<std::size_t>(j * width + i)] = probability_to_cell(p);
      }
    }
  }
  return ProbabilityGrid(resolution, origin, width, height, std::move(out));
}

py::array_t<std::uint8_t> cells_array(const ProbabilityGrid& g) {
  py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(g.height()),
                                 static_cast<py::ssize_t>(g.width())});
  const auto cells = g.raw_cells();
  std::copy(cells.begin(), cells.end(), out.mutable_data());
  return out;
}

py::array_t<float> probabilities_array(const ProbabilityGrid& g) {
  py::array_t<float> out({static_cast<py::ssize_t>(g.height()),
                          static_cast<py::ssize_t>(g.width())});
  const auto cells = g.raw_cells();
  float* o = out.mutable_data();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    o[k] = static_cast<float>(cells[k]) / ProbabilityGrid::kCellScale;
  }
  return out;
}

std::filesystem::path path_from_object(const py::handle& obj) {
  const py::object fspath = py::module_::import("os").attr("fsdecode");
  return std::filesystem::path(fspath(obj).cast<std::string>());
}

[[noreturn]] void raise_os_error(PyObject* type, const std::string& message,
                                 const std::filesystem::path& path) {
  PyErr_SetObject(type, py::make_tuple(ENOENT, message, path.string()).ptr());
  throw py::error_already_set();
}

const char* const kGridDoc = R"doc(An occupancy probability grid: square cells holding P(occupied) in [0, 1].

Cells are stored as 8 bits, round(p * 255), exactly as the C++ ProbabilityGrid (and the
accelerator) holds them.

Layout: cell (i, j) covers world x in [ox + i*res, ox + (i+1)*res) and y in
[oy + j*res, oy + (j+1)*res), where (ox, oy) = origin is the world position of the lower-left
corner of the map. Arrays are indexed data[j, i]: row 0 is the BOTTOM row (y = oy), column 0 the
left (x = ox). That is the C++ class's row order; a map_server PGM image has row 0 at the TOP,
so image = numpy.flipud(grid.cells()) (load_map and save_map do that flip). To draw a grid
upright, use matplotlib's imshow(..., origin="lower").

Grid(data, resolution, origin=(0.0, 0.0)):
    data: 2-D array, (height, width). float32/float64 = probabilities in [0, 1] (quantised to
        round(p * 255)); uint8 = the 8-bit cells themselves. Any strides are accepted.
    resolution: cell size in metres, positive and finite.
    origin: (x, y) of the lower-left corner in metres.

Raises TypeError for another dtype, ValueError for a wrong shape, an empty array, probabilities
outside [0, 1] or NaN, or a non-positive or non-finite resolution or origin.)doc";

}  // namespace

void bind_grid(py::module_& m) {
  py::class_<ProbabilityGrid>(m, "Grid", kGridDoc)
      .def(py::init(&grid_from_array), "data"_a, "resolution"_a,
           "origin"_a = py::make_tuple(0.0, 0.0),
           "Builds a grid from a (height, width) array; see the class docstring.\n\n"
           "Args:\n"
           "    data: float probabilities in [0, 1] or uint8 cells, data[j, i] = cell (i, j),\n"
           "        row 0 at the bottom.\n"
           "    resolution: cell size in metres (> 0).\n"
           "    origin: (x, y) of the map's lower-left corner in metres.")
      .def_static(
          "filled",
          [](int width, int height, double resolution, const OriginArg& origin, double fill) {
            if (!(fill >= 0.0 && fill <= 1.0)) {
              throw py::value_error("fill must be a probability in [0, 1], got " +
                                    float_repr(fill));
            }
            return ProbabilityGrid(resolution, origin_from_object(origin), width, height, fill);
          },
          "width"_a, "height"_a, "resolution"_a, "origin"_a = py::make_tuple(0.0, 0.0),
          "fill"_a = 0.0,
          "A width x height grid with every cell set to `fill`.\n\n"
          "Args:\n"
          "    width: cells along x (> 0).\n"
          "    height: cells along y (> 0).\n"
          "    resolution: cell size in metres (> 0).\n"
          "    origin: (x, y) of the lower-left corner in metres.\n"
          "    fill: probability of every cell, in [0, 1].")
      .def_property_readonly("resolution", &ProbabilityGrid::resolution, "Cell size in metres.")
      .def_property_readonly(
          "origin",
          [](const ProbabilityGrid& g) { return py::make_tuple(g.origin().x(), g.origin().y()); },
          "(x, y) of the lower-left corner of cell (0, 0), in metres.")
      .def_property_readonly("width", &ProbabilityGrid::width, "Cells along x (array columns).")
      .def_property_readonly("height", &ProbabilityGrid::height, "Cells along y (array rows).")
      .def_property_readonly(
          "shape", [](const ProbabilityGrid& g) { return py::make_tuple(g.height(), g.width()); },
          "(height, width): the shape of cells() and probabilities().")
      .def("cells", &cells_array,
           "A new (height, width) uint8 array of the cells, round(p * 255); row 0 is the bottom "
           "row (y = origin y).")
      .def("probabilities", &probabilities_array,
           "A new (height, width) float32 array of the probabilities, cells / 255; row 0 is the "
           "bottom row (y = origin y).")
      .def(
          "world_to_cell",
          [](const ProbabilityGrid& g, double x, double y) -> std::optional<py::tuple> {
            const auto c = g.world_to_cell({x, y});
            if (!c) return std::nullopt;
            return py::make_tuple(c->i, c->j);
          },
          "x"_a, "y"_a,
          "The cell (i, j) holding world point (x, y) (array element [j, i]); None outside "
          "the map or for non-finite input.")
      .def(
          "cell_center",
          [](const ProbabilityGrid& g, int i, int j) {
            const Eigen::Vector2d c = g.cell_center({i, j});
            return py::make_tuple(c.x(), c.y());
          },
          "i"_a, "j"_a, "World (x, y) of the centre of cell (i, j), in metres.")
      .def(
          "probability",
          [](const ProbabilityGrid& g, int i, int j) { return g.probability({i, j}); }, "i"_a,
          "j"_a, "Probability of cell (i, j); 0 outside the map (the project's out-of-map rule).")
      .def("__copy__", [](const ProbabilityGrid& g) { return g; })
      .def("__deepcopy__", [](const ProbabilityGrid& g, const py::dict&) { return g; }, "memo"_a)
      .def("__repr__", [](const ProbabilityGrid& g) {
        return "Grid(width=" + std::to_string(g.width()) + ", height=" +
               std::to_string(g.height()) + ", resolution=" + float_repr(g.resolution()) +
               ", origin=(" + float_repr(g.origin().x()) + ", " + float_repr(g.origin().y()) +
               "))";
      });

  m.def(
      "load_map",
      [](const PathArg& path_obj) {
        const std::filesystem::path path = path_from_object(path_obj);
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) {
          raise_os_error(PyExc_FileNotFoundError, "map file not found", path);
        }
        try {
          py::gil_scoped_release release;
          return io::load_map(path);
        } catch (const std::runtime_error& e) {
          // The C++ reader names the file and the key or problem.
          throw py::value_error(e.what());
        }
      },
      "path"_a,
      R"doc(Reads a ROS map_server map: the YAML metadata and the PGM image it names.

p = (255 - v) / 255 per pixel (v / 255 with negate: 1); the image's top row becomes the grid's
top row j = height - 1, so grid.cells()[j, i] is image row height - 1 - j, column i.

Args:
    path: the map's .yaml file (str or os.PathLike).

Returns:
    The Grid.

Raises:
    FileNotFoundError: no such YAML file.
    ValueError: a malformed YAML or image, a missing key, a non-positive resolution, a rotated
        origin; the message names the file and the problem.)doc");

  m.def(
      "save_map",
      [](const ProbabilityGrid& grid, const PathArg& path_obj) {
        const std::filesystem::path path = path_from_object(path_obj);
        try {
          py::gil_scoped_release release;
          io::save_map(grid, path);
        } catch (const std::runtime_error& e) {
          PyErr_SetString(PyExc_OSError, e.what());
          throw py::error_already_set();
        }
      },
      "grid"_a, "path"_a,
      R"doc(Writes a grid as a map_server map: `path` (YAML) and the PGM beside it.

The image is named after the YAML file (map.yaml -> map.pgm), negate 0; load_map reads the same
cells back.

Args:
    grid: the Grid to write.
    path: the .yaml file to write (str or os.PathLike).

Raises:
    OSError: a file cannot be written.)doc");
}

}  // namespace nlocsm::python
