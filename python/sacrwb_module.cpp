// The `sacrwb` Python module (docs/python.md): the built-in simulator and the environment of
// env/environment.h with a PettingZoo-style parallel API (parallel_env.cpp), n worlds at once
// (vector_env.cpp), the config as the CLI takes it, trained policies and the rule controllers.
// Dicts keyed by agent (vehicle) id; observations are float32 numpy arrays; actions float32
// arrays of shape (1,) in [-1, 1] or plain floats.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "bindings.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/data_path.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/core/version.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/network.h"

namespace sacrwb::python {
namespace {

// A shipped model's or trained run's actor on numpy observations: (obs_dim,) -> (1,),
// (n, obs_dim) -> (n,), or a dict of observations -> a dict of actions.
class Policy {
 public:
  // A relative run_dir missing here is looked up in the data search path (core/data_path.h).
  explicit Policy(const std::string& run_dir)
      : dir_(find_data(run_dir)),
        cfg_(load_config(dir_ + "/config.toml", {})),
        fn_(experiment::load_policy_function(dir_, cfg_)) {}

  py::object call(const py::object& obs) const {
    if (py::isinstance<py::dict>(obs)) {
      py::dict out;
      for (auto item : py::reinterpret_borrow<py::dict>(obs)) {
        try {
          out[item.first] = act(py::reinterpret_borrow<py::object>(item.second));
        } catch (const InputError& e) {  // name the agent, not the row
          throw InputError("policy: agent " + py::str(item.first).cast<std::string>() + ": " +
                           e.what());
        }
      }
      return out;
    }
    return act(obs);
  }
  int obs_dim() const { return fn_.obs_dim; }

 private:
  py::array_t<float> act(const py::object& obs) const {
    const auto x = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obs);
    if (!x || (x.ndim() != 1 && x.ndim() != 2) || x.shape(x.ndim() - 1) != fn_.obs_dim)
      throw py::value_error("policy: observations must have shape (" + std::to_string(fn_.obs_dim) +
                            ",) or (n, " + std::to_string(fn_.obs_dim) + ")");
    const std::int64_t n = x.ndim() == 1 ? 1 : x.shape(0);
    const std::vector<float> a = fn_.act(x.data(), n);
    py::array_t<float> out(static_cast<py::ssize_t>(n));
    std::copy(a.begin(), a.end(), out.mutable_data());
    return out;
  }

  std::string dir_;
  experiment::TrainConfig cfg_;
  experiment::PolicyFunction fn_;
};

// A rule controller for an episode of `steps` decision steps, as `sacrwb simulate`: the metrics.
py::dict simulate(const std::string& controller, const std::optional<std::string>& config,
                  const std::vector<std::string>& overrides, std::uint64_t seed,
                  std::int64_t steps) {
  const experiment::TrainConfig cfg = load_config(config, overrides);
  if (steps < 1) throw ConfigError("", "", "steps: must be at least 1");
  control::EpisodeOptions opt;
  opt.decision_steps = steps;
  if (cfg.scenario.network.nodes() > 1) {
    sim::Network net(cfg.scenario, seed);
    const auto r = control::run_network_episode(
        net, [&] { return control::make_rule_controller(controller, cfg.control); },
        cfg.control.human, opt);
    return metrics_dict(r.metrics.items());
  }
  sim::World world(cfg.scenario, seed);
  auto c = control::make_rule_controller(controller, cfg.control);
  const auto r = control::run_episode(world, *c, cfg.control.human, opt);
  return metrics_dict(r.metrics.items());
}

}  // namespace
}  // namespace sacrwb::python

PYBIND11_MODULE(sacrwb, m) {
  using namespace sacrwb::python;
  m.doc() = "sacrwb: the built-in intersection simulator and its multi-agent environment";
  m.attr("__version__") = sacrwb::kVersion;
  m.attr("__commit__") = sacrwb::build_commit();
  // Where load_policy and the config paths look for shipped models and configs once installed.
  m.def("data_search_path", &sacrwb::data_search_path);
  // The CLI's bad-input errors (file, line, key and what is allowed) as Python exceptions.
  // The base class first: pybind11 tries the translators registered last first.
  py::register_exception<sacrwb::Error>(m, "Error", PyExc_RuntimeError);
  // As in C++, a ConfigError is an InputError (and both are ValueErrors).
  const auto& input_error =
      py::register_exception<sacrwb::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<sacrwb::ConfigError>(m, "ConfigError", input_error.ptr());

  bind_parallel_env(m);
  bind_vector_env(m);

  m.def(
      "write_sumo_scenario",
      [](const std::string& dir, const std::optional<std::string>& config,
         const std::vector<std::string>& overrides, std::uint64_t seed, double horizon_s) {
        // Bad input raises sacrwb.InputError naming the argument, never a bare RuntimeError.
        if (dir.empty())
          throw sacrwb::InputError("write_sumo_scenario: dir is empty; give a directory");
        if (!std::isfinite(horizon_s) || horizon_s <= 0)
          throw sacrwb::InputError("write_sumo_scenario: horizon_s = " + std::to_string(horizon_s) +
                                   " is not allowed; give a finite number of seconds > 0");
        const sacrwb::experiment::TrainConfig cfg = load_config(config, overrides);
        try {
          return sacrwb::sumo::write_scenario_files(cfg.scenario, seed, horizon_s, dir);
        } catch (const std::system_error& e) {  // std::filesystem: the directory is unusable
          throw sacrwb::InputError("write_sumo_scenario: cannot write into dir '" + dir +
                                   "': " + e.code().message() +
                                   "; give a directory that can be created and written");
        }
      },
      py::arg("dir"), py::arg("config") = py::none(),
      py::arg("overrides") = std::vector<std::string>{}, py::arg("seed") = 1,
      py::arg("horizon_s") = 1000.0,
      "Writes net.net.xml, routes.rou.xml and vehicles.rou.xml (the seed's arrivals) into dir "
      "for a SUMO run of one's own; returns the number of vehicles.");

  m.def("simulate", &simulate, py::arg("controller"), py::arg("config") = py::none(),
        py::arg("overrides") = std::vector<std::string>{}, py::arg("seed") = 1,
        py::arg("steps") = 1000,
        "One episode of a rule controller, as `sacrwb simulate`; returns its metrics.");
  py::class_<Policy>(m, "Policy")
      .def("__call__", &Policy::call, py::arg("obs"),
           "Deterministic actions in [-1, 1]: (obs_dim,) -> (1,), (n, obs_dim) -> (n,), or a "
           "dict of observations -> a dict of actions.")
      .def_property_readonly("obs_dim", &Policy::obs_dim);
  m.def(
      "load_policy", [](const std::string& run_dir) { return Policy(run_dir); }, py::arg("run_dir"),
      "A trained run's (or shipped model's) actor, callable on numpy observations; the actions "
      "before any shield or safety layer.");
  m.def("derive_seed", &sacrwb::derive_seed, py::arg("seed"), py::arg("stream"),
        "The seed of stream `stream` of `seed`: `sacrwb eval` runs episode e of seed s on "
        "derive_seed(s, e).");
  m.def("rule_controllers", &sacrwb::control::rule_controller_names,
        "The registered rule controllers.");
}
