#include "decoder/neural/neural_model.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/npy.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Parser {
 public:
  Parser(const std::string& path, const std::string& text) : path_(path) {
    try {
      j_ = json::parse(text);
    } catch (const json::exception& e) {
      std::string m = e.what();
      std::replace(m.begin(), m.end(), '\n', ' ');
      throw InputError(path + ": JSON parse error: " + m);
    }
  }

  NeuralModel Parse() {
    NeuralModel m;
    m.descriptor_path = path_;
    if (!j_.is_object()) Fail("(root)", j_, "expected an object");
    bool has_schema = false, has_inputs = false, has_outputs = false;
    for (const auto& [key, value] : j_.items()) {
      if (key == "schema") {
        if (value != "avatar-eval/neural-avatar")
          Fail("schema", value, "expected \"avatar-eval/neural-avatar\"");
        has_schema = true;
      } else if (key == "version") {
        if (!value.is_number_integer() || value.get<long>() != 1)
          Fail("version", value, "expected 1");
      } else if (key == "template") {
        m.template_path = Path("template", value);
      } else if (key == "decoder") {
        m.decoder_path = Path("decoder", value);
      } else if (key == "batch") {
        if (!value.is_number_integer() || value.get<long>() < 1 || value.get<long>() > 4096)
          Fail("batch", value, "expected an integer in [1, 4096]");
        m.batch = value.get<int>();
      } else if (key == "lipContact") {
        if (!value.is_boolean()) Fail("lipContact", value, "expected true or false");
        m.lip_contact = value.get<bool>();
      } else if (key == "neutral") {
        if (!value.is_array()) Fail("neutral", value, "expected an array of numbers");
        for (size_t i = 0; i < value.size(); ++i)
          m.neutral.push_back(
              static_cast<float>(Number("neutral[" + std::to_string(i) + "]", value[i])));
      } else if (key == "inputs") {
        ParseInputs(value, &m);
        has_inputs = true;
      } else if (key == "outputs") {
        ParseOutputs(value, &m);
        has_outputs = true;
      } else {
        Fail(key, value,
             "unknown field (known: schema, version, template, decoder, batch, lipContact, "
             "neutral, inputs, outputs)");
      }
    }
    if (!has_schema) Missing("schema");
    if (m.template_path.empty()) Missing("template");
    if (m.decoder_path.empty()) Missing("decoder");
    if (!has_inputs) Missing("inputs");
    if (!has_outputs) Missing("outputs");
    if (!m.neutral.empty() && static_cast<int>(m.neutral.size()) != m.coefficient_count)
      Fail("neutral", j_["neutral"],
           std::to_string(m.neutral.size()) + " values, inputs.coefficients.count is " +
               std::to_string(m.coefficient_count));
    return m;
  }

 private:
  [[noreturn]] void Fail(const std::string& field, const json& value, const std::string& rule) {
    std::string v = value.dump();
    if (v.size() > 80) v = v.substr(0, 77) + "...";
    throw InputError(path_ + ": " + field + " = " + v + ": " + rule);
  }
  [[noreturn]] void Missing(const std::string& field) {
    throw InputError(path_ + ": " + field + ": missing (required)");
  }

  double Number(const std::string& field, const json& v) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(field, v, "expected a number");
    return v.get<double>();
  }

  std::string String(const std::string& field, const json& v) {
    if (!v.is_string() || v.get<std::string>().empty()) Fail(field, v, "expected a string");
    return v.get<std::string>();
  }

  std::string Path(const std::string& field, const json& v) {
    const fs::path p(String(field, v));
    return p.is_absolute() ? p.string() : (fs::path(path_).parent_path() / p).string();
  }

  void ParseInputs(const json& in, NeuralModel* m) {
    if (!in.is_object()) Fail("inputs", in, "expected an object");
    for (const auto& [key, value] : in.items()) {
      const std::string f = "inputs." + key;
      if (!value.is_object()) Fail(f, value, "expected an object");
      if (key == "coefficients") {
        for (const auto& [k, v] : value.items()) {
          const std::string g = f + "." + k;
          if (k == "name") {
            m->coefficients_input = String(g, v);
          } else if (k == "count") {
            if (!v.is_number_integer() || v.get<long>() < 1 || v.get<long>() > 65536)
              Fail(g, v, "expected an integer in [1, 65536]");
            m->coefficient_count = v.get<int>();
          } else if (k == "names") {
            if (!v.is_array()) Fail(g, v, "expected an array of strings");
            for (size_t i = 0; i < v.size(); ++i)
              m->coefficient_names.push_back(String(g + "[" + std::to_string(i) + "]", v[i]));
          } else {
            Fail(g, v, "unknown field (known: name, count, names)");
          }
        }
        if (m->coefficients_input.empty()) Missing(f + ".name");
        if (m->coefficient_count == 0) Missing(f + ".count");
        if (!m->coefficient_names.empty() &&
            static_cast<int>(m->coefficient_names.size()) != m->coefficient_count)
          Fail(f + ".names", value["names"],
               std::to_string(m->coefficient_names.size()) + " names for count " +
                   std::to_string(m->coefficient_count));
      } else if (key == "viewDirection") {
        for (const auto& [k, v] : value.items()) {
          if (k != "name") Fail(f + "." + k, v, "unknown field (known: name)");
          m->view_input = String(f + ".name", v);
        }
        if (m->view_input.empty()) Missing(f + ".name");
      } else {
        Fail(f, value, "unknown input (known: coefficients, viewDirection)");
      }
    }
    if (m->coefficients_input.empty()) Missing("inputs.coefficients");
  }

  void ParseOutputs(const json& out, NeuralModel* m) {
    if (!out.is_object()) Fail("outputs", out, "expected an object");
    for (const auto& [key, value] : out.items()) {
      const std::string f = "outputs." + key;
      if (key == "vertices") {
        ParseVertices(value, m);
      } else if (key == "normals") {
        if (!value.is_object()) Fail(f, value, "expected an object");
        for (const auto& [k, v] : value.items()) {
          if (k != "name") Fail(f + "." + k, v, "unknown field (known: name)");
          m->normals_output = String(f + ".name", v);
        }
        if (m->normals_output.empty()) Missing(f + ".name");
      } else if (key == "textures") {
        if (!value.is_array()) Fail(f, value, "expected an array of objects");
        for (size_t i = 0; i < value.size(); ++i)
          m->textures.push_back(ParseTexture(f + "[" + std::to_string(i) + "]", value[i]));
      } else {
        Fail(f, value, "unknown output (known: vertices, normals, textures)");
      }
    }
    if (m->vertices_output.empty()) Missing("outputs.vertices");
  }

  void ParseVertices(const json& v, NeuralModel* m) {
    const std::string f = "outputs.vertices";
    if (!v.is_object()) Fail(f, v, "expected an object");
    for (const auto& [k, x] : v.items()) {
      const std::string g = f + "." + k;
      if (k == "name") {
        m->vertices_output = String(g, x);
      } else if (k == "kind") {
        const std::string s = x.is_string() ? x.get<std::string>() : "";
        if (s != "positions" && s != "offsets") Fail(g, x, "expected \"positions\" or \"offsets\"");
        m->offsets = s == "offsets";
      } else if (k == "unit") {
        const std::string u = x.is_string() ? x.get<std::string>() : "";
        if (u == "m")
          m->unit = 1.0;
        else if (u == "cm")
          m->unit = 0.01;
        else if (u == "mm")
          m->unit = 0.001;
        else
          Fail(g, x, "expected \"m\", \"cm\" or \"mm\"");
      } else if (k == "matrix") {
        if (!x.is_array() || x.size() != 16) Fail(g, x, "expected 16 numbers (column-major)");
        for (int i = 0; i < 16; ++i)
          m->matrix[i / 4][i % 4] = Number(g + "[" + std::to_string(i) + "]", x[i]);
        m->matrix_is_identity = m->matrix == glm::dmat4(1.0);
        const glm::dmat4& a = m->matrix;
        if (a[0][3] != 0 || a[1][3] != 0 || a[2][3] != 0 || a[3][3] != 1)
          Fail(g, x, "the last row must be (0, 0, 0, 1): an affine transform");
        if (!(std::abs(glm::determinant(glm::dmat3(a))) > 1e-12))
          Fail(g, x, "the linear part is singular");
      } else if (k == "indices") {
        m->indices_path = Path(g, x);
      } else {
        Fail(g, x, "unknown field (known: name, kind, unit, matrix, indices)");
      }
    }
    if (m->vertices_output.empty()) Missing(f + ".name");
    if (!v.contains("kind")) Missing(f + ".kind");
  }

  NeuralTextureOutput ParseTexture(const std::string& f, const json& v) {
    NeuralTextureOutput t;
    if (!v.is_object()) Fail(f, v, "expected an object");
    bool has_texture = false;
    for (const auto& [k, x] : v.items()) {
      const std::string g = f + "." + k;
      if (k == "name") {
        t.name = String(g, x);
      } else if (k == "texture") {
        if (x.is_number_integer() && x.get<long>() >= 0)
          t.texture = x.get<int>();
        else
          t.texture_name = String(g, x);
        has_texture = true;
      } else if (k == "layout") {
        const std::string s = x.is_string() ? x.get<std::string>() : "";
        if (s != "NCHW" && s != "NHWC") Fail(g, x, "expected \"NCHW\" or \"NHWC\"");
        t.nchw = s == "NCHW";
      } else if (k == "range") {
        if (!x.is_array() || x.size() != 2) Fail(g, x, "expected [low, high]");
        t.range_lo = static_cast<float>(Number(g + "[0]", x[0]));
        t.range_hi = static_cast<float>(Number(g + "[1]", x[1]));
        if (!(t.range_hi > t.range_lo)) Fail(g, x, "high must be > low");
      } else if (k == "kind") {
        const std::string s = x.is_string() ? x.get<std::string>() : "";
        if (s != "values" && s != "delta") Fail(g, x, "expected \"values\" or \"delta\"");
        t.delta = s == "delta";
      } else if (k == "colorSpace") {
        const std::string s = x.is_string() ? x.get<std::string>() : "";
        if (s != "linear" && s != "srgb") Fail(g, x, "expected \"linear\" or \"srgb\"");
        t.srgb = s == "srgb";
      } else if (k == "rect") {
        if (!x.is_array() || x.size() != 4) Fail(g, x, "expected [x0, y0, width, height]");
        int r[4];
        for (int i = 0; i < 4; ++i) {
          if (!x[i].is_number_integer() || x[i].get<long>() < 0 || x[i].get<long>() > 65536)
            Fail(g + "[" + std::to_string(i) + "]", x[i], "expected an integer in [0, 65536]");
          r[i] = x[i].get<int>();
        }
        if (r[2] < 1 || r[3] < 1) Fail(g, x, "width and height must be >= 1");
        t.has_rect = true;
        t.x0 = r[0];
        t.y0 = r[1];
        t.width = r[2];
        t.height = r[3];
      } else {
        Fail(g, x, "unknown field (known: name, texture, layout, range, colorSpace, kind, rect)");
      }
    }
    if (t.name.empty()) Missing(f + ".name");
    if (t.delta && (v.contains("range") || v.contains("colorSpace")))
      Fail(f + ".kind", v["kind"], "a delta texture is linear RGB: drop range and colorSpace");
    if (!has_texture) Missing(f + ".texture");
    return t;
  }

  std::string path_;
  json j_;
};

// The descriptor's tensors against what the ONNX file declares.
void CheckAgainstOnnx(const NeuralModel& m) {
  const OnnxModelInfo& o = m.onnx;
  const std::string& d = m.descriptor_path;
  const std::string file = fs::path(m.decoder_path).filename().string();
  // The graph input or output `name` that `field` names, float32.
  auto find = [&](const std::string& field, const std::string& name, bool is_input) {
    const char* kind = is_input ? "input" : "output";
    const OnnxTensorInfo* t = is_input ? o.FindInput(name) : o.FindOutput(name);
    if (!t)
      throw InputError(d + ": " + field + " = \"" + name + "\": the decoder " + file + " has no " +
                       kind + " \"" + name + "\" (" + kind +
                       "s: " + (is_input ? o.InputNames() : o.OutputNames()) + ")");
    if (t->element_type != "float32" && t->element_type != "undefined")
      throw InputError(d + ": " + field + " = \"" + name + "\": the decoder's " + kind + " is " +
                       t->element_type + ", expected float32");
    return t;
  };
  auto input = [&](const std::string& field, const std::string& name) {
    return find(field, name, true);
  };
  auto output = [&](const std::string& field, const std::string& name) {
    find(field, name, false);
  };
  const OnnxTensorInfo* c = input("inputs.coefficients.name", m.coefficients_input);
  if (c->has_shape) {
    if (c->dims.size() != 2)
      throw InputError(d + ": inputs.coefficients: the decoder's input \"" + c->name +
                       "\" has shape " + c->ShapeText() + ", expected (N, " +
                       std::to_string(m.coefficient_count) + ")");
    if (c->dims[1] >= 0 && c->dims[1] != m.coefficient_count)
      throw InputError(d + ": inputs.coefficients.count = " + std::to_string(m.coefficient_count) +
                       ": the decoder's input \"" + c->name + "\" has shape " + c->ShapeText());
  }
  if (!m.view_input.empty()) {
    const OnnxTensorInfo* v = input("inputs.viewDirection.name", m.view_input);
    if (v->has_shape && (v->dims.size() != 2 || (v->dims[1] >= 0 && v->dims[1] != 3)))
      throw InputError(d + ": inputs.viewDirection: the decoder's input \"" + v->name +
                       "\" has shape " + v->ShapeText() + ", expected (N, 3)");
  }
  for (const auto& t : o.inputs)
    if (t.name != m.coefficients_input && t.name != m.view_input)
      throw InputError(d + ": inputs: the decoder " + file + " also needs input \"" + t.name +
                       "\" " + t.ShapeText() +
                       ", which the descriptor does not feed (known inputs: coefficients, "
                       "viewDirection)");
  output("outputs.vertices.name", m.vertices_output);
  if (!m.normals_output.empty()) output("outputs.normals.name", m.normals_output);
  for (size_t i = 0; i < m.textures.size(); ++i)
    output("outputs.textures[" + std::to_string(i) + "].name", m.textures[i].name);
}

}  // namespace

bool IsNeuralAvatarPath(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".json";
}

NeuralModel ReadNeuralModel(const std::string& descriptor_path) {
  CheckInputFile(descriptor_path);
  std::ifstream in(descriptor_path, std::ios::binary);
  if (!in)
    throw IoError(descriptor_path +
                  ": cannot open the neural avatar descriptor: " + std::strerror(errno));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  NeuralModel m = Parser(descriptor_path, text).Parse();
  std::error_code ec;
  if (!fs::is_regular_file(m.template_path, ec))
    throw IoError(descriptor_path + ": template = " + m.template_path + ": no such file");
  if (!fs::is_regular_file(m.decoder_path, ec))
    throw IoError(descriptor_path + ": decoder = " + m.decoder_path + ": no such file");
  if (!m.indices_path.empty()) {
    if (!fs::is_regular_file(m.indices_path, ec))
      throw IoError(descriptor_path + ": outputs.vertices.indices = " + m.indices_path +
                    ": no such file");
    std::vector<size_t> shape;
    m.vertex_indices = ReadNpyI64(m.indices_path, &shape);
    if (m.vertex_indices.empty())
      throw InputError(m.indices_path + ": outputs.vertices.indices: no indices");
  }
  m.onnx = ReadOnnxInfo(m.decoder_path);
  if (!m.onnx.external_data.empty())
    throw InputError(m.decoder_path + ": initializer " + m.onnx.external_data[0] + " and " +
                     std::to_string(m.onnx.external_data.size() - 1) +
                     " more keep their weights in external files, which OpenCV 4.6 dnn does "
                     "not read: save the model as one file (onnx.save(model, path, "
                     "save_as_external_data=False))");
  CheckAgainstOnnx(m);
  return m;
}

}  // namespace ae
