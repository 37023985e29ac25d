// Coefficients -> mesh + textures (the paper's decoder, as blendshapes plus a
// texture basis: x = x0 + sum_c w_c * dx_c, tex = tex0 + sum_c w_c * dtex_c).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "decoder/avatar.h"
#include "decoder/frame.h"

namespace ae {

class NeuralNetwork;  // decoder/neural/neural_network.h

// What a decode produces. kPositions serves readers of geometry only (the
// oracle's projection and visibility, the geometry metrics): positions are
// the same bytes as with kAll; normals are left empty and textures are not
// touched, except that a neural avatar's network computes all its outputs.
enum class DecodeOutputs { kAll, kPositions };

// Stateless apart from precomputed indices: one Decoder may serve several
// threads, each decoding into its own Frame. For a neural avatar the
// Decoder holds the imported network, whose calls are serialised: give each
// thread its own Decoder to decode in parallel (copies share the network).
class Decoder {
 public:
  // Keeps a reference: `avatar` must outlive the decoder.
  explicit Decoder(const Avatar& avatar, DecodeOutputs outputs = DecodeOutputs::kAll);

  // Decodes one coefficient vector into `frame`, reusing its allocations. A
  // Frame carries bookkeeping for this avatar: reuse it only with decoders of
  // the same Avatar object (a default-constructed Frame is always fine).
  //   positions = x0 + sum over non-zero w_c of w_c * dx_c (coefficient order),
  //   normals   = normalize(n0 + sum w_c dn_c) on the vertices normal deltas
  //               touch, n0 bit-exactly elsewhere,
  //   textures  = clamp(tex0 + sum w_c dtex_c, 0, 1) over the basis layers'
  //               rectangles; textures no layer touches stay empty in the frame.
  // For an avatar whose coefficients are positions (CoefficientKind::
  // kPositions, a template mesh): positions = template_to_world * (x, y, z)
  // of each vertex (the file's values when it is the identity), normals =
  // AreaWeightedNormals (decoder/vertex_normals.h; the template's normal
  // where a vertex's sum is zero); no textures, no lip contact.
  // Then, for an avatar with lip_contact, the lip contact step
  // (LipContactStep::Apply) on positions and normals, before anything reads
  // them (oracle, renderer, geometry metrics see the same contact).
  // Cost: O(vertices) copy plus O(non-zero targets' sizes), plus restoring the
  // rectangles of the layers applied last time and now (frame.applied_layers).
  // `count` must equal avatar.coefficient_count(); a mismatch or a non-finite
  // weight throws ae::Error(kInput) naming `context`, the frame and column.
  void Decode(const float* weights, size_t count, Frame* frame,
              const std::string& context = "coefficients", long frame_index = -1) const;

  Frame Decode(const std::vector<float>& weights) const;

  // Decodes `n` frames whose coefficients are consecutive rows of `count`
  // values, into frames[0 .. n): the same bytes as n calls of Decode (frame
  // indices first_frame, first_frame + 1, ...). A neural avatar's network
  // runs on batches of up to preferred_batch() rows; other avatars decode
  // frame by frame.
  void DecodeBatch(const float* weights, size_t count, int n, Frame* frames,
                   const std::string& context = "coefficients", long first_frame = -1) const;

  // How many frames a DecodeBatch call should carry to run at full speed:
  // the network's batch for a neural avatar, else 1.
  int preferred_batch() const;

  const Avatar& avatar() const { return avatar_; }

  // One flag per vertex: 1 when a decoded position may differ from the rest
  // position (Avatar::positions); a vertex flagged 0 decodes to its rest
  // position bit for bit at any coefficients. Blendshapes: the morph targets'
  // and the lip contact step's vertices; a neural decoder: its output
  // vertices; an avatar whose coefficients are positions: every vertex.
  std::vector<uint8_t> MovingVertices() const;

 private:
  // The kPositions decode of `coords` (3 V values, already checked finite).
  void DecodePositions(const float* coords, Frame* frame) const;
  // Count and finiteness of one frame's coefficients.
  void CheckCoefficients(const float* weights, size_t count, const std::string& context,
                         long frame_index) const;

  // A stretch of consecutive vertices of one morph target: vertices
  // [vertex, vertex + count) are its entries [entry, entry + count). Targets
  // move regions (the default head: 401k entries in 4.4k runs), so adding a
  // target run by run is a dense a += w * d over floats, which vectorizes.
  struct TargetRun {
    uint32_t vertex = 0, count = 0, entry = 0;
  };

  const Avatar& avatar_;
  DecodeOutputs outputs_;
  std::vector<std::vector<TargetRun>> target_runs_;  // per morph target
  // Basis layer indices per coefficient, ascending.
  std::vector<std::vector<int>> layers_of_coefficient_;
  // Textures some basis layer changes (and that have pixels), ascending.
  std::vector<int> basis_textures_;
  std::optional<LipContactStep> lip_contact_;
  std::shared_ptr<const NeuralNetwork> network_;  // kNeural only
};

}  // namespace ae
