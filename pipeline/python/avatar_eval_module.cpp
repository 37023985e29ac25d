// The `avatar_eval` Python module (pybind11): a Scorer keeps the avatar, its
// renderers and the detector loaded between calls (a ScoreSession,
// pipeline/scoring/score_session.h), so a training loop scores checkpoints without
// a process per sequence. Every call goes through the library functions the
// CLI uses; arrays in and out are NumPy arrays.
//
//   import avatar_eval
//   s = avatar_eval.Scorer(avatar="amara", detector="image")
//   r = s.score(gt, pred, fps=100)   # arrays (T, D) or file paths
//   r["metrics"]["mouth.mse_px2"]["value"]; r["results_json"]
//   s.render(coeffs)      # uint8 (T, 640, 960, 3), sRGB as the PNGs
//   s.landmarks(coeffs)   # float32 (T, L, 2), NaN where no face was found
//
// Errors raise avatar_eval.Error with the CLI's one-line message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "metrics/results_io.h"
#include "pipeline/io/version.h"
#include "pipeline/scoring/score_session.h"
#include "render/image_io.h"
#include "render/renderer.h"

namespace py = pybind11;

namespace ae {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// A path (str) stays a path; anything else is converted to a float32 array.
void SetInput(const py::object& value, const char* label, std::string* path,
              std::shared_ptr<const NpyArray>* data) {
  if (py::isinstance<py::str>(value)) {
    *path = value.cast<std::string>();
    data->reset();
    return;
  }
  const FloatArray a = FloatArray::ensure(value);
  if (!a) throw UsageError(std::string(label) + ": expected a file path or a numeric array");
  auto n = std::make_shared<NpyArray>();
  for (py::ssize_t k = 0; k < a.ndim(); ++k) n->shape.push_back(static_cast<size_t>(a.shape(k)));
  n->data.assign(a.data(), a.data() + a.size());
  *path = label;
  *data = std::move(n);
}

py::dict MetricsDict(const std::vector<MetricValue>& ms) {
  py::dict out;
  for (const MetricValue& m : ms) {
    py::dict d;
    d["value"] = m.value;
    d["unit"] = m.unit;
    d["better"] = m.better;
    d["ci95"] = m.has_ci ? py::object(py::make_tuple(m.ci_low, m.ci_high)) : py::object(py::none());
    out[py::str(m.name)] = d;
  }
  return out;
}

class Scorer {
 public:
  Scorer(const std::string& avatar, const std::string& detector, int spp, int threads,
         const std::string& cache, const std::string& landmark_model, bool refine, bool shadows) {
    base_.avatar = avatar;
    base_.detector = detector;
    base_.render.spp = spp;
    base_.render.threads = threads;
    base_.render.shadows = shadows;
    base_.cache_dir = cache;
    base_.use_cache = !cache.empty();
    base_.landmark_model = landmark_model;
    base_.refine = refine;
    base_.gt = "gt";  // a label until an item names its inputs
    py::gil_scoped_release release;
    session_ = std::make_unique<ScoreSession>(base_);
  }

  py::dict Score(const py::object& gt, const py::object& pred, double fps, double gt_fps,
                 double pred_fps, const std::string& frames, const std::string& name,
                 const std::string& id, const std::string& subject, const std::string& task,
                 int bootstrap, int block, uint64_t seed, const std::string& out) {
    ScoreJobOptions o = base_;
    SetInput(gt, "gt", &o.gt, &o.gt_data);
    SetInput(pred, "pred", &o.pred, &o.pred_data);
    o.fps = fps;
    o.gt_fps = gt_fps;
    o.pred_fps = pred_fps;
    o.frames = frames;
    o.model_name = name.empty() && o.pred_data ? "pred" : name;
    o.sequence_id = id.empty() && o.gt_data ? "gt" : id;
    o.subject = subject;
    o.task = task;
    o.summary.bootstrap.resamples = bootstrap;
    o.summary.bootstrap.block_frames = block;
    o.summary.bootstrap.seed = seed;
    o.out = out;
    ScoreJobResult r;
    {
      py::gil_scoped_release release;
      r = session_->Score(o);
    }
    py::dict d;
    d["metrics"] = MetricsDict(r.pooled);
    d["results_json"] = ResultsJson(r.results, {kToolVersion, ToolCommit()});
    d["frames"] = r.frames;
    d["seconds"] = r.seconds;
    d["warnings"] = r.warnings;
    return d;
  }

  py::array_t<uint8_t> Render(const py::object& coeffs, double fps, const std::string& frames) {
    const ScoreJobOptions o = Item(coeffs, fps, frames);
    const Avatar& avatar = session_->avatar();
    // The frames `score` would take of this input (rate, range, checks).
    const NpyArray seq = session_->Coefficients(o);
    RenderOptions ro = base_.render;
    ro.aovs = false;  // colour only
    const size_t t = seq.rows(), w = ro.width, h = ro.height;
    py::array_t<uint8_t> out({t, h, w, size_t{3}});
    uint8_t* dst = out.mutable_data();
    {
      py::gil_scoped_release release;
      const Decoder decoder(avatar);
      Renderer renderer(avatar, ro);
      Frame frame;
      Image image;
      for (size_t k = 0; k < t; ++k) {
        decoder.Decode(seq.data.data() + k * seq.cols(), seq.cols(), &frame, o.gt,
                       static_cast<long>(k));
        renderer.Render(frame, &image);
        for (size_t i = 0; i < w * h * 3; ++i) dst[k * w * h * 3 + i] = LinearToSrgb8(image.rgb[i]);
      }
    }
    return out;
  }

  py::array_t<float> Landmark(const py::object& coeffs, double fps, const std::string& frames) {
    const ScoreJobOptions o = Item(coeffs, fps, frames);
    Landmarks lm;
    {
      py::gil_scoped_release release;
      lm = session_->Landmark(o);
    }
    py::array_t<float> out(
        {static_cast<size_t>(lm.frames), static_cast<size_t>(lm.points), size_t{2}});
    std::copy(lm.xy.begin(), lm.xy.end(), out.mutable_data());
    return out;
  }

 private:
  // One coefficient input as a session item (its GT).
  ScoreJobOptions Item(const py::object& coeffs, double fps, const std::string& frames) const {
    ScoreJobOptions o = base_;
    SetInput(coeffs, "coeffs", &o.gt, &o.gt_data);
    o.fps = fps;
    o.frames = frames;
    return o;
  }

  ScoreJobOptions base_;
  std::unique_ptr<ScoreSession> session_;
};

}  // namespace
}  // namespace ae

PYBIND11_MODULE(avatar_eval, m) {
  m.doc() = "avatar-eval in process: score, render and landmark avatar frames";
  static py::exception<ae::Error> error(m, "Error");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ae::Error& e) {
      error(e.what());
    }
  });
  m.attr("__version__") = ae::kToolVersion;
  py::class_<ae::Scorer>(m, "Scorer")
      .def(py::init<const std::string&, const std::string&, int, int, const std::string&,
                    const std::string&, bool, bool>(),
           py::arg("avatar") = "", py::arg("detector") = "image", py::arg("spp") = 1,
           py::arg("threads") = 0, py::arg("cache") = "", py::arg("landmark_model") = "",
           py::arg("refine") = false, py::arg("shadows") = false,
           "Loads the avatar (built-in name or path), the detector and the frame workers once. "
           "cache: GT landmark cache folder ('' = none).")
      .def("score", &ae::Scorer::Score, py::arg("gt"), py::arg("pred"), py::arg("fps") = 100.0,
           py::arg("gt_fps") = 0.0, py::arg("pred_fps") = 0.0, py::arg("frames") = "",
           py::arg("name") = "", py::arg("id") = "", py::arg("subject") = "", py::arg("task") = "",
           py::arg("bootstrap") = 1000, py::arg("block") = 100,
           py::arg("seed") = ae::BootstrapOptions().seed, py::arg("out") = "",
           "Scores pred against gt (arrays (T, D) or coefficient files), as `avatar-eval score`; "
           "returns {'metrics': {name: {value, unit, better, ci95}}, 'results_json': str, ...}.")
      .def("render", &ae::Scorer::Render, py::arg("coeffs"), py::arg("fps") = 100.0,
           py::arg("frames") = "", "uint8 (T, H, W, 3) sRGB renders of the frames.")
      .def("landmarks", &ae::Scorer::Landmark, py::arg("coeffs"), py::arg("fps") = 100.0,
           py::arg("frames") = "",
           "float32 (T, L, 2) landmarks in pixels with the scorer's detector (NaN: no face).");
}
