#include "decoder/neural/neural_network.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <regex>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>

#include "decoder/error.h"
#include "decoder/neural/neural_model.h"
#include "decoder/srgb.h"
#include "decoder/vertex_normals.h"

namespace ae {
namespace {

std::string ShapeOf(const cv::Mat& m) {
  std::string s = "(";
  for (int i = 0; i < m.dims; ++i) s += (i ? ", " : "") + std::to_string(m.size[i]);
  return s + ")";
}

}  // namespace

struct NeuralNetwork::Impl {
  const Avatar& avatar;
  const NeuralModel& model;
  mutable std::mutex mutex;
  mutable cv::dnn::Net net;
  std::vector<cv::String> output_names;  // vertices, [normals], textures...
  int batch = 1;
  bool fixed_batch = false;  // the file fixes the batch dimension to `batch`
  int vertex_count = 0;
  int out_vertices = 0;     // vertices the outputs cover (indices, or all)
  std::vector<float> view;  // 3 floats, or empty
  glm::dmat3 linear{1.0}, normal_matrix{1.0};
  glm::dvec3 translation{0.0};
  mutable std::vector<float> code_rows, view_rows;

  Impl(const Avatar& a, const NeuralModel& m) : avatar(a), model(m) {}

  // Runs n rows; outs in output_names order.
  void Forward(const float* codes, int n, std::vector<cv::Mat>* outs) const {
    const int d = model.coefficient_count;
    code_rows.assign(codes, codes + static_cast<size_t>(n) * d);
    cv::Mat in(std::vector<int>{n, d}, CV_32F, code_rows.data());
    net.setInput(in, model.coefficients_input);
    cv::Mat vin;
    if (!view.empty()) {
      view_rows.resize(static_cast<size_t>(n) * 3);
      for (int i = 0; i < n; ++i) std::copy(view.begin(), view.end(), view_rows.begin() + 3 * i);
      vin = cv::Mat(std::vector<int>{n, 3}, CV_32F, view_rows.data());
      net.setInput(vin, model.view_input);
    }
    net.forward(*outs, output_names);
  }

  // Checks one output's shape for n rows: `per_row` values, and for textures
  // the layout's dimensions.
  void CheckShape(const std::string& what, const std::string& name, const cv::Mat& out, int n,
                  const std::vector<int>& expected) const {
    bool ok = out.type() == CV_32F && out.dims >= 2 && out.size[0] == n;
    if (ok) {
      if (expected.size() == 1) {
        ok = out.total() == static_cast<size_t>(n) * expected[0];
      } else {
        ok = out.dims == static_cast<int>(expected.size()) + 1;
        for (size_t i = 0; ok && i < expected.size(); ++i) ok = out.size[i + 1] == expected[i];
      }
    }
    if (ok) return;
    std::string want = "(" + std::to_string(n);
    for (int e : expected) want += ", " + std::to_string(e);
    want += ")";
    throw InputError(model.decoder_path + ": output \"" + name + "\" (" + what + ") has shape " +
                     ShapeOf(out) + (out.type() == CV_32F ? "" : " and is not float32") +
                     ", expected " + want);
  }

  std::vector<int> TextureShape(const NeuralTextureOutput& t) const {
    return t.nchw ? std::vector<int>{3, t.height, t.width} : std::vector<int>{t.height, t.width, 3};
  }

  void CheckOutputs(const std::vector<cv::Mat>& outs, int n) const {
    size_t k = 0;
    const std::vector<int> xyz{3 * out_vertices};
    const std::string which = model.vertex_indices.empty() ? "" : " listed";
    CheckShape("vertices, 3 x " + std::to_string(out_vertices) + which + " per frame",
               model.vertices_output, outs[k++], n, xyz);
    if (!model.normals_output.empty())
      CheckShape("normals, 3 x " + std::to_string(out_vertices) + which + " per frame",
                 model.normals_output, outs[k++], n, xyz);
    for (const auto& t : model.textures) {
      if (t.width == 0) {  // the template's images were not loaded
        ++k;
        continue;
      }
      CheckShape(std::string("texture, ") + (t.nchw ? "NCHW" : "NHWC"), t.name, outs[k++], n,
                 TextureShape(t));
    }
  }
};

NeuralNetwork::NeuralNetwork(const Avatar& avatar) {
  if (!avatar.neural) throw InternalError(avatar.source + ": NeuralNetwork needs a neural avatar");
  const NeuralModel& m = *avatar.neural;
  impl_.reset(new Impl(avatar, m));
  Impl& s = *impl_;
  s.vertex_count = avatar.vertex_count();
  s.out_vertices =
      m.vertex_indices.empty() ? s.vertex_count : static_cast<int>(m.vertex_indices.size());
  // OpenCV logs an import failure to stderr before it throws; the error
  // below says it once, in our words.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    s.net = cv::dnn::readNetFromONNX(m.decoder_path);
    cv::utils::logging::setLogLevel(level);
  } catch (const cv::Exception& e) {
    cv::utils::logging::setLogLevel(level);
    // OpenCV 4.6 names an operator it has no layer for as
    //   Can't create layer "<node output>" of type "<op_type>"
    // or, from the ONNX importer, "... (<op_type>) ...". Name it first.
    const std::string msg = OneLine(e.msg);
    std::smatch match;
    const std::regex create("Can't create layer \"([^\"]*)\" of type \"([^\"]*)\"");
    if (std::regex_search(msg, match, create))
      throw InputError(m.decoder_path + ": OpenCV " CV_VERSION " dnn cannot import operator " +
                       match[2].str() + " (node \"" + match[1].str() + "\"): " + msg);
    throw InputError(m.decoder_path +
                     ": OpenCV " CV_VERSION " dnn cannot import the network: " + msg);
  }
  if (s.net.empty()) throw InputError(m.decoder_path + ": OpenCV dnn read an empty network");
  s.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  s.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);

  s.output_names.push_back(m.vertices_output);
  if (!m.normals_output.empty()) s.output_names.push_back(m.normals_output);
  for (const auto& t : m.textures) s.output_names.push_back(t.name);

  // A batch dimension the file fixes decides the batch.
  s.batch = m.batch;
  const OnnxTensorInfo* in = m.onnx.FindInput(m.coefficients_input);
  if (in && in->has_shape && !in->dims.empty() && in->dims[0] > 0) {
    s.batch = static_cast<int>(in->dims[0]);
    s.fixed_batch = true;
  }

  const glm::dmat3 lin(m.matrix);
  s.linear = lin * m.unit;
  s.normal_matrix = glm::transpose(glm::inverse(lin));
  s.translation = glm::dvec3(m.matrix[3]);
  if (!m.view_input.empty()) {
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const glm::vec3& p : avatar.positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
    const glm::dvec3 centre = 0.5 * (lo + hi);
    const glm::dvec3 eye = avatar.camera ? glm::dvec3(avatar.camera->camera_to_world[3])
                                         : centre + glm::dvec3(0, 0, 1);
    glm::dvec3 dir = glm::inverse(lin) * (eye - centre);
    dir = glm::length(dir) > 0 ? glm::normalize(dir) : glm::dvec3(0, 0, 1);
    s.view = {static_cast<float>(dir.x), static_cast<float>(dir.y), static_cast<float>(dir.z)};
  }

  // One probe run on the neutral code: two rows when the batch is free, so a
  // model that only runs one row at a time is refused at load, not mid-run.
  const int probe = s.fixed_batch ? s.batch : std::min(2, s.batch);
  std::vector<float> codes;
  const std::vector<float> neutral = avatar.NeutralCoefficients();
  for (int i = 0; i < probe; ++i) codes.insert(codes.end(), neutral.begin(), neutral.end());
  std::vector<cv::Mat> outs;
  const std::string inputs =
      ") coefficient input" + std::string(m.view_input.empty() ? "" : " and a view direction");
  try {
    s.Forward(codes.data(), probe, &outs);
  } catch (const cv::Exception& e) {
    bool one_row = false;
    if (probe > 1) {
      try {
        s.Forward(codes.data(), 1, &outs);
        one_row = true;
      } catch (const cv::Exception&) {
      }
    }
    if (one_row)
      throw InputError(m.decoder_path + ": the network runs on one frame but not on " +
                       std::to_string(probe) +
                       " (OpenCV 4.6 does not broadcast a constant "
                       "with a leading axis of 1 over the batch: export biases without the "
                       "batch axis, or set \"batch\": 1 in " +
                       m.descriptor_path + "): " + OneLine(e.msg));
    throw InputError(m.decoder_path + ": the network does not run on a (" + std::to_string(probe) +
                     ", " + std::to_string(m.coefficient_count) + inputs + ": " + OneLine(e.msg));
  }
  if (outs.size() != s.output_names.size())
    throw InputError(m.decoder_path + ": OpenCV dnn returned " + std::to_string(outs.size()) +
                     " outputs for " + std::to_string(s.output_names.size()) + " names");
  s.CheckOutputs(outs, probe);
}

NeuralNetwork::~NeuralNetwork() = default;

int NeuralNetwork::batch() const { return impl_->batch; }

void NeuralNetwork::Decode(const float* codes, int n, Frame* frames, const std::string& context,
                           long first_frame) const {
  const Impl& s = *impl_;
  const NeuralModel& m = s.model;
  const Avatar& a = s.avatar;
  const int d = m.coefficient_count;
  const size_t V = static_cast<size_t>(s.vertex_count);
  std::vector<cv::Mat> outs;
  std::vector<float> padded;
  std::lock_guard<std::mutex> lock(s.mutex);
  for (int b0 = 0; b0 < n; b0 += s.batch) {
    const int rows = std::min(s.batch, n - b0);
    // A batch the file fixes is filled up with copies of the last row.
    const int run = s.fixed_batch ? s.batch : rows;
    const float* in = codes + static_cast<size_t>(b0) * d;
    if (run != rows) {
      padded.assign(in, in + static_cast<size_t>(rows) * d);
      for (int r = rows; r < run; ++r)
        padded.insert(padded.end(), in + static_cast<size_t>(rows - 1) * d,
                      in + static_cast<size_t>(rows) * d);
      in = padded.data();
    }
    try {
      s.Forward(in, run, &outs);
    } catch (const cv::Exception& e) {
      throw InputError(FramePrefix(context, first_frame + b0) + ": " + m.decoder_path +
                       ": the network failed: " + OneLine(e.msg));
    }
    s.CheckOutputs(outs, run);
    for (int r = 0; r < rows; ++r) {
      Frame& f = frames[b0 + r];
      const long frame = first_frame < 0 ? -1 : first_frame + b0 + r;
      auto finite = [&](const cv::Mat& out, const std::string& name, size_t per_row) {
        const float* p = out.ptr<float>() + static_cast<size_t>(r) * per_row;
        for (size_t i = 0; i < per_row; ++i)
          if (!std::isfinite(p[i]))
            throw InputError(FramePrefix(context, frame) + ": " + m.decoder_path + ": output \"" +
                             name + "\" element " + std::to_string(i) + " is " +
                             std::to_string(p[i]) + " (not finite)");
        return p;
      };
      size_t k = 0;
      const size_t K = static_cast<size_t>(s.out_vertices);
      const float* x = finite(outs[k++], m.vertices_output, 3 * K);
      const bool all = m.vertex_indices.empty();
      auto vertex = [&](size_t j) { return all ? j : static_cast<size_t>(m.vertex_indices[j]); };
      if (!all) f.positions.assign(a.positions.begin(), a.positions.end());
      f.positions.resize(V);
      if (all && !m.offsets && m.matrix_is_identity && m.unit == 1.0) {
        std::memcpy(f.positions.data(), x, 3 * V * sizeof(float));
      } else {
        for (size_t j = 0; j < K; ++j) {
          const size_t v = vertex(j);
          const glm::dvec3 p(x[3 * j], x[3 * j + 1], x[3 * j + 2]);
          f.positions[v] = m.offsets ? glm::vec3(glm::dvec3(a.positions[v]) + s.linear * p)
                                     : glm::vec3(s.linear * p + s.translation);
        }
      }
      if (!m.normals_output.empty()) {
        const float* nn = finite(outs[k++], m.normals_output, 3 * K);
        if (!all) f.normals.assign(a.normals.begin(), a.normals.end());
        f.normals.resize(V);
        for (size_t j = 0; j < K; ++j) {
          const size_t v = vertex(j);
          glm::dvec3 q(nn[3 * j], nn[3 * j + 1], nn[3 * j + 2]);
          if (!m.matrix_is_identity) q = s.normal_matrix * q;
          const double len = glm::length(q);
          f.normals[v] = len > 0 ? glm::vec3(q / len) : a.normals[v];
        }
      } else {
        AreaWeightedNormals(f.positions, a.indices, a.normals, &f.normals);
      }
      f.textures.resize(a.textures.size());
      for (const NeuralTextureOutput& t : m.textures) {
        if (t.width == 0) {
          ++k;
          continue;
        }
        const size_t hw = static_cast<size_t>(t.width) * t.height;
        const float* p = finite(outs[k++], t.name, 3 * hw);
        Texture& dst = f.textures[t.texture];
        if (dst.width == 0) dst = a.textures[t.texture];
        const Texture& base = a.textures[t.texture];
        const size_t ch = static_cast<size_t>(dst.channels);
        const float scale = 1.0f / (t.range_hi - t.range_lo);
        for (int y = 0; y < t.height; ++y) {
          float* row = dst.data.data() + (static_cast<size_t>(y + t.y0) * dst.width + t.x0) * ch;
          for (int xx = 0; xx < t.width; ++xx) {
            for (int c = 0; c < 3; ++c) {
              const size_t src = t.nchw ? (static_cast<size_t>(c) * t.height + y) * t.width + xx
                                        : (static_cast<size_t>(y) * t.width + xx) * 3 + c;
              const size_t at = xx * ch + c;
              if (t.delta) {
                const size_t b = (static_cast<size_t>(y + t.y0) * base.width + t.x0) * ch + at;
                row[at] = std::min(1.0f, std::max(0.0f, base.data[b] + p[src]));
                continue;
              }
              float val = std::min(1.0f, std::max(0.0f, (p[src] - t.range_lo) * scale));
              if (t.srgb) val = SrgbToLinear(val);
              row[at] = val;
            }
          }
        }
      }
    }
  }
}

}  // namespace ae
