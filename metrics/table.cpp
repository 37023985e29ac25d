#include "metrics/table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>

#include "decoder/error.h"
#include "metrics/frame_record.h"

namespace ae {
namespace {

struct Column {
  std::string name, unit, better;
  bool integer = false;  // a count (better "none"): printed as an integer
  bool any_ci = false;
  std::vector<const MetricValue*> cells;  // per row; nullptr when absent
  std::vector<uint8_t> best;              // per row
};

const MetricValue* Find(const TableRow& row, const std::string& name) {
  for (const MetricValue& m : row.metrics)
    if (m.name == name) return &m;
  return nullptr;
}

bool Present(const MetricValue* m) { return m != nullptr && std::isfinite(m->value); }

bool HasInterval(const MetricValue* m) {
  return Present(m) && m->has_ci && std::isfinite(m->ci_low) && std::isfinite(m->ci_high);
}

// printf("%.*g") with `digits` significant digits (counts: "%lld" of the
// rounded value); -0 prints as 0.
std::string Number(double v, int digits, bool integer) {
  char buf[64];
  if (integer)
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(std::llround(v)));
  else
    std::snprintf(buf, sizeof buf, "%.*g", digits, v == 0 ? 0.0 : v);
  return buf;
}

// The unit a metric name's suffix implies ("mouth.mse_px2" -> "px^2"), for
// columns no row has.
std::string UnitFromName(const std::string& name) {
  for (const auto& [suffix, unit] : {std::pair<const char*, const char*>{"_px2", "px^2"},
                                     {"_px", "px"},
                                     {"_mm2", "mm^2"},
                                     {"_mm", "mm"}}) {
    const size_t n = std::strlen(suffix);
    if (name.size() > n && name.compare(name.size() - n, n, suffix) == 0) return unit;
  }
  return "";
}

std::vector<Column> Columns(const std::vector<TableRow>& rows, const TableOptions& options) {
  std::vector<Column> columns;
  for (const std::string& name : options.columns) {
    Column c;
    c.name = name;
    for (const TableRow& row : rows) {
      const MetricValue* m = Find(row, name);
      c.cells.push_back(m);
      if (m != nullptr && c.unit.empty() && c.better.empty()) {
        c.unit = m->unit;
        c.better = m->better;
      }
      if (HasInterval(m)) c.any_ci = true;
    }
    if (c.unit.empty()) c.unit = UnitFromName(name);
    c.integer = c.better == "none";
    // The best value as printed, so values that print alike are bold alike.
    c.best.assign(rows.size(), 0);
    std::vector<double> shown(rows.size(), std::nan(""));
    int finite = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!Present(c.cells[i])) continue;
      shown[i] = std::strtod(Number(c.cells[i]->value, options.digits, c.integer).c_str(), nullptr);
      ++finite;
    }
    const bool lower = c.better == "lower", higher = c.better == "higher",
               zero = c.better == "zero";
    if (finite >= 2 && (lower || higher || zero)) {
      const auto key = [&](double v) { return zero ? std::fabs(v) : higher ? -v : v; };
      double best = std::numeric_limits<double>::infinity();
      for (double v : shown)
        if (std::isfinite(v)) best = std::min(best, key(v));
      for (size_t i = 0; i < rows.size(); ++i)
        if (std::isfinite(shown[i]) && key(shown[i]) == best) c.best[i] = 1;
    }
    columns.push_back(std::move(c));
  }
  return columns;
}

// "mouth.mse_px2" -> "mouth", "lip_closure.event_f1" -> "lip closure event F1",
// "geometry.lve_max_mm" -> "geometry LVE max": the unit suffix goes, "mse"
// (the paper's landmark error) is implied, known acronyms are capitalised.
std::string HeaderWords(const std::string& name) {
  const size_t dot = name.find('.');
  std::string group = name.substr(0, dot);
  std::string stat = dot == std::string::npos ? "" : name.substr(dot + 1);
  for (const char* suffix : {"_px2", "_px", "_mm2", "_mm"}) {
    const std::string s = suffix;
    if (stat.size() > s.size() && stat.compare(stat.size() - s.size(), s.size(), s) == 0) {
      stat.resize(stat.size() - s.size());
      break;
    }
  }
  if (stat == "mse") stat.clear();
  std::string text;
  const auto append_words = [&text](const std::string& part) {
    size_t start = 0;
    while (start <= part.size()) {
      size_t end = part.find('_', start);
      if (end == std::string::npos) end = part.size();
      std::string word = part.substr(start, end - start);
      for (const char* acronym : {"f1", "mse", "rmse", "lve", "mve", "fdd", "gt"}) {
        if (word == acronym) {
          for (char& ch : word)
            ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
          break;
        }
      }
      if (!word.empty()) {
        if (!text.empty()) text += ' ';
        text += word;
      }
      start = end + 1;
    }
  };
  append_words(group);
  append_words(stat);
  return text;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
    s.replace(pos, from.size(), to);
  return s;
}

bool ShowUnit(const std::string& unit) { return !unit.empty() && unit != "1"; }

// ---- Markdown ----

std::string MdUnit(const std::string& unit) {
  return MdEscape(Replace(Replace(unit, "^2", "\u00b2"), "^3", "\u00b3"));
}

// ---- LaTeX ----

std::string TexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '[':
        out += "{[}";
        break;
      case ']':
        out += "{]}";
        break;
      case '\n':
      case '\r':
        out += ' ';
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string TexUnit(const std::string& unit) {
  std::string out;
  for (size_t i = 0; i < unit.size(); ++i) {
    if (unit[i] == '^' && i + 1 < unit.size()) {
      out += "$^" + std::string(1, unit[i + 1]) + "$";
      ++i;
    } else {
      out += TexEscape(std::string(1, unit[i]));
    }
  }
  return out;
}

// ---- CSV ----

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// A md/latex cell: the value (bold when best) and its interval when shown.
std::string Cell(const Column& c, size_t row, const TableOptions& options, bool latex) {
  const MetricValue* m = c.cells[row];
  if (!Present(m)) return "-";
  std::string value = Number(m->value, options.digits, c.integer);
  if (c.best[row]) value = latex ? "\\textbf{" + value + "}" : "**" + value + "**";
  if (options.intervals && HasInterval(m))
    value += " [" + Number(m->ci_low, options.digits, c.integer) + ", " +
             Number(m->ci_high, options.digits, c.integer) + "]";
  return value;
}

std::string RenderMarkdown(const std::vector<TableRow>& rows, const std::vector<Column>& columns,
                           const TableOptions& options) {
  std::string out;
  if (!options.title.empty()) out += "### " + MdEscape(options.title) + "\n\n";
  out += "| ";
  for (const Column& c : columns) {
    out += " | " + MdEscape(HeaderWords(c.name));
    if (ShowUnit(c.unit)) out += " (" + MdUnit(c.unit) + ")";
  }
  out += " |\n| ---";
  for (size_t i = 0; i < columns.size(); ++i) out += " | ---:";
  out += " |\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    out += "| " + MdEscape(rows[r].label);
    for (const Column& c : columns) out += " | " + Cell(c, r, options, false);
    out += " |\n";
  }
  return out;
}

std::string RenderLatex(const std::vector<TableRow>& rows, const std::vector<Column>& columns,
                        const TableOptions& options) {
  std::string out;
  const bool table = !options.title.empty();
  if (table) out += "\\begin{table}\n\\centering\n\\caption{" + TexEscape(options.title) + "}\n";
  out += "\\begin{tabular}{l" + std::string(columns.size(), 'r') + "}\n\\toprule\n";
  for (const Column& c : columns) {
    out += " & " + TexEscape(HeaderWords(c.name));
    if (ShowUnit(c.unit)) out += " [" + TexUnit(c.unit) + "]";
  }
  out += " \\\\\n\\midrule\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    out += TexEscape(rows[r].label);
    for (const Column& c : columns) out += " & " + Cell(c, r, options, true);
    out += " \\\\\n";
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  if (table) out += "\\end{table}\n";
  return out;
}

std::string RenderCsv(const std::vector<TableRow>& rows, const std::vector<Column>& columns,
                      const TableOptions& options) {
  std::string out = "label";
  for (const Column& c : columns) {
    out += "," + CsvField(c.name);
    if (c.any_ci) out += "," + CsvField(c.name + "_ci_low") + "," + CsvField(c.name + "_ci_high");
  }
  out += "\r\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    out += CsvField(rows[r].label);
    for (const Column& c : columns) {
      const MetricValue* m = c.cells[r];
      out += ",";
      if (Present(m)) out += Number(m->value, options.digits, c.integer);
      if (!c.any_ci) continue;
      const bool ci = HasInterval(m);
      out += ",";
      if (ci) out += Number(m->ci_low, options.digits, c.integer);
      out += ",";
      if (ci) out += Number(m->ci_high, options.digits, c.integer);
    }
    out += "\r\n";
  }
  return out;
}

}  // namespace

std::string TableOptions::Validate() const {
  if (format != "md" && format != "csv" && format != "latex")
    return "format = \"" + format + "\": must be md, csv or latex";
  if (digits < 1 || digits > 17)
    return "digits = " + std::to_string(digits) + ": must be in [1, 17]";
  if (columns.empty()) return "columns = (none): must name at least one metric";
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i].empty())
      return "columns[" + std::to_string(i) + "] = \"\": must be a metric name";
  return "";
}

std::vector<std::string> RegionTableColumns(const std::vector<std::string>& regions) {
  if (regions == PaperRegionsWithAll()) return TableOptions{}.columns;
  std::vector<std::string> columns;
  for (const std::string& r : regions) columns.push_back(r + ".mse_px2");
  columns.push_back("lip_closure.f1");
  return columns;
}

std::string RenderTable(const std::vector<TableRow>& rows, const TableOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw UsageError("table: " + problem);
  const std::vector<Column> columns = Columns(rows, options);
  if (options.format == "md") return RenderMarkdown(rows, columns, options);
  if (options.format == "latex") return RenderLatex(rows, columns, options);
  return RenderCsv(rows, columns, options);
}

std::string MdEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out;
}

}  // namespace ae
