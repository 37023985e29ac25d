// `avatar-eval contact-sheet`: one PNG showing avatars (rows) in a set of
// expressions (columns), each cell a downscaled render from the avatar's camera.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ae {

struct ContactSheetColumn {
  std::string label;
  std::vector<std::pair<std::string, float>> weights;  // coefficient name -> value; rest 0
};

// neutral, jawOpen, mouthSmile, eyeBlink, browInnerUp, mouthPucker, eyeLookUp
// (both sides wherever ARKit has a left and a right shape).
std::vector<ContactSheetColumn> DefaultContactSheetColumns();

struct ContactSheetOptions {
  std::vector<std::string> avatars;  // built-in names or paths; empty = every built-in
  std::vector<ContactSheetColumn> columns = DefaultContactSheetColumns();
  int downscale = 3;  // each cell is the 960x640 render box-filtered by this factor
  int spp = 4;
  int threads = 0;
  std::string out;  // .png

  // Empty when valid, else one line naming the field, value and constraint.
  std::string Validate() const;
};

// Renders every (avatar, column) cell and writes the sheet atomically.
// Returns the sheet's size in pixels. Throws ae::Error.
std::pair<int, int> WriteContactSheet(const ContactSheetOptions& options);

}  // namespace ae
