#include "decoder/coefficient_names.h"

#include <cctype>
#include <map>

#include "decoder/error.h"

namespace ae {

std::string CoefficientNameKey(const std::string& name) {
  std::string lower;
  for (char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const size_t n = lower.size();
  if (n >= 3 &&
      (lower[n - 2] == '_' || lower[n - 2] == '.' || lower[n - 2] == '-' || lower[n - 2] == ' ')) {
    if (lower[n - 1] == 'l')
      lower = lower.substr(0, n - 2) + "left";
    else if (lower[n - 1] == 'r')
      lower = lower.substr(0, n - 2) + "right";
  }
  std::string key;
  for (char c : lower)
    if (c != '_' && c != '.' && c != '-' && c != ' ') key += c;
  return key;
}

CoefficientMapping MapCoefficientNames(const std::vector<std::string>& file_names,
                                       const std::vector<std::string>& avatar_names,
                                       const std::string& context) {
  std::map<std::string, int> exact;
  std::map<std::string, std::vector<int>> by_key;
  for (size_t c = 0; c < avatar_names.size(); ++c) {
    exact[avatar_names[c]] = static_cast<int>(c);
    by_key[CoefficientNameKey(avatar_names[c])].push_back(static_cast<int>(c));
  }
  std::map<std::string, int> file_key_column;
  CoefficientMapping m;
  m.column_of.assign(avatar_names.size(), -1);
  m.file_name.assign(avatar_names.size(), "");
  for (size_t j = 0; j < file_names.size(); ++j) {
    const std::string& name = file_names[j];
    const std::string key = CoefficientNameKey(name);
    const auto [it, fresh] = file_key_column.emplace(key, static_cast<int>(j));
    if (!fresh)
      throw InputError(context + ": name " + std::to_string(j) + " '" + name +
                       "' duplicates name " + std::to_string(it->second) + " '" +
                       file_names[it->second] +
                       "' (names match case-insensitively, Left/Right = _L/_R)");
    int target = -1;
    if (auto e = exact.find(name); e != exact.end()) {
      target = e->second;
    } else if (auto k = by_key.find(key); k != by_key.end()) {
      if (k->second.size() > 1)
        throw InputError(context + ": name " + std::to_string(j) + " '" + name +
                         "': matches avatar coefficients '" + avatar_names[k->second[0]] +
                         "' and '" + avatar_names[k->second[1]] + "'; rename one of them");
      target = k->second[0];
    }
    if (target < 0) {
      m.unknown.push_back(name);
      continue;
    }
    if (m.column_of[target] >= 0)
      throw InputError(context + ": name " + std::to_string(j) + " '" + name +
                       "': avatar coefficient '" + avatar_names[target] +
                       "' already comes from name " + std::to_string(m.column_of[target]) + " '" +
                       file_names[m.column_of[target]] + "'");
    m.column_of[target] = static_cast<int>(j);
    m.file_name[target] = name;
  }
  for (size_t c = 0; c < avatar_names.size(); ++c)
    if (m.column_of[c] < 0) m.missing.push_back(avatar_names[c]);
  return m;
}

std::string JoinNames(const std::vector<std::string>& names, size_t max) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < max; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > max) s += ", ... (" + std::to_string(names.size() - max) + " more)";
  return s;
}

}  // namespace ae
