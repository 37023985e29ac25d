// JSON text parsed into nlohmann::json (or ordered_json) with the errors of
// every avatar-eval reader: one line naming the file, never a
// nlohmann::json exception escaping to the caller.
#pragma once

#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "decoder/error.h"

namespace ae {

// Parses `in` (a string or an input stream) for the file `path`. Throws
// ae::Error(kInput):
//   "<path>: not valid JSON (byte N)", or "(byte N; <hint>)" with a hint, for
//   a syntax error;
//   "<path>: not valid JSON: <library message>" for the rest, e.g.
//   out_of_range.406, a number beyond double such as 1e1111.
template <typename Json = nlohmann::json, typename Input>
Json ParseJsonFile(Input&& in, const std::string& path, const std::string& hint = "") {
  try {
    return Json::parse(std::forward<Input>(in));
  } catch (const typename Json::parse_error& e) {
    throw InputError(path + ": not valid JSON (byte " + std::to_string(e.byte) +
                     (hint.empty() ? "" : "; " + hint) + ")");
  } catch (const typename Json::exception& e) {
    throw InputError(path + ": not valid JSON: " + OneLine(e.what()));
  }
}

}  // namespace ae
