// The `sacrwb` Python module (docs/python.md): the built-in simulator and the environment of
// env/environment.h with a PettingZoo-style parallel API, the config as the CLI takes it, and
// the rule controllers. Dicts keyed by agent (vehicle) id; observations are float32 numpy
// arrays; actions float32 arrays of shape (1,) in [-1, 1] or plain floats.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"

namespace py = pybind11;

namespace sacrwb::python {
namespace {

// The config as the CLI resolves it: defaults, then the TOML file, then key=value overrides.
experiment::TrainConfig load_config(const std::optional<std::string>& path,
                                    const std::vector<std::string>& overrides) {
  return experiment::load_train_config(path.value_or(""), overrides);
}

py::dict metrics_dict(const std::vector<std::pair<std::string, double>>& items) {
  py::dict d;
  for (const auto& [k, v] : items) d[py::str(k)] = v;
  return d;
}

// One episode of the multi-agent environment: every controlled vehicle in the control zone is
// an agent; vehicles the controller does not drive follow the 'human' model.
class ParallelEnv {
 public:
  ParallelEnv(const std::optional<std::string>& config, const std::vector<std::string>& overrides,
              std::optional<std::uint64_t> seed)
      : cfg_(load_config(config, overrides)), human_(cfg_.control.human), seed_(seed.value_or(1)) {
    if (cfg_.scenario.network.nodes() > 1)
      throw ConfigError("", "network.rows",
                        "ParallelEnv takes one intersection (grids: the C++ environment)");
    env_ = std::make_unique<env::Environment>(
        cfg_.env, [this](std::uint64_t s) -> std::unique_ptr<sim::Backend> {
          return std::make_unique<sim::World>(cfg_.scenario, s);
        });
    if (cfg_.scenario.world.rv_rate < 1.0) env_->set_background(&human_);
  }

  py::tuple reset(std::optional<std::uint64_t> seed) {
    if (seed) seed_ = *seed;
    env_->reset(seed_);
    py::dict infos;
    for (sim::VehicleId id : env_->agent_ids()) infos[py::int_(id)] = py::dict();
    return py::make_tuple(observations(), infos);
  }

  py::tuple step(const py::dict& actions) {
    if (env_->done()) throw py::value_error("step: the episode has ended; call reset()");
    std::vector<float> a;
    a.reserve(env_->agent_ids().size());
    for (sim::VehicleId id : env_->agent_ids()) {
      const py::int_ key(id);
      if (!actions.contains(key))
        throw py::key_error("step: no action for agent " + std::to_string(id));
      const py::array_t<float, py::array::forcecast> x =
          py::array_t<float, py::array::forcecast>::ensure(actions[key]);
      if (!x || x.size() != 1)
        throw py::value_error("step: the action of agent " + std::to_string(id) +
                              " must be a float or an array of shape (1,)");
      a.push_back(*x.data());
    }
    if (static_cast<std::size_t>(py::len(actions)) != a.size())
      throw py::key_error("step: actions for vehicles that are not agents now");
    // Outcomes of this step by agent (an agent ends when it crosses its stop line; its
    // outcome comes when it leaves the box or collides, often a step or more later).
    const env::StepResult& r = env_->step(a);
    py::dict rewards, terminations, truncations, infos;
    for (const env::Transition& t : r.transitions) {
      const py::int_ key(t.id);
      rewards[key] = t.parts.total(cfg_.env.reward);
      terminations[key] = t.terminated;
      truncations[key] = !t.terminated && r.truncated;
      py::dict info;
      info["r_eff"] = t.parts.eff;
      info["r_safe"] = t.parts.safe;
      info["r_delay"] = t.parts.delay;
      info["r_social"] = t.parts.social;
      info["acc_mps2"] = t.acc_mps2;
      infos[key] = info;
    }
    py::dict outcomes;
    for (const env::Outcome& o : r.outcomes) outcomes[py::int_(o.id)] = o.collision;
    for (auto item : infos) {
      py::dict info = py::reinterpret_borrow<py::dict>(item.second);
      info["outcomes"] = outcomes;  // every vehicle whose outcome arrived this step
    }
    return py::make_tuple(observations(), rewards, terminations, truncations, infos);
  }

  // Empty once the episode is truncated, as PettingZoo's parallel API has it.
  std::vector<sim::VehicleId> agents() const {
    return env_->done() ? std::vector<sim::VehicleId>{} : env_->agent_ids();
  }
  int obs_dim() const { return env::obs_dim(cfg_.env.obs); }
  py::dict observation_space(py::object) const {
    py::dict d;
    d["shape"] = py::make_tuple(obs_dim());
    d["dtype"] = "float32";
    return d;
  }
  py::dict action_space(py::object) const {
    py::dict d;
    d["shape"] = py::make_tuple(1);
    d["low"] = -1.0;
    d["high"] = 1.0;
    d["dtype"] = "float32";
    return d;
  }
  std::int64_t steps() const { return env_->steps(); }
  py::dict metrics() const { return metrics_dict(env_->metrics().items()); }

 private:
  py::dict observations() const {
    py::dict obs;
    const int dim = obs_dim();
    const std::vector<float>& all = env_->observations();
    const auto& ids = env_->agent_ids();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      py::array_t<float> o(dim);
      std::copy(all.begin() + static_cast<std::ptrdiff_t>(k * dim),
                all.begin() + static_cast<std::ptrdiff_t>((k + 1) * dim), o.mutable_data());
      obs[py::int_(ids[k])] = o;
    }
    return obs;
  }

  experiment::TrainConfig cfg_;
  control::HumanController human_;
  std::uint64_t seed_;
  std::unique_ptr<env::Environment> env_;
};

// A shipped model's or trained run's actor on numpy observations: (obs_dim,) -> (1,),
// (n, obs_dim) -> (n,), or a dict of observations -> a dict of actions.
class Policy {
 public:
  explicit Policy(const std::string& run_dir)
      : cfg_(load_config(run_dir + "/config.toml", {})),
        fn_(experiment::load_policy_function(run_dir, cfg_)) {}

  py::object call(const py::object& obs) const {
    if (py::isinstance<py::dict>(obs)) {
      py::dict out;
      for (auto item : py::reinterpret_borrow<py::dict>(obs))
        out[item.first] = act(py::reinterpret_borrow<py::object>(item.second));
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
  // The CLI's bad-input errors (file, line, key and what is allowed) as Python exceptions.
  // The base class first: pybind11 tries the translators registered last first.
  py::register_exception<sacrwb::Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<sacrwb::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<sacrwb::ConfigError>(m, "ConfigError", PyExc_ValueError);

  py::class_<ParallelEnv>(m, "ParallelEnv")
      .def(py::init<const std::optional<std::string>&, const std::vector<std::string>&,
                    std::optional<std::uint64_t>>(),
           py::arg("config") = py::none(), py::arg("overrides") = std::vector<std::string>{},
           py::arg("seed") = py::none(),
           "The paper's scenario with no arguments; config: a TOML file as `--config` takes "
           "it; overrides: 'section.key=value' strings as `--set` takes them.")
      .def("reset", &ParallelEnv::reset, py::arg("seed") = py::none(),
           "Starts an episode; returns (observations, infos), dicts keyed by agent id.")
      .def("step", &ParallelEnv::step, py::arg("actions"),
           "One decision step; returns (observations, rewards, terminations, truncations, "
           "infos).")
      .def_property_readonly("agents", &ParallelEnv::agents, "The current agents' ids.")
      .def("observation_space", &ParallelEnv::observation_space, py::arg("agent") = py::none())
      .def("action_space", &ParallelEnv::action_space, py::arg("agent") = py::none())
      .def_property_readonly("steps", &ParallelEnv::steps)
      .def("metrics", &ParallelEnv::metrics, "The episode's metrics so far (as `simulate`).");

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
  m.def("rule_controllers", &sacrwb::control::rule_controller_names,
        "The registered rule controllers.");
}
