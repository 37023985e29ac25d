#include "decoder/avatar.h"

#include "decoder/neural/neural_model.h"

namespace ae {

int Avatar::coefficient_index(const std::string& name) const {
  for (size_t i = 0; i < coefficient_names.size(); ++i) {
    if (coefficient_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<float> Avatar::NeutralCoefficients() const {
  if (coefficient_kind == CoefficientKind::kPositions) return template_coefficients;
  if (coefficient_kind == CoefficientKind::kNeural && neural && !neural->neutral.empty())
    return neural->neutral;
  return std::vector<float>(coefficient_names.size(), 0.0f);
}

}  // namespace ae
