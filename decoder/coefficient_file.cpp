#include "decoder/coefficient_file.h"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/json_parse.h"
#include "decoder/npy.h"

namespace ae {
namespace {

using nlohmann::json;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string ReadAll(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// "frame 3, column 7 ('jawOpen')" for messages.
std::string Where(size_t frame, size_t column, const std::vector<std::string>& names) {
  std::string s = "frame " + std::to_string(frame) + ", column " + std::to_string(column);
  if (column < names.size()) s += " (" + names[column] + ")";
  return s;
}

// `names`: the file's, else CoefficientFileOptions::positional_names.
void CheckFinite(const NamedSequence& s, const std::string& context,
                 const std::vector<std::string>& positional) {
  const std::vector<std::string>& names = s.names.empty() ? positional : s.names;
  // A positional file of the wrong width: its caller reports the shape first.
  if (s.names.empty() && !positional.empty() && positional.size() != s.columns) return;
  for (size_t t = 0; t < s.frames; ++t)
    for (size_t c = 0; c < s.columns; ++c) {
      const float v = s.data[t * s.columns + c];
      if (!std::isfinite(v))
        throw InputError(context + ": " + Where(t, c, names) + ": value " + FormatNumber(v) +
                         " is not finite");
    }
}

// ---- .npy -----------------------------------------------------------------

// (T, V, 3) positions as (T, V * 3) when the options allow it; any other
// rank-3 shape is an error naming `context` and the shape.
NpyArray FlattenVertexTriples(NpyArray a, const std::string& context) {
  if (a.shape.size() != 3) return a;
  if (a.shape[2] != 3)
    throw InputError(context + ": shape (" + std::to_string(a.shape[0]) + ", " +
                     std::to_string(a.shape[1]) + ", " + std::to_string(a.shape[2]) +
                     "): expected (T, V, 3) vertex positions or (T, V*3)");
  a.shape = {a.shape[0], a.shape[1] * 3};
  return a;
}

NamedSequence ReadNpySequence(const std::string& path, const CoefficientFileOptions& o) {
  std::vector<size_t> shape;
  NpyArray a;
  if (o.vertex_positions) {
    a = ReadNpy(path);
    shape = a.shape;
    if (a.shape.size() == 3) a = FlattenVertexTriples(std::move(a), path);
    if (a.shape.size() != 2) a = ReadCoefficientSequence(path);  // its rank message
  } else {
    a = ReadCoefficientSequence(path);
    shape = a.shape;
  }
  NamedSequence s;
  s.file_shape = shape;
  s.frames = a.rows();
  s.columns = a.cols();
  s.data = a.data;
  CheckFinite(s, path, o.positional_names);
  return s;
}

// ---- .npz -----------------------------------------------------------------

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};

NamedSequence ReadNpzSequence(const std::string& path, const CoefficientFileOptions& o) {
  int err = 0;
  std::unique_ptr<zip_t, ZipCloser> z(zip_open(path.c_str(), ZIP_RDONLY, &err));
  if (!z) {
    zip_error_t e;
    zip_error_init_with_code(&e, err);
    const std::string why = zip_error_strerror(&e);
    zip_error_fini(&e);
    if (err == ZIP_ER_NOENT || err == ZIP_ER_OPEN || err == ZIP_ER_READ)
      throw IoError(path + ": cannot open: " + why);
    throw InputError(path + ": not an .npz (zip) archive: " + why);
  }
  struct Member {
    std::string name;  // without ".npy"
    std::string bytes;
    NpyHeader header;
  };
  std::vector<Member> members;
  const zip_int64_t n = zip_get_num_entries(z.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    if (zip_stat_index(z.get(), i, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE) ||
        !(st.valid & ZIP_STAT_NAME))
      throw InputError(path + ": member " + std::to_string(i) + ": unreadable zip entry");
    Member m;
    m.name = st.name;
    const std::string context = path + ":" + m.name;
    // The size is what the archive claims: check it before allocating.
    CheckInputBytes(context, "uncompressed size", st.size);
    zip_file_t* f = zip_fopen_index(z.get(), i, 0);
    if (!f) throw InputError(context + ": cannot open the member: " + zip_strerror(z.get()));
    // Read in chunks rather than into a buffer of the claimed size, so a
    // claim the data does not back costs only the bytes that are there.
    zip_int64_t got = 0;
    while (static_cast<zip_uint64_t>(got) < st.size) {
      const zip_uint64_t chunk = std::min<zip_uint64_t>(st.size - got, zip_uint64_t{1} << 20);
      m.bytes.resize(static_cast<size_t>(got + chunk));
      const zip_int64_t n = zip_fread(f, &m.bytes[static_cast<size_t>(got)], chunk);
      if (n <= 0) {
        if (n < 0) got = n;
        break;
      }
      got += n;
    }
    zip_fclose(f);
    if (got < 0 || static_cast<zip_uint64_t>(got) != st.size)
      throw InputError(context + ": read " + std::to_string(got) + " of " +
                       std::to_string(st.size) + " bytes (corrupt archive)");
    if (m.name.size() > 4 && m.name.substr(m.name.size() - 4) == ".npy")
      m.name.resize(m.name.size() - 4);
    m.header = ReadNpyHeaderBytes(context, m.bytes);
    members.push_back(std::move(m));
  }
  auto is_float = [](const NpyHeader& h) {
    return h.descr.size() == 3 && h.descr[1] == 'f' && (h.descr[2] == '4' || h.descr[2] == '8');
  };
  auto is_string = [](const NpyHeader& h) {
    return h.descr.size() >= 3 && (h.descr[1] == 'U' || h.descr[1] == 'S');
  };
  // A member by its key, else the only member that fits.
  auto pick = [&](const char* key, auto fits) -> const Member* {
    for (const Member& m : members)
      if (m.name == key) return &m;
    const Member* only = nullptr;
    for (const Member& m : members) {
      if (!fits(m.header)) continue;
      if (only)
        throw InputError(path + ": no member '" + key + "' and both '" + only->name + "' and '" +
                         m.name + "' could be it; name it '" + key + "'");
      only = &m;
    }
    return only;
  };
  const Member* w = pick("weights", [&](const NpyHeader& h) {
    return is_float(h) && (h.shape.size() == 2 || (o.vertex_positions && h.shape.size() == 3));
  });
  if (!w)
    throw InputError(path + ": no (T, D) float array: expected a member 'weights' (members: " +
                     std::to_string(members.size()) + ")");
  const Member* names = pick("names", is_string);
  const std::string wctx = path + ":" + w->name + ".npy";
  NpyArray a = ReadNpyBytes(wctx, w->bytes);
  const std::vector<size_t> shape = a.shape;
  if (o.vertex_positions) a = FlattenVertexTriples(std::move(a), wctx);
  if (a.shape.size() != 2)
    throw InputError(wctx + ": rank " + std::to_string(a.shape.size()) + ", expected 2 (T, D)");
  NamedSequence s;
  s.file_shape = shape;
  s.frames = a.rows();
  s.columns = a.cols();
  s.data = a.data;
  if (names) {
    const std::string nctx = path + ":" + names->name + ".npy";
    s.names = ReadNpyStringsBytes(nctx, names->bytes);
    if (s.names.size() != s.columns)
      throw InputError(nctx + ": " + std::to_string(s.names.size()) + " names, but " + wctx +
                       " has " + std::to_string(s.columns) + " columns");
  }
  for (const Member& m : members) {
    if (m.name != "fps") continue;
    const std::string fctx = path + ":fps.npy";
    const NpyArray f = ReadNpyBytes(fctx, m.bytes);
    if (f.data.size() != 1 || !(f.data[0] > 0) || !std::isfinite(f.data[0]))
      throw InputError(fctx + ": expected one frame rate > 0, got " +
                       std::to_string(f.data.size()) + " values" +
                       (f.data.empty() ? "" : " (first " + FormatNumber(f.data[0]) + ")"));
    s.fps = f.data[0];
  }
  CheckFinite(s, wctx, o.positional_names);
  return s;
}

// ---- .json (audio-to-face export) ----------------------------------------

NamedSequence ReadJsonSequence(const std::string& path) {
  const std::string text = ReadAll(path);
  const json doc = ParseJsonFile(text, path, "NaN and Infinity are not JSON numbers");
  if (!doc.is_object()) throw InputError(path + ": expected a JSON object");
  for (const char* key : {"facsNames", "weightMat"})
    if (!doc.contains(key)) throw InputError(path + ": " + key + ": missing");
  const json& names = doc["facsNames"];
  const json& mat = doc["weightMat"];
  if (!names.is_array()) throw InputError(path + ": facsNames: expected an array of strings");
  if (!mat.is_array()) throw InputError(path + ": weightMat: expected an array of rows");
  NamedSequence s;
  for (size_t j = 0; j < names.size(); ++j) {
    if (!names[j].is_string())
      throw InputError(path + ": facsNames[" + std::to_string(j) + "] = " + names[j].dump() +
                       ": expected a string");
    s.names.push_back(names[j].get<std::string>());
  }
  s.columns = s.names.size();
  s.frames = mat.size();
  if (doc.contains("exportFps")) {
    const json& f = doc["exportFps"];
    if (!f.is_number() || !(f.get<double>() > 0) || !std::isfinite(f.get<double>()))
      throw InputError(path + ": exportFps = " + f.dump() + ": must be a number > 0");
    s.fps = f.get<double>();
  }
  if (doc.contains("numPoses") &&
      (!doc["numPoses"].is_number_integer() || doc["numPoses"].get<long>() != long(s.columns)))
    throw InputError(path + ": numPoses = " + doc["numPoses"].dump() + ": facsNames has " +
                     std::to_string(s.columns) + " names");
  if (doc.contains("numFrames") &&
      (!doc["numFrames"].is_number_integer() || doc["numFrames"].get<long>() != long(s.frames)))
    throw InputError(path + ": numFrames = " + doc["numFrames"].dump() + ": weightMat has " +
                     std::to_string(s.frames) + " rows");
  s.data.resize(s.frames * s.columns);
  for (size_t t = 0; t < s.frames; ++t) {
    const json& row = mat[t];
    const std::string w = path + ": weightMat[" + std::to_string(t) + "]";
    if (!row.is_array() || row.size() != s.columns)
      throw InputError(
          w + ": " +
          (row.is_array() ? std::to_string(row.size()) + " values" : std::string("not an array")) +
          ", expected " + std::to_string(s.columns) + " (one per facsNames entry)");
    for (size_t c = 0; c < s.columns; ++c) {
      const json& v = row[c];
      if (!v.is_number())
        throw InputError(w + "[" + std::to_string(c) + "] (frame " + std::to_string(t) + ", '" +
                         s.names[c] + "') = " + v.dump() + ": expected a number");
      const double d = v.get<double>();
      if (std::fabs(d) > std::numeric_limits<float>::max())
        throw InputError(w + "[" + std::to_string(c) + "] (frame " + std::to_string(t) + ", '" +
                         s.names[c] + "') = " + v.dump() + ": outside the float32 range");
      s.data[t * s.columns + c] = static_cast<float>(d);
    }
  }
  return s;
}

// ---- .csv (Live Link Face and plain named columns) ------------------------

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else
      out.back() += c;
  }
  for (std::string& f : out) {
    size_t b = 0, e = f.size();
    while (b < e && std::isspace(static_cast<unsigned char>(f[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(f[e - 1]))) --e;
    f = f.substr(b, e - b);
  }
  return out;
}

struct Timecode {
  long hours = 0, minutes = 0, seconds = 0, frame = 0;
  double fraction = 0;  // of a timecode frame
};

bool ParseTimecode(const std::string& s, Timecode* tc) {
  // HH:MM:SS:FF[.fff] (';' before FF = drop-frame notation, read the same).
  long parts[4];
  size_t pos = 0;
  for (int k = 0; k < 4; ++k) {
    if (pos >= s.size() || !std::isdigit(static_cast<unsigned char>(s[pos]))) return false;
    long v = 0;
    while (pos < s.size() && std::isdigit(static_cast<unsigned char>(s[pos]))) {
      v = v * 10 + (s[pos] - '0');
      if (v > 1000000) return false;
      ++pos;
    }
    parts[k] = v;
    if (k < 3) {
      if (pos >= s.size() || (s[pos] != ':' && !(k == 2 && s[pos] == ';'))) return false;
      ++pos;
    }
  }
  tc->fraction = 0;
  if (pos < s.size()) {
    if (s[pos] != '.') return false;
    const std::string frac = "0" + s.substr(pos);
    char* end = nullptr;
    tc->fraction = std::strtod(frac.c_str(), &end);
    if (*end != '\0' || frac.size() < 3) return false;
  }
  if (parts[1] > 59 || parts[2] > 59) return false;
  tc->hours = parts[0];
  tc->minutes = parts[1];
  tc->seconds = parts[2];
  tc->frame = parts[3];
  return true;
}

NamedSequence ReadCsvSequence(const std::string& path, const CoefficientFileOptions& o) {
  std::string text = ReadAll(path);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 byte order mark
  std::vector<std::string> lines;
  {
    size_t b = 0;
    while (b <= text.size()) {
      size_t e = text.find('\n', b);
      if (e == std::string::npos) e = text.size();
      std::string line = text.substr(b, e - b);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
      b = e + 1;
    }
    while (!lines.empty() && lines.back().empty()) lines.pop_back();  // trailing newlines
  }
  if (lines.empty()) throw InputError(path + ": row 1: empty file, expected a header row");
  const std::vector<std::string> header = SplitCsvLine(lines[0]);
  int timecode_col = -1;
  std::vector<int> value_cols;
  NamedSequence s;
  for (size_t j = 0; j < header.size(); ++j) {
    const std::string key = Lower(header[j]);
    if (header[j].empty())
      throw InputError(path + ": row 1, column " + std::to_string(j + 1) + ": empty column name");
    if (key == "timecode" && timecode_col < 0) {
      timecode_col = static_cast<int>(j);
    } else if (key == "blendshapecount") {
      continue;  // Live Link Face metadata, not a coefficient
    } else {
      value_cols.push_back(static_cast<int>(j));
      s.names.push_back(header[j]);
    }
  }
  s.columns = s.names.size();
  std::vector<Timecode> tcs;
  for (size_t r = 1; r < lines.size(); ++r) {
    const std::string row =
        "row " + std::to_string(r + 1) + " (frame " + std::to_string(r - 1) + ")";
    if (lines[r].empty()) throw InputError(path + ": " + row + ": empty line");
    const std::vector<std::string> f = SplitCsvLine(lines[r]);
    if (f.size() != header.size())
      throw InputError(path + ": " + row + ": " + std::to_string(f.size()) +
                       " fields, but the header has " + std::to_string(header.size()) +
                       " (ragged row)");
    if (timecode_col >= 0) {
      Timecode tc;
      if (!ParseTimecode(f[timecode_col], &tc))
        throw InputError(path + ": " + row + ", column " + std::to_string(timecode_col + 1) + " '" +
                         header[timecode_col] + "': '" + f[timecode_col] +
                         "' is not a timecode HH:MM:SS:FF[.fff]");
      tcs.push_back(tc);
    }
    for (size_t c = 0; c < value_cols.size(); ++c) {
      const std::string& v = f[value_cols[c]];
      const std::string where = path + ": " + row + ", column " +
                                std::to_string(value_cols[c] + 1) + " '" + s.names[c] + "'";
      char* end = nullptr;
      errno = 0;
      const double d = v.empty() ? 0 : std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') throw InputError(where + ": '" + v + "' is not a number");
      if (!std::isfinite(d)) throw InputError(where + ": value " + v + " is not finite");
      if (std::fabs(d) > std::numeric_limits<float>::max())
        throw InputError(where + ": value " + v + " is outside the float32 range");
      s.data.push_back(static_cast<float>(d));
    }
  }
  s.frames = lines.size() - 1;
  if (timecode_col < 0 || s.frames == 0) return s;

  // The timecode rate R (see coefficient_file.h).
  double rate = o.timecode_fps;
  if (rate <= 0) {
    long max_ff = 0;
    bool wraps = false;
    for (size_t i = 0; i < tcs.size(); ++i) {
      max_ff = std::max(max_ff, tcs[i].frame);
      if (i && tcs[i].seconds != tcs[i - 1].seconds) wraps = true;
    }
    if (!wraps)
      throw InputError(path + ": column '" + header[timecode_col] +
                       "': cannot infer the timecode rate from less than one second of "
                       "timecodes (the FF field never wraps); pass --timecode-fps");
    for (double std_rate : {24.0, 25.0, 30.0, 48.0, 50.0, 60.0, 100.0, 120.0})
      if (max_ff + 1 <= std_rate) {
        rate = std_rate;
        break;
      }
    if (rate <= 0)
      throw InputError(path + ": column '" + header[timecode_col] + "': frame field up to " +
                       std::to_string(max_ff) +
                       ": no timecode rate <= 120 fits; pass --timecode-fps");
  }
  // Positions in timecode frames: exact integers when there is no fraction.
  std::vector<double> u(tcs.size());
  for (size_t i = 0; i < tcs.size(); ++i) {
    const Timecode& tc = tcs[i];
    if (tc.frame >= rate)
      throw InputError(path + ": row " + std::to_string(i + 2) + " (frame " + std::to_string(i) +
                       "), column '" + header[timecode_col] + "': frame field " +
                       std::to_string(tc.frame) + " >= the timecode rate " + FormatNumber(rate));
    u[i] = static_cast<double>((tc.hours * 60 + tc.minutes) * 60 + tc.seconds) * rate + tc.frame +
           tc.fraction;
  }
  auto tc_text = [&](size_t i) { return "'" + SplitCsvLine(lines[i + 1])[timecode_col] + "'"; };
  for (size_t i = 1; i < u.size(); ++i)
    if (!(u[i] > u[i - 1]))
      throw InputError(path + ": row " + std::to_string(i + 2) + " (frame " + std::to_string(i) +
                       "), column '" + header[timecode_col] + "': timecode " + tc_text(i) +
                       " is not after the previous row's " + tc_text(i - 1) +
                       " (non-monotonic time)");
  double step = 1;  // median row step, timecode frames
  if (u.size() > 1) {
    std::vector<double> d(u.size() - 1);
    for (size_t i = 1; i < u.size(); ++i) d[i - 1] = u[i] - u[i - 1];
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    step = d[d.size() / 2];
  }
  const double k = std::round(1.0 / step);
  s.fps = (k >= 1 && std::fabs(k * step - 1) < 0.05) ? rate * k : rate / step;
  for (size_t i = 1; i < u.size(); ++i)
    if (u[i] - u[i - 1] > 1.5 * step)
      throw InputError(path + ": row " + std::to_string(i + 2) + " (frame " + std::to_string(i) +
                       "), column '" + header[timecode_col] + "': timecode " + tc_text(i) + " is " +
                       FormatNumber((u[i] - u[i - 1]) / rate) + " s after " + tc_text(i - 1) +
                       ", the rows are " + FormatNumber(1 / s.fps) +
                       " s apart (a gap: dropped frames)");
  s.times.resize(u.size());
  for (size_t i = 0; i < u.size(); ++i) s.times[i] = (u[i] - u[0]) / rate;
  return s;
}

}  // namespace

std::string CoefficientFormatOf(const std::string& path, const std::string& format) {
  if (!format.empty()) {
    if (format != "npy" && format != "npz" && format != "csv" && format != "json")
      throw UsageError("format '" + format + "' for " + path + ": must be npy, npz, csv or json");
    return format;
  }
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  const std::string ext = (dot == std::string::npos || (slash != std::string::npos && dot < slash))
                              ? ""
                              : Lower(path.substr(dot + 1));
  if (ext == "npy" || ext == "npz" || ext == "csv" || ext == "json") return ext;
  throw UsageError(path + ": extension '" + ext +
                   "' is not a coefficient format (.npy, .npz, .csv, .json); name the format "
                   "with the --*-format option");
}

std::string FormatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

NamedSequence ReadCoefficientFile(const std::string& path, const CoefficientFileOptions& o) {
  if (o.timecode_fps < 0 || !std::isfinite(o.timecode_fps))
    throw UsageError("--timecode-fps = " + FormatNumber(o.timecode_fps) +
                     ": must be > 0 (or 0 = infer)");
  const std::string format = CoefficientFormatOf(path, o.format);
  NamedSequence s;
  if (format == "npy")
    s = ReadNpySequence(path, o);
  else if (format == "npz")
    s = ReadNpzSequence(path, o);
  else if (format == "json")
    s = ReadJsonSequence(path);
  else
    s = ReadCsvSequence(path, o);
  s.source = path;
  s.format = format;
  if (s.frames == 0) throw InputError(path + ": no frames");
  return s;
}

}  // namespace ae
