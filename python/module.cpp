// gaitlab._core, the extension behind the `gaitlab` Python package (docs/design.md §14): the
// tracking task behind Gymnasium's conventions, a trained policy, and the greedy evaluation that
// writes a run folder. It wraps what the command line runs — app's experiment loading with --set
// overrides, SimTask (sim2d::TrackingEnv over the plant of sim.engine), agent::Dqn::Load,
// app::lab::Evaluate and WriteEvaluation, render's rollout frame — and adds no task logic of its
// own.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <yaml-cpp/yaml.h>

#include "agent/checkpoint.h"
#include "agent/dqn.h"
#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"
#include "app/lab/run_folder.h"
#include "app/lab/sim_task.h"
#include "app/lab/suite.h"
#include "app/lab/trainer.h"
#include "app/lab/usage_error.h"
#include "app/schema/config_schema.h"
#include "base/demand.h"
#include "base/files.h"
#include "render/video.h"
#include "sim2d/tracking_env.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// Conversions

/// The observation: one copy of the env's state, as float32 (what the DQN sees).
py::array_t<float> ToObservation(const Eigen::VectorXd& state) {
  py::array_t<float> obs(state.size());
  float* out = obs.mutable_data();
  for (Eigen::Index i = 0; i < state.size(); ++i) out[i] = static_cast<float>(state[i]);
  return obs;
}

template <int N>
py::array_t<double> ToArray(const Eigen::Matrix<double, N, 1>& v) {
  return py::array_t<double>(N, v.data());
}

/// A key's value (YAML flow text, as --list-keys prints it) as a Python value of the key's type.
py::object KeyValue(const app::schema::KeyInfo& key) {
  const YAML::Node node = YAML::Load(key.default_value);
  auto scalar = [&key](const YAML::Node& n) -> py::object {
    if (key.type == "bool") return py::bool_(n.as<bool>());
    if (key.type == "integer" || key.type.ends_with("integers")) return py::int_(n.as<long long>());
    if (key.type == "unsigned integer") return py::int_(n.as<unsigned long long>());
    if (key.type == "number" || key.type.ends_with("numbers")) return py::float_(n.as<double>());
    return py::str(n.as<std::string>());
  };
  if (!node.IsSequence()) return scalar(node);
  py::list list;
  for (const YAML::Node& element : node) list.append(scalar(element));
  return list;
}

/// The evaluation metrics of docs/design.md §5 as a dict: summary.json's evaluation keys
/// (app::lab::EvalMetricsJson, NaN as None) and `completed`, the cycles completed.
py::dict ToDict(const app::lab::EvalMetrics& m) {
  py::dict d = py::module_::import("json").attr("loads")(app::lab::EvalMetricsJson(m).dump());
  d["completed"] = m.completed;
  return d;
}

render::RampShape ToRampShape(const std::optional<sim2d::RampGeometry>& ramp) {
  render::RampShape shape;
  if (ramp) shape = {ramp->x0_m, ramp->base_m, ramp->height_m, ramp->run_m};
  return shape;
}

/// An action from Python, checked: a bad one is the caller's mistake, not an assert.
int CheckedAction(std::int64_t a, int num_actions) {
  if (a < 0 || a >= num_actions) {
    throw py::value_error("action " + std::to_string(a) + " is not in [0, " +
                          std::to_string(num_actions) + ")");
  }
  return static_cast<int>(a);
}

/// `action` as an action index: a Python or NumPy integer in [0, num_actions). A bool, a float
/// (NumPy's too) or anything else is refused: converted, 2.9 would run action 2 and True action 1.
int ActionOf(const py::handle& action, int num_actions) {
  const std::string type = Py_TYPE(action.ptr())->tp_name;
  const bool boolean = PyBool_Check(action.ptr()) || type == "numpy.bool_" || type == "numpy.bool";
  PyObject* index = boolean ? nullptr : PyNumber_Index(action.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    throw py::type_error("action " + py::repr(action).cast<std::string>() + " of type " + type +
                         ": expected an integer in [0, " + std::to_string(num_actions) + ")");
  }
  int overflow = 0;
  const long long a = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (overflow != 0) {
    throw py::value_error("action " + py::repr(action).cast<std::string>() + " is not in [0, " +
                          std::to_string(num_actions) + ")");
  }
  return CheckedAction(a, num_actions);
}

/// The greedy controller of a Python callable obs → action, for app::lab::Evaluate.
app::lab::ControllerStep PythonController(const py::function& act) {
  return [act](sim2d::TrackingEnv& env, const Eigen::VectorXd& state) {
    return env.Step(ActionOf(act(ToObservation(state)), env.num_actions()));
  };
}

// ---------------------------------------------------------------------------------------------
// Env

/// One experiment's simulated limb and tracking env, stepped from Python.
class Env {
 public:
  /// Loads `experiment` (empty: the defaults) with `sets` (KEY=VALUE, the CLI's --set) and builds
  /// the limb and env with the generator at the evaluation seed (`gaitlab eval`'s env).
  Env(const std::string& experiment, const std::vector<std::string>& sets)
      : experiment_(experiment.empty() ? app::lab::ExperimentSchema().LoadDefaults(sets)
                                       : app::lab::LoadExperiment(experiment, sets)) {
    if (!experiment_.sweep.empty()) {
      std::string keys;
      for (const app::schema::Assignment& a : experiment_.sweep.front().assignments) {
        keys += (keys.empty() ? "" : ", ") + a.key;
      }
      throw py::value_error((experiment.empty() ? std::string("the overrides") : experiment) +
                            " is a sweep of " + std::to_string(experiment_.sweep.size()) +
                            " variants over " + keys +
                            ": an Env is one experiment, give each swept key in overrides");
    }
    task_ = std::make_unique<app::lab::SimTask>(app::lab::ForEvaluation(experiment_.config),
                                                app::lab::EvalSeed(experiment_.config));
  }

  py::tuple Reset(std::optional<std::uint64_t> seed, bool next_cycle) {
    if (next_cycle) {
      if (seed) throw py::value_error("reset: next_cycle goes on without re-seeding; drop seed");
      if (!Task().env.cycle_completed()) {
        throw py::value_error(
            "reset(options={'next_cycle': True}) follows a step that completed a cycle");
      }
      const Eigen::VectorXd state = Task().env.ContinueNextCycle();
      open_ = true;
      history_.clear();  // a frame shows the current cycle: the history stays one cycle long
      Record();
      return py::make_tuple(ToObservation(state), ResetInfo());
    }
    // A new seed is a fresh limb and env with the generator there, as each training interval and
    // the evaluation build theirs.
    if (seed)
      task_ =
          std::make_unique<app::lab::SimTask>(app::lab::ForEvaluation(experiment_.config), *seed);
    const Eigen::VectorXd state = Task().env.Reset();
    open_ = true;
    t_s_ = 0.0;
    history_.clear();
    Record();
    return py::make_tuple(ToObservation(state), ResetInfo());
  }

  py::tuple Step(const py::object& action) {
    if (!open_) {
      throw std::runtime_error(
          "step: no episode is running (call reset() first, and again after terminated or "
          "truncated)");
    }
    sim2d::TrackingEnv& env = Task().env;
    const sim2d::StepResult r = env.Step(ActionOf(action, env.num_actions()));
    open_ = !r.done();
    t_s_ += env.control_period_s();
    Record();
    const sim2d::StepInfo& s = r.info;
    py::dict info;
    info["reached"] = s.reached;
    info["cycle_completed"] = s.cycle_completed;
    info["fail_cause"] = sim2d::ToString(s.fail_cause);
    info["tau_nm"] = ToArray(s.tau_nm);
    info["torque_diff_nm"] = s.torque_diff_nm;
    info["distance_m"] = s.distance_m;
    info["path_err_m"] = s.path_err_m;
    info["endpoint_W_m"] = ToArray(s.endpoint_W_m);
    info["target_W_m"] = ToArray(s.target_W_m);
    info["point"] = s.point;
    info["cycle"] = s.cycle;
    info["step"] = s.step;
    info["ramp_appeared"] = s.ramp_appeared;
    // The reward's terms, named as eval.csv's columns; they sum to `reward`.
    static const std::vector<std::string> names = app::lab::RewardColumns();
    const auto terms = s.terms.values();
    for (std::size_t k = 0; k < terms.size(); ++k) info[py::str(names[k])] = terms[k];
    return py::make_tuple(ToObservation(r.state), r.reward, r.terminal, r.truncated, info);
  }

  /// The same steps as a Python loop of reset/step, without Python in between (the benchmark's
  /// C++ side): resets first and after every episode's end; returns the steps run.
  std::int64_t StepsInCpp(const py::array& given) {
    // Integers only, each checked whole: a cast to int would wrap 2**40 to action 0 (a uint64
    // beyond int64's range becomes negative, and is refused so).
    const char kind = given.dtype().kind();
    if (kind != 'i' && kind != 'u') {
      throw py::type_error("steps_in_cpp: expected an array of integer actions, got dtype " +
                           py::str(given.dtype()).cast<std::string>());
    }
    const auto a =
        py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(given);
    sim2d::TrackingEnv& env = Task().env;
    const std::int64_t* actions = a.data();
    for (py::ssize_t i = 0; i < a.size(); ++i) CheckedAction(actions[i], env.num_actions());
    env.Reset();
    for (py::ssize_t i = 0; i < a.size(); ++i) {
      if (env.Step(CheckedAction(actions[i], env.num_actions())).done()) env.Reset();
    }
    open_ = false;
    return a.size();
  }

  py::dict Evaluate(const py::function& act, std::optional<int> cycles) {
    const app::lab::ExperimentConfig& config = experiment_.config;
    return ToDict(app::lab::EvaluateFresh(config, PythonController(act), Cycles(cycles), 0,
                                          app::lab::EvalSeed(config)));
  }

  py::dict WriteRun(const fs::path& out_dir, const py::function& act, std::optional<int> cycles,
                    const std::string& training_json, bool figures) {
    const app::lab::ExperimentConfig& config = experiment_.config;
    nlohmann::json extra = app::lab::TrainingSummary(std::nullopt);
    if (!training_json.empty()) extra.update(nlohmann::json::parse(training_json));
    fs::create_directories(out_dir);
    base::WriteFileAtomic(out_dir / "config.yaml", app::lab::EmitExperiment(experiment_));
    // The final evaluation of a run: a fresh limb at the evaluation seed (as `gaitlab run`).
    app::lab::SimTask task(app::lab::ForEvaluation(config), app::lab::EvalSeed(config));
    return ToDict(app::lab::WriteEvaluation(task.env, PythonController(act), Cycles(cycles),
                                            experiment_.name, config, out_dir, extra,
                                            figures && config.output.figures));
  }

  py::array_t<std::uint8_t> Render() const {
    if (history_.empty()) throw std::runtime_error("render: call reset() first");
    const sim2d::TrackingEnv& env = Task().env;
    std::vector<render::GaitPoint> gait;
    const auto& plan = env.plan();
    for (std::size_t i = 0; i < plan.size(); ++i) {
      render::GaitPoint g;
      g.cycle = env.cycle();
      g.point = static_cast<int>(i);
      g.p_W = {plan[i].p_W_m.x(), plan[i].p_W_m.y()};
      g.stance = plan[i].phase == sim2d::Phase::kStance;
      g.ground_offset_m = env.cycle_ground_offset_m() + plan[i].ground_offset_m;
      g.ramp = ToRampShape(env.ramp());
      gait.push_back(g);
    }
    const render::RgbImage image = render::DrawRolloutFrame(history_, gait, history_.size() - 1,
                                                            experiment_.config.render.style);
    py::array_t<std::uint8_t> out(std::vector<py::ssize_t>{image.height_px, image.width_px, 3});
    std::copy(image.rgb.begin(), image.rgb.end(), out.mutable_data());
    return out;
  }

  void Close() {
    task_.reset();
    history_.clear();
    open_ = false;
  }

  py::dict Config() const {
    py::dict d;
    for (const app::schema::KeyInfo& key : app::lab::ExperimentSchema().Keys(experiment_.config)) {
      d[py::str(key.key)] = KeyValue(key);
    }
    return d;
  }
  std::string ConfigYaml() const { return app::lab::EmitExperiment(experiment_); }
  py::array_t<double> DecodeAction(const py::object& action) const {
    const sim2d::TrackingEnv& env = Task().env;
    return ToArray(env.DecodeAction(ActionOf(action, env.num_actions())));
  }

  const std::string& name() const { return experiment_.name; }
  const std::string& description() const { return experiment_.description; }
  int num_actions() const { return Task().env.num_actions(); }
  int state_size() const { return Task().env.state_size(); }
  int points_per_cycle() const { return Task().env.gait().points_per_cycle(); }
  double control_period_s() const { return experiment_.config.sim.control_period_s; }
  std::uint64_t eval_seed() const { return app::lab::EvalSeed(experiment_.config); }

 private:
  app::lab::SimTask& Task() const {
    if (!task_) throw std::runtime_error("the env is closed");
    return *task_;
  }
  int Cycles(std::optional<int> cycles) const {
    const int n = cycles.value_or(experiment_.config.eval.cycles);
    if (n < 1) throw py::value_error("cycles = " + std::to_string(n) + ": expected at least 1");
    return n;
  }

  py::dict ResetInfo() const {
    const sim2d::TrackingEnv& env = Task().env;
    py::dict info;
    info["point"] = env.target_index();
    info["cycle"] = env.cycle();
    info["endpoint_W_m"] = ToArray(env.limb_state().endpoint_W_m());
    info["target_W_m"] = ToArray(env.target().p_W_m);
    return info;
  }

  // The episode's postures for Render, as the rollout video's records.
  void Record() {
    const sim2d::TrackingEnv& env = Task().env;
    const sim2d::LimbState& limb = env.limb_state();
    render::EvalStep e;
    e.cycle = env.cycle();
    e.step = static_cast<int>(history_.size());
    e.t_s = t_s_;
    e.stance = env.target().phase == sim2d::Phase::kStance;
    e.target_W = {env.target().p_W_m.x(), env.target().p_W_m.y()};
    for (int i = 0; i <= sim2d::kNumJoints; ++i)
      e.joints_W[i] = {limb.p_W_m[i].x(), limb.p_W_m[i].y()};
    e.ground_offset_m = env.cycle_ground_offset_m();
    for (int j = 0; j < sim2d::kNumJoints; ++j) e.tau_nm[j] = limb.tau_nm[j];
    e.ramp = ToRampShape(env.ramp());
    history_.push_back(e);
  }

  app::schema::Experiment<app::lab::ExperimentConfig> experiment_;
  std::unique_ptr<app::lab::SimTask> task_;
  bool open_ = false;  // an episode is running: step is allowed
  double t_s_ = 0.0;   // since the last reset, s
  std::vector<render::EvalStep> history_;
};

// ---------------------------------------------------------------------------------------------
// Training

/// A report of the trainer as a dict (EvaluationReport's fields).
py::dict ToDict(const app::lab::EvaluationReport& r) {
  py::dict d;
  d["attempt"] = r.attempt;
  d["completion"] = r.completion;
  d["rms_mm"] = r.rms_mm;
  d["torque_diff_nm"] = r.torque_diff_nm;
  d["best_completion"] = r.best_completion;
  d["best_rms_mm"] = r.best_rms_mm;
  d["best_torque_diff_nm"] = r.best_torque_diff_nm;
  return d;
}

/// Trains one experiment (not a sweep) into `run_dir` as `gaitlab run` trains it (config.yaml,
/// train.csv, last.ckpt, policy.ckpt) and stops there, without the final evaluation: a tuner's
/// trial. `on_evaluation(report) -> bool` hears every greedy evaluation; False ends training (a
/// pruned trial), an exception it raises ends it too and propagates. The GIL is released while
/// the C++ trains, so Python's threads (Optuna's heartbeat) go on meanwhile.
py::dict Train(const std::string& experiment_path, const std::vector<std::string>& sets,
               const fs::path& run_dir, const std::optional<py::function>& on_evaluation) {
  const auto experiment = app::lab::LoadExperiment(experiment_path, sets);
  const app::lab::ExperimentConfig& config = experiment.config;
  if (!experiment.sweep.empty()) {
    throw py::value_error(experiment_path + " is a sweep of " +
                          std::to_string(experiment.sweep.size()) +
                          " variants: train takes one experiment (set each swept key)");
  }
  if (config.controller != "dqn" || !config.policy_from.empty()) {
    throw py::value_error(experiment_path +
                          ": train needs controller dqn without policy_from (nothing to train)");
  }
  const std::vector<app::lab::ResolvedSuiteCondition> suite = app::lab::ResolveSuite(experiment);
  fs::create_directories(run_dir);
  base::WriteFileAtomic(run_dir / "config.yaml", app::lab::EmitExperiment(experiment));
  app::lab::EvaluationCallback callback;
  if (on_evaluation) {
    callback = [&on_evaluation](const app::lab::EvaluationReport& report) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C: KeyboardInterrupt
      return (*on_evaluation)(ToDict(report)).cast<bool>();
    };
  }
  app::lab::TrainResult result;
  {
    py::gil_scoped_release no_gil;
    result = app::lab::Train(config, suite, run_dir, false, nullptr, callback);
  }
  py::dict d;
  d["attempts"] = result.attempts;
  d["steps"] = result.steps;
  d["wall_s"] = result.wall_s;
  d["stopped"] = result.stopped_by_callback;
  d["best_completion"] = result.best_completion;
  d["best_rms_mm"] = result.best_rms_mm;
  d["best_torque_diff_nm"] = result.best_torque_diff_nm;
  return d;
}

// ---------------------------------------------------------------------------------------------
// Policy

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// A trained DQN's greedy policy (a run folder's policy.ckpt).
class Policy {
 public:
  /// `path`: a run folder (its policy.ckpt, checked against its config.yaml when there is one, as
  /// `gaitlab eval` does) or a `.ckpt` file (last.ckpt, say; not checked).
  explicit Policy(const fs::path& path)
      : checkpoint_(path.extension() == ".ckpt" ? path : path / "policy.ckpt"),
        dqn_(agent::Dqn::Load(checkpoint_.string())) {
    const fs::path config = path / "config.yaml";
    if (path.extension() != ".ckpt" && fs::exists(config)) {
      app::lab::CheckPolicyFits(dqn_, app::lab::LoadExperiment(config.string(), {}).config,
                                checkpoint_);
    }
  }

  int Act(const FloatArray& obs) const { return dqn_.ActGreedy(Checked(obs)); }
  py::array_t<float> QValues(const FloatArray& obs) const {
    const std::vector<float> q = dqn_.QValues(Checked(obs));
    return py::array_t<float>(static_cast<py::ssize_t>(q.size()), q.data());
  }

  /// The greedy network's layers (the one act and q_values use: the weight average when the run
  /// kept one, else the online network) as (weight (out × in), bias (out)) float32 pairs, input
  /// first: torch.nn.Linear's layout, for fine-tuning from Python.
  py::list Layers() const {
    const auto& net = dqn_.greedy();
    const std::span<const float> p = net.parameters();
    std::vector<int> sizes{net.input_dim()};
    sizes.insert(sizes.end(), net.hidden().begin(), net.hidden().end());
    sizes.push_back(net.output_dim());
    py::list layers;
    std::size_t offset = 0;
    for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
      const py::ssize_t in = sizes[l], out = sizes[l + 1];
      // Mlp stores W column-major (out × in), then b: as a row-major array that is in × out.
      py::array_t<float> w_t({in, out}, p.data() + offset);
      offset += static_cast<std::size_t>(in * out);
      py::array_t<float> b(out, p.data() + offset);
      offset += static_cast<std::size_t>(out);
      layers.append(py::make_tuple(w_t.attr("T").attr("copy")(), b));
    }
    GAITLAB_DEMAND(offset == p.size());
    return layers;
  }

  int state_dim() const { return dqn_.state_dim(); }
  int num_actions() const { return dqn_.num_actions(); }
  const std::vector<int>& hidden() const { return dqn_.config().hidden; }
  const fs::path& checkpoint() const { return checkpoint_; }

 private:
  std::span<const float> Checked(const FloatArray& obs) const {
    if (obs.ndim() != 1 || obs.size() != dqn_.state_dim()) {
      throw py::value_error("observation of shape " + ShapeText(obs) + ": the policy takes (" +
                            std::to_string(dqn_.state_dim()) + ",)");
    }
    const std::span<const float> values(obs.data(), static_cast<std::size_t>(obs.size()));
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        // A greedy action of NaN inputs is an arbitrary one, acted on as if it meant something.
        throw py::value_error("observation element " + std::to_string(i) + " is " +
                              std::to_string(values[i]) + ": the policy takes finite values");
      }
    }
    return values;
  }
  static std::string ShapeText(const FloatArray& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += std::to_string(a.shape(i)) + ",";
    return s + ")";
  }

  fs::path checkpoint_;
  agent::Dqn dqn_;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "gaitlab's C++ core: the tracking env, a trained policy, the run folder's evaluation";
  m.attr("__version__") = GAITLAB_VERSION;

  // Bad input from the user is an exception that names it (docs/design.md §9): a config mistake
  // carries the file, line and key of the first one and every issue.
  static py::exception<app::schema::ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<agent::CheckpointError> checkpoint_error(m, "CheckpointError",
                                                                PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const app::schema::ConfigError& e) {
      py::object error = py::handle(config_error.ptr())(e.what());
      error.attr("file") = e.file;
      error.attr("line") = e.line;
      error.attr("key") = e.key;
      py::list issues;
      for (const app::schema::ConfigIssue& i : e.issues) {
        issues.append(py::make_tuple(i.file, i.line, i.key, i.message));
      }
      error.attr("issues") = issues;
      PyErr_SetObject(config_error.ptr(), error.ptr());
    } catch (const agent::CheckpointError& e) {
      checkpoint_error(e.what());
    } catch (const app::lab::UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const base::FileError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const YAML::Exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const nlohmann::json::exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def("derive_seed", &app::lab::DeriveSeed, py::arg("seed"), py::arg("stream"),
        "A component's seed from the experiment seed (docs/design.md §10: the learner is stream "
        "1, the training env 100 + the checkpoint interval, the evaluation 2)");

  m.def("train", &Train, py::arg("experiment"), py::arg("sets"), py::arg("run_dir"),
        py::arg("on_evaluation"),
        "Trains an experiment into run_dir as gaitlab run does, without the final evaluation; "
        "on_evaluation(report) -> bool hears each greedy evaluation, False stops training");

  py::class_<Env>(m, "Env")
      .def(py::init<const std::string&, const std::vector<std::string>&>(), py::arg("experiment"),
           py::arg("sets"))
      .def("reset", &Env::Reset, py::arg("seed"), py::arg("next_cycle"))
      .def("step", &Env::Step, py::arg("action"))
      .def("evaluate", &Env::Evaluate, py::arg("act"), py::arg("cycles"))
      .def("write_run", &Env::WriteRun, py::arg("out_dir"), py::arg("act"), py::arg("cycles"),
           py::arg("training_json"), py::arg("figures"))
      .def("render", &Env::Render)
      .def("close", &Env::Close)
      .def("config", &Env::Config)
      .def("config_yaml", &Env::ConfigYaml)
      .def("decode_action", &Env::DecodeAction, py::arg("action"))
      .def("steps_in_cpp", &Env::StepsInCpp, py::arg("actions"))
      .def_property_readonly("name", &Env::name)
      .def_property_readonly("description", &Env::description)
      .def_property_readonly("num_actions", &Env::num_actions)
      .def_property_readonly("state_size", &Env::state_size)
      .def_property_readonly("points_per_cycle", &Env::points_per_cycle)
      .def_property_readonly("control_period_s", &Env::control_period_s)
      .def_property_readonly("eval_seed", &Env::eval_seed);

  py::class_<Policy>(m, "Policy")
      .def(py::init<const fs::path&>(), py::arg("path"))
      .def("__call__", &Policy::Act, py::arg("obs"))
      .def("q_values", &Policy::QValues, py::arg("obs"))
      .def("layers", &Policy::Layers)
      .def_property_readonly("state_dim", &Policy::state_dim)
      .def_property_readonly("num_actions", &Policy::num_actions)
      .def_property_readonly("hidden", &Policy::hidden)
      .def_property_readonly("checkpoint", &Policy::checkpoint);
}
