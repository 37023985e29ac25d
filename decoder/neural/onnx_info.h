// What an ONNX file declares: opset, producer, graph inputs and outputs with
// their shapes, operators and parameter count. Read with the ONNX project's
// own protobuf classes (Debian libonnx-dev), not through OpenCV, which exposes
// neither the opset nor the declared shapes.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ae {

// One graph input or output. A dimension is a fixed size (>= 0), or -1 for
// a symbolic or unknown one, whose name (if any) is in `dim_names`.
struct OnnxTensorInfo {
  std::string name;
  std::string element_type;  // "float32", "int64", ... ("undefined" if not given)
  std::vector<int64_t> dims;
  std::vector<std::string> dim_names;  // "" for fixed dimensions
  bool has_shape = false;              // false: the file gives no shape at all

  // "(N, 256)" style, a symbolic dimension printed by name (or '?').
  std::string ShapeText() const;
};

struct OnnxModelInfo {
  std::string path;
  int64_t file_bytes = 0;
  int64_t ir_version = 0;
  std::string producer;  // producer_name and producer_version
  // Opset per domain; "" is the default (ai.onnx) domain.
  std::map<std::string, int64_t> opsets;
  // Graph inputs that are not initializers (what a caller feeds).
  std::vector<OnnxTensorInfo> inputs;
  std::vector<OnnxTensorInfo> outputs;
  std::map<std::string, int> operators;  // op_type -> node count
  int64_t parameters = 0;                // elements over all initializers
  int64_t nodes = 0;
  // Initializers whose data lives in other files (ONNX external data, as
  // onnx.save(..., save_as_external_data=True) writes models over 2 GB).
  std::vector<std::string> external_data;  // "tensor name (file)"

  int64_t default_opset() const;  // opsets[""] (or "ai.onnx"), 0 if absent
  const OnnxTensorInfo* FindInput(const std::string& name) const;
  const OnnxTensorInfo* FindOutput(const std::string& name) const;
  // "code, view" style list of the names, for messages.
  std::string InputNames() const;
  std::string OutputNames() const;
};

// Parses the file's ModelProto. Throws ae::Error: kIo when it cannot be read,
// kInput when it is not an ONNX model (naming the file).
OnnxModelInfo ReadOnnxInfo(const std::string& path);

}  // namespace ae
