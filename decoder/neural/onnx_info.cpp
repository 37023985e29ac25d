#include "decoder/neural/onnx_info.h"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include <onnx/onnx_pb.h>

#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

std::string ElementType(int32_t type) {
  switch (type) {
    case onnx::TensorProto::FLOAT:
      return "float32";
    case onnx::TensorProto::DOUBLE:
      return "float64";
    case onnx::TensorProto::FLOAT16:
      return "float16";
    case onnx::TensorProto::UNDEFINED:
      return "undefined";
    default: {
      std::string s = onnx::TensorProto_DataType_Name(type);
      for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return s.empty() ? "type " + std::to_string(type) : s;
    }
  }
}

OnnxTensorInfo TensorInfo(const onnx::ValueInfoProto& v) {
  OnnxTensorInfo t;
  t.name = v.name();
  t.element_type = "undefined";
  if (!v.has_type() || !v.type().has_tensor_type()) return t;
  const auto& tt = v.type().tensor_type();
  t.element_type = ElementType(tt.elem_type());
  if (!tt.has_shape()) return t;
  t.has_shape = true;
  for (const auto& d : tt.shape().dim()) {
    if (d.has_dim_value()) {
      t.dims.push_back(d.dim_value());
      t.dim_names.emplace_back();
    } else {
      t.dims.push_back(-1);
      t.dim_names.push_back(d.has_dim_param() ? d.dim_param() : "");
    }
  }
  return t;
}

std::string Names(const std::vector<OnnxTensorInfo>& ts) {
  std::string s;
  for (const auto& t : ts) s += (s.empty() ? "" : ", ") + t.name;
  return s.empty() ? "(none)" : s;
}

}  // namespace

std::string OnnxTensorInfo::ShapeText() const {
  if (!has_shape) return "(shape not given)";
  std::string s = "(";
  for (size_t i = 0; i < dims.size(); ++i) {
    if (i) s += ", ";
    s += dims[i] >= 0 ? std::to_string(dims[i]) : (dim_names[i].empty() ? "?" : dim_names[i]);
  }
  return s + ")";
}

int64_t OnnxModelInfo::default_opset() const {
  for (const char* d : {"", "ai.onnx"}) {
    const auto it = opsets.find(d);
    if (it != opsets.end()) return it->second;
  }
  return 0;
}

const OnnxTensorInfo* OnnxModelInfo::FindInput(const std::string& name) const {
  for (const auto& t : inputs)
    if (t.name == name) return &t;
  return nullptr;
}

const OnnxTensorInfo* OnnxModelInfo::FindOutput(const std::string& name) const {
  for (const auto& t : outputs)
    if (t.name == name) return &t;
  return nullptr;
}

std::string OnnxModelInfo::InputNames() const { return Names(inputs); }
std::string OnnxModelInfo::OutputNames() const { return Names(outputs); }

OnnxModelInfo ReadOnnxInfo(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the ONNX model: " + std::strerror(errno));
  onnx::ModelProto model;
  if (!model.ParseFromIstream(&in) || !model.has_graph())
    throw InputError(path + ": not an ONNX model (the ModelProto does not parse)");
  OnnxModelInfo info;
  info.path = path;
  std::error_code ec;
  info.file_bytes = static_cast<int64_t>(std::filesystem::file_size(path, ec));
  info.ir_version = model.ir_version();
  info.producer = model.producer_name();
  if (!model.producer_version().empty()) info.producer += " " + model.producer_version();
  for (const auto& o : model.opset_import()) info.opsets[o.domain()] = o.version();
  const auto& g = model.graph();
  std::set<std::string> initializers;
  for (const auto& t : g.initializer()) {
    initializers.insert(t.name());
    if (t.data_location() == onnx::TensorProto::EXTERNAL) {
      std::string file = "?";
      for (const auto& e : t.external_data())
        if (e.key() == "location") file = e.value();
      info.external_data.push_back(t.name() + " (" + file + ")");
    }
    int64_t n = 1;
    for (int64_t d : t.dims()) n *= d;
    info.parameters += n;
  }
  for (const auto& v : g.input())
    if (!initializers.count(v.name())) info.inputs.push_back(TensorInfo(v));
  for (const auto& v : g.output()) info.outputs.push_back(TensorInfo(v));
  for (const auto& n : g.node()) ++info.operators[n.op_type()];
  info.nodes = g.node_size();
  if (info.outputs.empty()) throw InputError(path + ": the ONNX graph declares no outputs");
  return info;
}

}  // namespace ae
