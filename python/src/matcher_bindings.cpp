// ScanMatcher (single and batch matches, GIL released, one mutex per matcher) and MatchResult.

// Python.h first: it sets feature macros the standard headers read.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::python {
namespace {

using namespace pybind11::literals;

// The C++ matcher reuses internal buffers and is not thread-safe; the mutex makes Python
// threads sharing one matcher take turns (with the GIL released, they would otherwise race).
struct GuardedMatcher {
  std::unique_ptr<ScanMatcher> matcher;
  std::mutex mutex;
};

std::unique_ptr<GuardedMatcher> make_matcher(const ProbabilityGrid& grid,
                                             const MatchConfig& config) {
  if (auto err = validate(config)) throw py::value_error("invalid MatchConfig: " + *err);
  if (grid.empty()) throw py::value_error("the map is empty");
  auto g = std::make_unique<GuardedMatcher>();
  // Copied while the GIL is held: another Python thread may change the objects afterwards.
  ProbabilityGrid own_grid = grid;
  const MatchConfig own_config = config;
  // Building the pyramid of a large map takes a while; Python threads may run meanwhile.
  py::gil_scoped_release release;
  g->matcher = std::make_unique<ScanMatcher>(std::move(own_grid), own_config);
  return g;
}

std::vector<Pose2D> poses_from_object(const py::handle& obj, const std::string& what) {
  std::vector<Pose2D> out;
  if (py::isinstance<py::array>(obj)) {
    const auto arr = py::reinterpret_borrow<py::array>(obj);
    const char kind = arr.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      throw py::type_error(what + " must be a numeric (M, 3) array of x, y, theta rows, got dtype " +
                           dtype_text(arr.dtype()));
    }
    if (arr.ndim() != 2 || arr.shape(1) != 3) {
      throw py::value_error(what + " must have shape (M, 3) (one x, y, theta row per scan), got "
                            "shape " + shape_text(arr));
    }
    const auto values = py::array_t<double, py::array::forcecast>::ensure(arr);
    if (!values) throw py::error_already_set();
    const auto a = values.unchecked<2>();
    out.reserve(static_cast<std::size_t>(a.shape(0)));
    for (py::ssize_t k = 0; k < a.shape(0); ++k) out.push_back({a(k, 0), a(k, 1), a(k, 2)});
    return out;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj)) {
    throw py::type_error(what + " must be an (M, 3) array or a sequence of poses, got " +
                         type_name(obj));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  out.reserve(seq.size());
  std::size_t k = 0;
  for (const py::handle item : seq) {
    out.push_back(pose_from_object(item, what + "[" + std::to_string(k++) + "]"));
  }
  return out;
}

py::array_t<double> hessian_array(const MatchResult& r) {
  py::array_t<double> out({py::ssize_t{3}, py::ssize_t{3}});
  auto o = out.mutable_unchecked<2>();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) o(a, b) = r.hessian(a, b);
  }
  return out;
}

const char* const kResultDoc = R"doc(The outcome of one match (read-only).

status is the C++ status word: "ok", "no_points" (no valid point after filtering), "out_of_map"
(no point on an occupied cell anywhere in the window), "degenerate" (the scan does not observe
every pose direction: rank < 3; unobserved directions kept from the coarse pose) or
"invalid_input" (a non-finite initial pose). A match never raises for a bad scan or pose: the
status and message say what went wrong.)doc";

const char* const kMatcherDoc = R"doc(Matches 2D scans against a Grid: NLO-CSM or conventional CSM.

ScanMatcher(grid, config=MatchConfig()) copies the grid and builds its max-pooled levels once;
then match() and match_batch() may be called any number of times.

Threads: the GIL is released while matching, so matches on different ScanMatcher objects run in
parallel from Python threads. One ScanMatcher reuses internal buffers: calls on the same object
from several threads are serialised by a lock (same results as sequential calls, no speed-up);
use one matcher per thread for parallelism.

Raises ValueError when the config is invalid (see MatchConfig.validate(); NaN or infinite values
included) or the grid is empty.)doc";

}  // namespace

void bind_matcher(py::module_& m) {
  py::class_<MatchResult>(m, "MatchResult", kResultDoc)
      .def_property_readonly(
          "pose", [](const MatchResult& r) { return r.pose; },
          "The matched sensor pose (Pose2D) in the map frame, theta in (-pi, pi].")
      .def_property_readonly(
          "coarse_pose", [](const MatchResult& r) { return r.coarse_pose; },
          "The best pose (Pose2D) of the correlative search.")
      .def_readonly("score", &MatchResult::score,
                    "Mean interpolated probability of the map (as given) at the scan points, at "
                    "pose; higher is better.")
      .def_readonly("coarse_score", &MatchResult::coarse_score,
                    "Mean pooled cell of the search map (p^cell_exponent) at coarse_pose.")
      .def_property_readonly(
          "status", [](const MatchResult& r) { return std::string(to_string(r.status)); },
          "'ok', 'no_points', 'out_of_map', 'degenerate' or 'invalid_input'.")
      .def_property_readonly(
          "ok", [](const MatchResult& r) { return r.status == MatchStatus::kOk; },
          "True when status is 'ok'.")
      .def_readonly("message", &MatchResult::message, "Why, when status is not 'ok'; else ''.")
      .def_readonly("rank", &MatchResult::rank,
                    "Pose directions the Hessian observes at pose (3 = all).")
      .def_readonly("iterations", &MatchResult::iterations, "Gauss-Newton steps over all levels.")
      .def_readonly("evaluations", &MatchResult::evaluations,
                    "H/K evaluations over all levels, rejected trial steps included.")
      .def_readonly("points_used", &MatchResult::points_used,
                    "Points matched, after filtering and decimation to max_points.")
      .def_readonly("points_dropped", &MatchResult::points_dropped,
                    "Points dropped as non-finite (NaN, inf) or beyond max_point_range_m.")
      .def_property_readonly(
          "hessian", &hessian_array,
          "A new (3, 3) float64 array: H = sum J^T J at pose on the full grid of the objective "
          "(p^cell_exponent), in (x [m], y [m], theta [rad]); symmetric. sigma^2 * inv(H) "
          "approximates the pose covariance for a residual noise sigma.")
      .def("__repr__", [](const MatchResult& r) {
        return "MatchResult(status='" + std::string(to_string(r.status)) + "', pose=Pose2D(x=" +
               float_repr(r.pose.x) + ", y=" + float_repr(r.pose.y) +
               ", theta=" + float_repr(r.pose.theta) + "), score=" + float_repr(r.score) +
               ", rank=" + std::to_string(r.rank) + ", iterations=" +
               std::to_string(r.iterations) + ", points_used=" + std::to_string(r.points_used) +
               ")";
      });

  py::class_<GuardedMatcher>(m, "ScanMatcher", kMatcherDoc)
      .def(py::init(&make_matcher), "grid"_a, py::arg_v("config", MatchConfig{}, "MatchConfig()"),
           "Builds a matcher for `grid` (copied) with `config`.\n\n"
           "Args:\n"
           "    grid: the Grid to match against.\n"
           "    config: the MatchConfig (copied; later changes to it do not affect this "
           "matcher).\n\n"
           "Raises:\n"
           "    ValueError: an invalid config (the message names the parameter) or an empty "
           "grid.")
      .def(
          "match",
          [](GuardedMatcher& self, const PointsArg& points, const PoseArg& initial) {
            const PointScan scan = points_from_array(points, "points");
            const Pose2D start = pose_from_object(initial, "initial");
            // GIL first, then the lock: a thread waiting for the lock must not hold the GIL.
            py::gil_scoped_release release;
            const std::lock_guard lock(self.mutex);
            return self.matcher->match(scan, start);
          },
          "points"_a, "initial"_a,
          R"doc(Matches one scan.

Args:
    points: (N, 2) float64 or float32 array of x, y rows in the sensor frame (x forward, y left),
        metres. Any strides; lists convert as numpy.asarray would. NaN or infinite rows are
        dropped (counted in points_dropped); an (N, 2) array with no valid row gives status
        'no_points'.
    initial: the initial guess of the sensor pose in the map frame: a Pose2D or (x, y, theta).

Returns:
    A MatchResult. A non-finite initial pose gives status 'invalid_input' (no exception).

Raises:
    TypeError: points not a float32/float64 array, or initial not a pose.
    ValueError: points not of shape (N, 2), or initial not of length 3.)doc")
      .def(
          "match_batch",
          [](GuardedMatcher& self, const ScansArg& scans, const PosesArg& initials) {
            if (!py::isinstance<py::sequence>(scans) || py::isinstance<py::str>(scans)) {
              throw py::type_error("scans must be a sequence of (N_i, 2) arrays, got " +
                                   type_name(scans));
            }
            const auto seq = py::reinterpret_borrow<py::sequence>(scans);
            const std::vector<Pose2D> starts = poses_from_object(initials, "initials");
            if (seq.size() != starts.size()) {
              throw py::value_error("got " + std::to_string(seq.size()) + " scans but " +
                                    std::to_string(starts.size()) + " initial poses");
            }
            // Every array is converted before the GIL is released; the loop then allocates
            // nothing per point.
            std::vector<PointScan> batch;
            batch.reserve(starts.size());
            std::size_t k = 0;
            for (const py::handle s : seq) {
              batch.push_back(points_from_array(s, "scans[" + std::to_string(k++) + "]"));
            }
            std::vector<MatchResult> results;
            results.reserve(batch.size());
            {
              py::gil_scoped_release release;
              const std::lock_guard lock(self.mutex);
              for (std::size_t i = 0; i < batch.size(); ++i) {
                results.push_back(self.matcher->match(batch[i], starts[i]));
              }
            }
            py::list out;
            for (auto& r : results) out.append(py::cast(std::move(r)));
            return out;
          },
          "scans"_a, "initials"_a,
          R"doc(Matches many scans in order, with the GIL released for the whole batch.

Args:
    scans: a sequence of M (N_i, 2) float64/float32 point arrays (as for match()).
    initials: an (M, 3) array of x, y, theta rows, or a sequence of M poses (Pose2D or
        3-sequences).

Returns:
    A list of M MatchResult, result k for scans[k]; the same as M calls of match().

Raises:
    TypeError / ValueError: as for match(), naming the offending scans[k] or initials[k];
        ValueError when the counts of scans and poses differ.)doc")
      .def(
          "set_window",
          [](GuardedMatcher& self, const SearchWindow& window) {
            const SearchWindow own = window;  // the Python object may change once the GIL is free
            py::gil_scoped_release release;
            const std::lock_guard lock(self.mutex);
            self.matcher->set_window(own);
          },
          "window"_a,
          "Sets the SearchWindow of the next matches (the grid's levels are kept).\n\n"
          "Args:\n"
          "    window: the new SearchWindow.\n\n"
          "Raises:\n"
          "    ValueError: a window MatchConfig.validate() refuses.")
      .def_property_readonly(
          "grid", [](const GuardedMatcher& self) -> const ProbabilityGrid& {
            return self.matcher->grid();
          },
          py::return_value_policy::reference_internal,
          "The matcher's Grid (its own copy; read-only, kept alive by the matcher).")
      .def_property_readonly(
          "config",
          [](GuardedMatcher& self) {
            py::gil_scoped_release release;
            const std::lock_guard lock(self.mutex);
            return self.matcher->config();
          },
          "A copy of the matcher's MatchConfig (changing it does not affect the matcher; see "
          "set_window).")
      .def("__repr__", [](const GuardedMatcher& self) {
        const ProbabilityGrid& g = self.matcher->grid();
        return "ScanMatcher(grid=Grid(width=" + std::to_string(g.width()) +
               ", height=" + std::to_string(g.height()) +
               ", resolution=" + float_repr(g.resolution()) + "), algorithm=" +
               (self.matcher->config().algorithm == Algorithm::kNloCsm ? "NLO_CSM" : "CSM") +
               ")";
      });
}

}  // namespace nlocsm::python
