// Pose2D, angle wrapping, points_from_ranges and the array/pose conversions the other bindings
// share.

// Python.h first: it sets feature macros the standard headers read.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

namespace nlocsm::python {
namespace {

using namespace pybind11::literals;

// A number (float, int, numpy scalar) but neither a string nor None.
std::optional<double> as_number(const py::handle& item) {
  if (item.is_none() || py::isinstance<py::str>(item) || py::isinstance<py::bytes>(item)) {
    return std::nullopt;
  }
  const double v = PyFloat_AsDouble(item.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    return std::nullopt;
  }
  return v;
}

// ranges as a float/int numpy array or a sequence of numbers and None; NaN and None are "no
// return" (the C++ function's nullopt).
std::vector<std::optional<double>> ranges_from_object(const py::handle& obj) {
  std::vector<std::optional<double>> out;
  if (py::isinstance<py::array>(obj)) {
    const auto arr = py::reinterpret_borrow<py::array>(obj);
    const char kind = arr.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      throw py::type_error("ranges must be a numeric array (NaN for no return), got dtype " +
                           dtype_text(arr.dtype()));
    }
    if (arr.ndim() != 1) {
      throw py::value_error("ranges must be 1-D, got shape " + shape_text(arr));
    }
    const auto values = py::array_t<double, py::array::forcecast>::ensure(arr);
    if (!values) throw py::error_already_set();
    const auto r = values.unchecked<1>();
    out.reserve(static_cast<std::size_t>(r.shape(0)));
    for (py::ssize_t k = 0; k < r.shape(0); ++k) {
      if (std::isnan(r(k))) {
        out.emplace_back(std::nullopt);
      } else {
        out.emplace_back(r(k));
      }
    }
    return out;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj)) {
    throw py::type_error("ranges must be a 1-D array or a sequence of numbers and None, got " +
                         type_name(obj));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  out.reserve(seq.size());
  std::size_t k = 0;
  for (const py::handle item : seq) {
    if (item.is_none()) {
      out.emplace_back(std::nullopt);
    } else if (const auto v = as_number(item)) {
      out.emplace_back(std::isnan(*v) ? std::nullopt : v);
    } else {
      throw py::type_error("ranges[" + std::to_string(k) + "] must be a number or None, got " +
                           type_name(item));
    }
    ++k;
  }
  return out;
}

const char* const kPoseDoc = R"doc(A rigid 2D pose (SE(2)): x and y in metres, theta in radians.

Pose2D(x=0.0, y=0.0, theta=0.0). It behaves as the sequence (x, y, theta): tuple(pose),
numpy.asarray(pose) and x, y, theta = pose work, and wherever nlocsm takes a pose a 3-sequence
is accepted too.)doc";

}  // namespace

py::array_t<double> points_to_array(const PointScan& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto r = static_cast<py::ssize_t>(k);
    o(r, 0) = points[k].x();
    o(r, 1) = points[k].y();
  }
  return out;
}

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s << (k ? ", " : "") << a.shape(k);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

std::string dtype_text(const py::dtype& dt) {
  return py::str(py::handle(dt)).cast<std::string>();
}

std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

std::string float_repr(double v) {
  return py::repr(py::float_(v)).cast<std::string>();
}

std::vector<double> numbers_from_sequence(const py::handle& obj, std::size_t count,
                                          const std::string& what, const char* layout) {
  const std::string expected =
      what + " must be " + layout + " (a sequence of " + std::to_string(count) + " numbers)";
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) ||
      py::isinstance<py::bytes>(obj)) {
    throw py::type_error(expected + ", got " + type_name(obj));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  if (seq.size() != count) {
    throw py::value_error(expected + ", got " + std::to_string(seq.size()) + " items");
  }
  std::vector<double> out;
  out.reserve(count);
  for (const py::handle item : seq) {
    const auto v = as_number(item);
    if (!v) throw py::type_error(expected + ", got an item of type " + type_name(item));
    out.push_back(*v);
  }
  return out;
}

Pose2D pose_from_object(const py::handle& obj, const std::string& what) {
  if (py::isinstance<Pose2D>(obj)) return obj.cast<Pose2D>();
  const auto v = numbers_from_sequence(obj, 3, what, "a Pose2D or (x, y, theta)");
  return {v[0], v[1], v[2]};
}

PointScan points_from_array(const py::handle& obj, const std::string& what) {
  // Lists convert as numpy would; the dtype rule below then applies to the result.
  const py::array arr = py::array::ensure(obj);
  if (!arr) {
    throw py::type_error(what + " must be a numpy array of shape (N, 2), got " + type_name(obj) +
                         " that numpy cannot convert");
  }
  const py::dtype dt = arr.dtype();
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8)) {
    throw py::type_error(what + " must be a float64 or float32 array of shape (N, 2), got dtype " +
                         dtype_text(dt) +
                         " (convert with numpy.asarray(points, dtype=float))");
  }
  if (arr.ndim() != 2 || arr.shape(1) != 2) {
    throw py::value_error(what + " must have shape (N, 2) (one x, y row per point), got shape " +
                          shape_text(arr));
  }
  // Any strides are read in place; only a non-native byte order makes numpy copy here.
  const auto values = py::array_t<double, py::array::forcecast>::ensure(arr);
  if (!values) throw py::error_already_set();
  const auto a = values.unchecked<2>();
  PointScan out(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    out[static_cast<std::size_t>(k)] = {a(k, 0), a(k, 1)};
  }
  return out;
}

void bind_pose(py::module_& m) {
  py::class_<Pose2D>(m, "Pose2D", kPoseDoc)
      .def(py::init([](double x, double y, double theta) { return Pose2D{x, y, theta}; }),
           "x"_a = 0.0, "y"_a = 0.0, "theta"_a = 0.0,
           "Pose2D(x=0.0, y=0.0, theta=0.0).\n\n"
           "Args:\n"
           "    x: position in metres.\n"
           "    y: position in metres.\n"
           "    theta: heading in radians (kept as given; see normalized()).")
      .def_readwrite("x", &Pose2D::x, "x position in metres.")
      .def_readwrite("y", &Pose2D::y, "y position in metres.")
      .def_readwrite("theta", &Pose2D::theta, "Heading in radians.")
      .def(
          "__mul__", [](const Pose2D& a, const Pose2D& b) { return a * b; }, "other"_a,
          "self * other: `other` expressed in this pose's frame, mapped to the parent frame.")
      .def("inverse", &Pose2D::inverse, "The inverse transform: pose * pose.inverse() is identity.")
      .def(
          "transform",
          [](const Pose2D& p, const PointsArg& points) {
            PointScan pts = points_from_array(points, "points");
            for (auto& q : pts) q = p.transform(q);
            return points_to_array(pts);
          },
          "points"_a,
          "Maps points from this pose's frame into the parent frame.\n\n"
          "Args:\n"
          "    points: (N, 2) float64 or float32 array of x, y rows.\n\n"
          "Returns:\n"
          "    A new (N, 2) float64 array.")
      .def("normalized", &Pose2D::normalized, "The same pose with theta wrapped to (-pi, pi].")
      .def("is_finite", &Pose2D::is_finite, "True when x, y and theta are all finite.")
      .def("__len__", [](const Pose2D&) { return 3; })
      .def(
          "__getitem__",
          [](const Pose2D& p, py::ssize_t k) {
            if (k < 0) k += 3;
            if (k == 0) return p.x;
            if (k == 1) return p.y;
            if (k == 2) return p.theta;
            throw py::index_error("Pose2D index out of range (0..2)");
          },
          "index"_a, "pose[0], pose[1], pose[2]: x, y, theta.")
      .def(
          "__eq__",
          [](const Pose2D& a, const py::handle& b) {
            if (!py::isinstance<Pose2D>(b)) return false;
            const auto& o = b.cast<const Pose2D&>();
            return a.x == o.x && a.y == o.y && a.theta == o.theta;
          },
          "other"_a, "Exact comparison of x, y and theta with another Pose2D.")
      .def("__copy__", [](const Pose2D& p) { return p; })
      .def("__deepcopy__", [](const Pose2D& p, const py::dict&) { return p; }, "memo"_a)
      .def(py::pickle([](const Pose2D& p) { return py::make_tuple(p.x, p.y, p.theta); },
                      [](const py::tuple& t) {
                        if (t.size() != 3) throw py::value_error("Pose2D state must be 3 floats");
                        return Pose2D{t[0].cast<double>(), t[1].cast<double>(),
                                      t[2].cast<double>()};
                      }))
      .def("__repr__", [](const Pose2D& p) {
        return "Pose2D(x=" + float_repr(p.x) + ", y=" + float_repr(p.y) +
               ", theta=" + float_repr(p.theta) + ")";
      });

  m.def("normalize_angle", &normalize_angle, "angle"_a,
        "Wraps an angle (radians) to (-pi, pi]; a non-finite angle is returned unchanged.");

  m.def(
      "points_from_ranges",
      [](const RangesArg& ranges, double angle_min, double angle_increment, double range_min,
         std::optional<double> range_max) {
        LaserScanGeometry g{angle_min, angle_increment, range_min,
                            range_max.value_or(std::numeric_limits<double>::max())};
        // The C++ function quietly returns no points on non-finite geometry; here it is a
        // caller's mistake worth an exception.
        for (const auto& [name, v] : {std::pair{"angle_min", g.angle_min},
                                      {"angle_increment", g.angle_increment},
                                      {"range_min", g.range_min},
                                      {"range_max", g.range_max}}) {
          if (!std::isfinite(v)) {
            throw py::value_error(std::string(name) + " must be finite, got " + float_repr(v));
          }
        }
        const auto r = ranges_from_object(ranges);
        return points_to_array(points_from_ranges(g, r));
      },
      "ranges"_a, "angle_min"_a, "angle_increment"_a, py::kw_only(), "range_min"_a = 0.0,
      "range_max"_a = py::none(),
      R"doc(Converts laser ranges (sensor_msgs/LaserScan style) to sensor-frame points.

Reading k lies at angle angle_min + k * angle_increment. A reading that is None or NaN, infinite,
not positive, below range_min or above range_max is "no return" and skipped, so the result may
have fewer rows than ranges.

Args:
    ranges: 1-D numeric array (NaN = no return) or a sequence of numbers and None.
    angle_min: angle of ranges[0] in the sensor frame (rad).
    angle_increment: angle between consecutive readings (rad).
    range_min: readings below this are skipped (keyword only).
    range_max: readings above this are skipped; None: no upper limit (keyword only).

Returns:
    An (N, 2) float64 array of x, y rows in the sensor frame (x forward, y left).

Raises:
    ValueError: non-finite geometry or a ranges array that is not 1-D.
    TypeError: ranges of another type or dtype.)doc");
}

}  // namespace nlocsm::python
