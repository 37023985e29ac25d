#include "pipeline/scoring/score_items.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/json_parse.h"
#include "pipeline/batch/batch_progress.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/sequence.h"
#include "pipeline/scoring/score_session.h"

namespace ae {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kSchema = "avatar-eval/score-items";

std::string ItemName(const std::string& path, size_t k) {
  return path + ": items[" + std::to_string(k) + "]";
}

// An exclusive flock(2) on PATH.lock for the lifetime of the object: make
// may start several shard rules of one items file at once; the first scores
// what is stale, the others wait and then find it fresh.
class ItemsLock {
 public:
  explicit ItemsLock(const std::string& items) : path_(items + ".lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(path_ + ": cannot create the lock: " + std::strerror(errno));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const std::string m = std::strerror(errno);
      ::close(fd_);
      throw IoError(path_ + ": cannot lock: " + m);
    }
  }
  ~ItemsLock() { ::close(fd_); }
  ItemsLock(const ItemsLock&) = delete;
  ItemsLock& operator=(const ItemsLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// results.json of `item` is newer than every input of it.
bool Fresh(const ScoreItem& item, const std::vector<std::string>& inputs) {
  std::error_code ec;
  const auto t = fs::last_write_time(item.out + "/results.json", ec);
  if (ec) return false;
  for (const std::string& f : inputs) {
    const auto ti = fs::last_write_time(f, ec);
    if (ec || t < ti) return false;  // as make: stale only when an input is newer
  }
  return true;
}

}  // namespace

std::vector<ScoreItem> ReadScoreItems(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the items file");
  const json doc = ParseJsonFile(in, path);
  // Not doc.value("schema", ""): it throws json::type_error for a non-string.
  if (!doc.is_object() || !doc.contains("schema") || doc["schema"] != kSchema)
    throw InputError(path + ": schema: expected \"" + kSchema + "\"");
  if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"] != 1)
    throw InputError(path + ": version: expected 1");
  if (!doc.contains("items") || !doc["items"].is_array())
    throw InputError(path + ": items: expected an array");
  std::vector<ScoreItem> items;
  const std::set<std::string> known = {"avatar",  "gt",   "pred", "frames",   "name", "id",
                                       "subject", "task", "fps",  "pred_fps", "out"};
  for (size_t k = 0; k < doc["items"].size(); ++k) {
    const json& j = doc["items"][k];
    const std::string where = ItemName(path, k);
    if (!j.is_object()) throw InputError(where + ": expected an object");
    for (const auto& [key, value] : j.items())
      if (!known.count(key)) throw InputError(where + "." + key + ": unknown field");
    ScoreItem it;
    auto text = [&](const char* key, std::string* out, bool required) {
      if (!j.contains(key)) {
        if (required) throw InputError(where + "." + key + ": required");
        return;
      }
      if (!j[key].is_string()) throw InputError(where + "." + key + ": expected a string");
      *out = j[key].get<std::string>();
      if (required && out->empty()) throw InputError(where + "." + key + ": empty");
    };
    auto number = [&](const char* key, double* out) {
      if (!j.contains(key)) return;
      if (!j[key].is_number()) throw InputError(where + "." + key + ": expected a number");
      *out = j[key].get<double>();
      if (!(*out >= 0) || !std::isfinite(*out))
        throw InputError(where + "." + key + " = " + FormatNumber(*out) + ": must be >= 0");
    };
    text("avatar", &it.avatar, true);
    text("gt", &it.gt, true);
    text("pred", &it.pred, true);
    text("out", &it.out, true);
    text("frames", &it.frames, false);
    text("name", &it.name, false);
    text("id", &it.id, false);
    text("subject", &it.subject, false);
    text("task", &it.task, false);
    number("fps", &it.fps);
    number("pred_fps", &it.pred_fps);
    items.push_back(std::move(it));
  }
  return items;
}

void WriteScoreItems(const std::string& path, const std::vector<ScoreItem>& items) {
  json doc = {{"schema", kSchema}, {"version", 1}, {"items", json::array()}};
  for (const ScoreItem& it : items) {
    json j = {{"avatar", it.avatar}, {"gt", it.gt}, {"pred", it.pred}, {"out", it.out}};
    if (!it.frames.empty()) j["frames"] = it.frames;
    if (!it.name.empty()) j["name"] = it.name;
    if (!it.id.empty()) j["id"] = it.id;
    if (!it.subject.empty()) j["subject"] = it.subject;
    if (!it.task.empty()) j["task"] = it.task;
    if (it.fps > 0) j["fps"] = it.fps;
    if (it.pred_fps > 0) j["pred_fps"] = it.pred_fps;
    doc["items"].push_back(std::move(j));
  }
  std::error_code ec;
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path(), ec);
  WriteFileAtomic(path, doc.dump(1) + "\n");
}

std::string ScoreItemsOptions::Validate() const {
  if (items.empty()) return "--items: required";
  if (count_stale && !skip_fresh) return "--count-stale: needs --skip-fresh";
  if (!batch_progress.empty() && !fs::is_directory(batch_progress))
    return "--batch-progress = " + batch_progress + ": not a folder";
  return "";
}

ScoreItemsResult RunScoreItems(
    const ScoreItemsOptions& o,
    const std::function<void(int, int, const ScoreItem&, const ScoreJobResult*)>& on_item) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  for (const std::string& f : o.newer_than)
    if (!fs::exists(f)) throw IoError(f + ": --newer-than: no such file");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ScoreItem> items = ReadScoreItems(o.items);
  std::unique_ptr<ItemsLock> lock;
  if (o.skip_fresh && !o.count_stale) lock = std::make_unique<ItemsLock>(o.items);
  ScoreItemsResult result;
  result.items = static_cast<int>(items.size());
  std::map<std::string, std::unique_ptr<ScoreSession>> sessions;  // by avatar
  std::unique_ptr<BatchProgress> batch;
  if (!o.batch_progress.empty() && !o.count_stale) {
    const char* start = std::getenv("AE_RUN_START");
    batch = std::make_unique<BatchProgress>(o.batch_progress, start ? std::atol(start) : 0,
                                            Progress::ShouldShow());
  }
  std::set<std::string> warned;
  for (size_t k = 0; k < items.size(); ++k) {
    const ScoreItem& it = items[k];
    ScoreJobOptions s = o.shared;
    if (batch) s.frame_progress = false;
    s.avatar = it.avatar;
    s.gt = it.gt;
    s.pred = it.pred;
    s.frames = it.frames;
    s.model_name = it.name;
    s.sequence_id = it.id;
    s.subject = it.subject;
    s.task = it.task;
    if (it.fps > 0) s.fps = it.fps;
    if (it.pred_fps > 0) s.pred_fps = it.pred_fps;
    s.out = it.out;
    if (o.skip_fresh) {
      std::vector<std::string> inputs = {it.gt, it.pred};
      inputs.insert(inputs.end(), o.newer_than.begin(), o.newer_than.end());
      if (Fresh(it, inputs)) {
        ++result.fresh;
        if (on_item) on_item(static_cast<int>(k), result.items, it, nullptr);
        continue;
      }
    }
    ++result.stale;
    if (o.count_stale) continue;
    try {
      std::unique_ptr<ScoreSession>& session = sessions[it.avatar];
      if (!session) session = std::make_unique<ScoreSession>(s);
      const ScoreJobResult r = session->Score(s);
      ++result.scored;
      result.frames += r.frames;
      for (const std::string& w : r.warnings)
        if (warned.insert(w).second) result.warnings.push_back(w);
      if (batch) batch->Report(std::time(nullptr));
      if (on_item) on_item(static_cast<int>(k), result.items, it, &r);
    } catch (const Error& e) {
      throw Error(e.kind(),
                  ItemName(o.items, k) + " (" + it.gt + " vs " + it.pred + "): " + e.what());
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace ae
