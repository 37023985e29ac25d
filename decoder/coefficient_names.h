// Matching the column names of a coefficient file to an avatar's coefficient
// names. Captures and exports spell the same blendshape differently: ARKit
// says `eyeBlinkLeft`, Live Link Face `EyeBlinkLeft`, many third-party rigs
// `eyeBlink_L`. Two names match when their keys (CoefficientNameKey) are equal.
#pragma once

#include <string>
#include <vector>

namespace ae {

// The comparison key of a name: lower case, a trailing `_l` / `_r` (also `.l`,
// `-l`, ` l`) spelled `left` / `right`, and the separators `_ . - ` and space
// removed. So `eyeBlinkLeft`, `EyeBlinkLeft`, `eyeBlink_L` and `eye_blink_l`
// all have the key `eyeblinkleft`.
std::string CoefficientNameKey(const std::string& name);

// Where each avatar coefficient's values come from in a named file.
struct CoefficientMapping {
  // Per avatar coefficient (avatar order): the index of the file's name (the
  // file's named columns, counted from 0, not counting a CSV Timecode), or -1 when the
  // file has no such column (the coefficient is then 0 in every frame).
  std::vector<int> column_of;
  std::vector<std::string> unknown;  // file columns the avatar lacks, in file order
  std::vector<std::string> missing;  // avatar coefficients the file lacks, in avatar order
  // Per avatar coefficient: the file's spelling ("" when missing), for reports.
  std::vector<std::string> file_name;
};

// Maps `file_names` (the file's columns) onto `avatar_names`. An exact
// (case-sensitive) match wins over a key match. Two file columns with the
// same key, or a file column that matches two avatar coefficients by key
// only, throw ae::Error(kInput) naming `context`, both names and their
// indices ("name 17 'EyeBlink_L' duplicates name 0 'EyeBlinkLeft'").
// Unknown and missing names are not errors here (see CoefficientMapping).
CoefficientMapping MapCoefficientNames(const std::vector<std::string>& file_names,
                                       const std::vector<std::string>& avatar_names,
                                       const std::string& context);

// "a, b, c" (at most `max` names, then "... (N more)").
std::string JoinNames(const std::vector<std::string>& names, size_t max = 12);

}  // namespace ae
