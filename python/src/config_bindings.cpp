// MatchConfig, its nested SearchWindow and RefinerConfig, their enums and the profiles.

// Python.h first: it sets feature macros the standard headers read.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "nlocsm/match_config.hpp"

namespace nlocsm::python {
namespace {

using namespace pybind11::literals;

// The value protocol of the plain parameter structs, written once over their field names:
// keyword construction, to_dict, an eval-able repr, ==, copy and pickle.
template <class T>
void add_record_protocol(py::class_<T>& cls, std::vector<std::string> fields) {
  const std::string name = cls.attr("__name__").template cast<std::string>();
  auto apply = [name, fields](T& target, const py::dict& values) {
    // Set through a non-owning Python view so each field's own setter does the type checks.
    py::object view = py::cast(&target, py::return_value_policy::reference);
    for (const auto& [key, value] : values) {
      const auto k = key.template cast<std::string>();
      if (std::find(fields.begin(), fields.end(), k) == fields.end()) {
        throw py::type_error(name + "() got an unexpected keyword argument '" + k + "'");
      }
      view.attr(k.c_str()) = value;
    }
  };
  auto to_dict = [fields](const py::object& self) {
    py::dict d;
    for (const auto& f : fields) d[f.c_str()] = self.attr(f.c_str());
    return d;
  };
  cls.def(py::init([apply](const py::kwargs& kw) {
            T t;
            apply(t, kw);
            return t;
          }),
          ("Keyword arguments: any of the fields (" + [&] {
            std::string s;
            for (const auto& f : fields) s += (s.empty() ? "" : ", ") + f;
            return s;
          }() + "); the others keep the default profile's values.")
              .c_str());
  cls.def("to_dict", to_dict,
          "The fields as a dict (nested parameter objects stay objects); T(**d) rebuilds it.");
  cls.def("__repr__", [name, fields](const py::object& self) {
    std::string s = name + "(";
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const py::object v = self.attr(fields[k].c_str());
      // Enum values print as Algorithm.CSM (eval-able with the module's names), not <...: 1>.
      const bool is_enum = py::hasattr(v, "__members__");
      s += (k ? ", " : "") + fields[k] + "=" +
           (is_enum ? py::str(v) : py::repr(v)).template cast<std::string>();
    }
    return s + ")";
  });
  cls.def(
      "__eq__",
      [to_dict](const py::object& self, const py::object& other) {
        if (!py::isinstance(other, py::type::of(self))) return false;
        return to_dict(self).equal(to_dict(other));
      },
      "other"_a, "Field-by-field comparison.");
  cls.def("__copy__", [](const T& t) { return t; });
  cls.def("__deepcopy__", [](const T& t, const py::dict&) { return t; }, "memo"_a);
  cls.def(py::pickle([to_dict](const py::object& self) { return to_dict(self); },
                     [apply](const py::dict& state) {
                       T t;
                       apply(t, state);
                       return t;
                     }));
}

const char* const kWindowDoc = R"doc(The correlative search window around the initial pose.

The search covers initial +- linear_window_m in x and y (in steps of the searched level's cell
size) and initial +- angular_window_rad in theta (in angular_step_rad steps). Candidates far from
the initial pose can be penalised (translation_penalty, rotation_penalty; brute force only).

SearchWindow(**fields): keyword arguments set any field; the others keep the defaults.)doc";

const char* const kRefinerDoc = R"doc(Gauss-Newton fine match settings (the refinement after the search).

RefinerConfig(**fields): keyword arguments set any field; the others keep the defaults.)doc";

const char* const kConfigDoc = R"doc(Every parameter of a match.

MatchConfig() is the default profile (the project's best settings); MatchConfig.paper() is
Algorithm 2 as the paper writes it; MatchConfig.by_name("default" | "paper") picks one by name.
Keyword arguments set any field: MatchConfig(pool_factor=2, max_points=0).

Nested settings are live attributes: config.window.linear_window_m = 0.5 changes this config.
Fields are not checked when set; validate() says what is wrong, and ScanMatcher refuses an
invalid config with ValueError.)doc";

}  // namespace

void bind_config(py::module_& m) {
  py::enum_<Algorithm>(m, "Algorithm", "Which matcher runs.")
      .value("NLO_CSM", Algorithm::kNloCsm,
             "Coarse correlative search on the max-pooled grid, then Gauss-Newton (Algorithm 2).")
      .value("CSM", Algorithm::kCsm,
             "Conventional brute-force correlative search at full resolution (Algorithm 1).");

  py::enum_<SearchMethod>(m, "SearchMethod", "How the correlative step searches its window.")
      .value("BRUTE_FORCE", SearchMethod::kBruteForce,
             "Every candidate of the window on the searched level, vectorised: fastest for the "
             "small windows of tracking.")
      .value("BRANCH_AND_BOUND", SearchMethod::kBranchAndBound,
             "Branch and bound over max-pooled levels at full resolution: the full-resolution "
             "brute force's pose, faster on wide windows. No search penalty.")
      .value("BRANCH_AND_BOUND_ON_SEARCH_LEVEL", SearchMethod::kBranchAndBoundOnSearchLevel,
             "Branch and bound on the level the brute force searches: exactly BRUTE_FORCE's "
             "pose, faster on wide windows.");

  py::enum_<GradientFormula>(m, "GradientFormula", "The map gradient of the bilinear model.")
      .value("CORRECTED", GradientFormula::kCorrected,
             "d/dy from M(P11) - M(P10), scaled by 1/cell to world units (the default).")
      .value("PAPER_LITERAL", GradientFormula::kPaperLiteral,
             "Eq. (4) as printed, '+' for the '+-' and no 1/cell factor (cannot converge; kept "
             "to test it).");

  py::class_<SearchWindow> window(m, "SearchWindow", kWindowDoc);
  window
      .def_readwrite("linear_window_m", &SearchWindow::linear_window_m,
                     "Half-width of the search in x and in y, metres; [0, 50].")
      .def_readwrite("angular_window_rad", &SearchWindow::angular_window_rad,
                     "Half-width of the search in theta, radians; [0, 3.2].")
      .def_readwrite("angular_step_rad", &SearchWindow::angular_step_rad,
                     "Angular step of the search, radians; [1e-5, 3.2].")
      .def_readwrite("translation_penalty", &SearchWindow::translation_penalty,
                     "Score taken off candidates per m^2 of distance from the initial pose "
                     "(points x 255 x penalty x |dt|^2); 0: none. Brute force only.")
      .def_readwrite("rotation_penalty", &SearchWindow::rotation_penalty,
                     "Score taken off per rad^2 of rotation from the initial pose; 0: none.");
  add_record_protocol(window, {"linear_window_m", "angular_window_rad", "angular_step_rad",
                               "translation_penalty", "rotation_penalty"});

  py::class_<RefinerConfig> refiner(m, "RefinerConfig", kRefinerDoc);
  refiner
      .def_readwrite("coarse_to_fine", &RefinerConfig::coarse_to_fine,
                     "Run Gauss-Newton on the pooled levels SR, SR/2, ..., 1 in turn; False: on "
                     "the full-resolution grid only (Algorithm 2).")
      .def_readwrite("step_control", &RefinerConfig::step_control,
                     "Accept only steps that lower the cost, within a trust radius, and stop on "
                     "convergence; False: exactly max_iterations undamped steps.")
      .def_readwrite("max_iterations", &RefinerConfig::max_iterations,
                     "H/K evaluations per level, rejected trial steps included (the paper's "
                     "lambda); [0, 10000].")
      .def_readwrite("convergence_cell_fraction", &RefinerConfig::convergence_cell_fraction,
                     "Converged on the full grid when a step moves less than this fraction of a "
                     "cell; >= 0.")
      .def_readwrite("pooled_convergence_cell_fraction",
                     &RefinerConfig::pooled_convergence_cell_fraction,
                     "The same on the pooled levels (in their cell size); >= 0.")
      .def_readwrite("max_step_cells", &RefinerConfig::max_step_cells,
                     "Largest translation per step in cells (the initial trust radius); 0: no "
                     "limit.")
      .def_readwrite("pseudo_inverse", &RefinerConfig::pseudo_inverse,
                     "Step only in directions H observes (eigenvalues below degeneracy_ratio x "
                     "largest dropped); False: plain inverse, a singular H stops.")
      .def_readwrite("degeneracy_ratio", &RefinerConfig::degeneracy_ratio,
                     "Relative eigenvalue below which a direction counts as unobserved; [0, 1).")
      .def_readwrite("gradient", &RefinerConfig::gradient, "The GradientFormula of the map model.")
      .def_readwrite("pooled_residual_to_map_peak", &RefinerConfig::pooled_residual_to_map_peak,
                     "On pooled levels use residual peak - M (the level's largest cell) instead "
                     "of 1 - M.")
      .def_readwrite("coarse_prior_translation_weight",
                     &RefinerConfig::coarse_prior_translation_weight,
                     "Prior weight per point and m^2 keeping pooled-level Gauss-Newton near the "
                     "search's pose; 0: none; [0, 1e6].")
      .def_readwrite("coarse_prior_rotation_weight", &RefinerConfig::coarse_prior_rotation_weight,
                     "Prior weight per point and rad^2 (as above); 0: none; [0, 1e6].");
  add_record_protocol(refiner,
                      {"coarse_to_fine", "step_control", "max_iterations",
                       "convergence_cell_fraction", "pooled_convergence_cell_fraction",
                       "max_step_cells", "pseudo_inverse", "degeneracy_ratio", "gradient",
                       "pooled_residual_to_map_peak", "coarse_prior_translation_weight",
                       "coarse_prior_rotation_weight"});

  auto by_name = [](const std::string& name) {
    auto c = profile_by_name(name);
    if (!c) {
      throw py::value_error("unknown profile '" + name + "' (expected 'default', 'paper' or 'full-grid')");
    }
    return *c;
  };

  py::class_<MatchConfig> config(m, "MatchConfig", kConfigDoc);
  config
      .def_readwrite("algorithm", &MatchConfig::algorithm, "The Algorithm: NLO_CSM or CSM.")
      .def_readwrite("search", &MatchConfig::search, "The SearchMethod of the correlative step.")
      .def_readwrite("window", &MatchConfig::window, "The SearchWindow (a live, nested object).")
      .def_readwrite("pool_factor", &MatchConfig::pool_factor,
                     "SR, the max-pooling factor of the coarse grid; [1, 64].")
      .def_readwrite("cell_exponent", &MatchConfig::cell_exponent,
                     "Search and Gauss-Newton run on p^cell_exponent; [0.1, 16].")
      .def_readwrite("max_points", &MatchConfig::max_points,
                     "Decimate each scan to at most this many points; 0 keeps all.")
      .def_readwrite("max_point_range_m", &MatchConfig::max_point_range_m,
                     "Points farther than this from the sensor are dropped, metres; > 0.")
      .def_readwrite("refiner", &MatchConfig::refiner,
                     "The RefinerConfig (a live, nested object).");
  add_record_protocol(config, {"algorithm", "search", "window", "pool_factor", "cell_exponent",
                               "max_points", "max_point_range_m", "refiner"});
  config
      .def(
          "validate", [](const MatchConfig& c) { return validate(c); },
          "None when the config is usable, else a message naming the bad parameter (NaN and "
          "infinite values included).")
      .def_static("default", &default_profile,
                  "The default profile: the project's best settings (same as MatchConfig()).")
      .def_static("paper", &paper_profile,
                  "Algorithm 2 as the paper writes it: SR = 4, n = 90, 50 fixed undamped "
                  "iterations on the full grid with a plain 3x3 inverse (corrected gradient).")
      .def_static("full_grid", &full_grid_profile,
                  "The default profile with Gauss-Newton on the full grid only and a plain "
                  "inverse: what the accelerator's match unit runs in one call.")
      .def_static("by_name", by_name, "name"_a,
                  "The profile called `name`: 'default', 'paper' or 'full-grid'. Raises "
                  "ValueError otherwise.");

  m.def("default_profile", &default_profile, "Same as MatchConfig.default().");
  m.def("paper_profile", &paper_profile, "Same as MatchConfig.paper().");
  m.def("full_grid_profile", &full_grid_profile, "Same as MatchConfig.full_grid().");
  m.def("profile_by_name", by_name, "name"_a,
        "Same as MatchConfig.by_name(name): 'default', 'paper' or 'full-grid'; ValueError "
        "otherwise.");
}

}  // namespace nlocsm::python
