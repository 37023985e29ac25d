// The batch manifest (ReadManifest: defaults, path resolution, one-line
// errors naming the file and the field) and `avatar-eval plan` (RunBatchPlan:
// rule counts, shards, --frames, missing or mismatched inputs, no output on
// error). Small manifests and .npy files in temp folders; nothing is rendered.
#include "pipeline/batch/manifest.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "decoder/npy.h"
#include "pipeline/batch/batch_plan.h"
#include "pipeline/scoring/score_items.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

constexpr size_t kCoefficients = 52;

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A (rows, 52) coefficient sequence with small distinct values.
void WriteSequence(const std::string& path, size_t rows) {
  fs::create_directories(fs::path(path).parent_path());
  std::vector<float> data(rows * kCoefficients);
  for (size_t i = 0; i < data.size(); ++i) data[i] = 0.001f * static_cast<float>(i % 97);
  WriteNpy(path, {rows, kCoefficients}, data.data());
}

// Runs `f`, which must throw ae::Error of `kind` with a one-line message that
// contains every string of `parts`.
void ExpectError(const std::function<void()>& f, Error::Kind kind,
                 const std::vector<std::string>& parts) {
  try {
    f();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "not one line: " << m;
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << p << " | " << m;
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an ae::Error: " << e.what();
    return;
  }
  ADD_FAILURE() << "no error thrown";
}

const char kHead[] = R"("schema": "avatar-eval/manifest", "version": 1)";
const char kModels[] = R"("models": [{"name": "copy", "predictions": "pred/copy"}])";
const char kSequences[] = R"("sequences": [{"id": "a", "avatar": "amara", "gt": "gt/a.npy"}])";

// A manifest file `name` in `dir` whose top-level object is `body`.
std::string WriteManifest(const std::string& dir, const std::string& body,
                          const std::string& name = "m.json") {
  const std::string path = dir + "/" + name;
  WriteText(path, body);
  return path;
}

// A manifest with the standard head and models and `sequence` as its only sequence.
std::string OneSequence(const std::string& dir, const std::string& sequence) {
  return WriteManifest(
      dir, std::string("{") + kHead + R"(, "sequences": [)" + sequence + "], " + kModels + "}");
}

// ---------------------------------------------------------------- ReadManifest

TEST(ReadManifest, PredictionIsTheOneFileOfAnySupportedFormat) {
  const std::string dir = test::FreshTmpDir("manifest_formats");
  const std::string path = WriteManifest(dir, std::string("{") + kHead + ", " + kSequences + R"(,
    "models": [{"name": "copy", "predictions": "pred/copy", "fps": 60},
               {"name": "other", "predictions": "pred/other"}]})");
  const Manifest m = ReadManifest(path);
  EXPECT_EQ(m.models[0].fps, 60.0);
  EXPECT_EQ(m.models[1].fps, 0.0);  // the sequence's
  const ManifestSequence& a = m.sequences[0];
  const std::string copy = dir + "/pred/copy/";
  EXPECT_EQ(m.models[0].PredictionFor(a), copy + "a.npy");  // none yet: the .npy name
  WriteText(copy + "a.csv", "x\n");
  WriteText(copy + "a.txt", "x\n");  // not a coefficient format
  WriteText(copy + "b.npy", "x\n");  // another id
  EXPECT_EQ(m.models[0].PredictionFor(a), copy + "a.csv");
  fs::remove(copy + "a.csv");
  WriteText(copy + "a.JSON", "x\n");
  EXPECT_EQ(m.models[0].PredictionFor(a), copy + "a.JSON");
  WriteText(copy + "a.npz", "x\n");
  ExpectError([&] { m.models[0].PredictionFor(a); }, Error::Kind::kInput,
              {"model copy", "sequence a", copy + "a.npz and " + copy + "a.JSON both exist"});

  for (const char* bad : {"0", "-1", "\"60\""}) {
    const std::string b =
        WriteManifest(dir,
                      std::string("{") + kHead + ", " + kSequences +
                          R"(, "models": [{"name": "c", "predictions": "p", "fps": )" + bad + "}]}",
                      "bad.json");
    ExpectError(
        [&] { ReadManifest(b); }, Error::Kind::kInput,
        {b, std::string("models[0].fps = ") + (bad[0] == '"' ? "\"60\"" : bad), "must be > 0"});
  }
}

TEST(ReadManifest, ResolvesRelativePathsAgainstTheManifestFolder) {
  const std::string dir = test::FreshTmpDir("manifest_good");
  const std::string path = WriteManifest(dir, std::string("{") + kHead + R"(,
    "sequences": [
      {"id": "amara_descriptive", "avatar": "amara", "subject": "s1", "task": "descriptive",
       "gt": "gt/amara_descriptive.npy", "audio": "audio/amara_descriptive.wav", "fps": 30},
      {"id": "k.2-b_c", "avatar": "kenji", "gt": "/abs/gt/k.npy"},
      {"id": "custom", "avatar": "avatars/mine.glb", "gt": "../elsewhere/c.npy"}],
    "models": [{"name": "copy", "predictions": "predictions/copy"},
               {"name": "delay_80ms", "predictions": "/abs/pred/delay"}]})");
  const Manifest m = ReadManifest(path);
  EXPECT_EQ(m.path, path);
  ASSERT_EQ(m.sequences.size(), 3u);
  ASSERT_EQ(m.models.size(), 2u);

  const ManifestSequence& a = m.sequences[0];
  EXPECT_EQ(a.id, "amara_descriptive");
  EXPECT_EQ(a.avatar, "amara");  // a built-in name stays a name
  EXPECT_EQ(a.subject, "s1");
  EXPECT_EQ(a.task, "descriptive");
  EXPECT_EQ(a.gt, dir + "/gt/amara_descriptive.npy");
  EXPECT_EQ(a.audio, dir + "/audio/amara_descriptive.wav");
  EXPECT_EQ(a.fps, 30);

  const ManifestSequence& k = m.sequences[1];
  EXPECT_EQ(k.id, "k.2-b_c");
  EXPECT_EQ(k.subject, "kenji");  // defaults to the avatar
  EXPECT_EQ(k.task, "");
  EXPECT_EQ(k.gt, "/abs/gt/k.npy");  // absolute paths are kept
  EXPECT_EQ(k.audio, "");
  EXPECT_EQ(k.fps, 100);  // the default

  const ManifestSequence& c = m.sequences[2];
  EXPECT_EQ(c.avatar, dir + "/avatars/mine.glb");  // an avatar file is a path
  EXPECT_EQ(c.gt, (fs::path(dir).parent_path() / "elsewhere/c.npy").string());

  EXPECT_EQ(m.models[0].name, "copy");
  EXPECT_EQ(m.models[0].predictions, dir + "/predictions/copy");
  EXPECT_EQ(m.models[0].PredictionFor(a), dir + "/predictions/copy/amara_descriptive.npy");
  EXPECT_EQ(m.models[1].predictions, "/abs/pred/delay");
  EXPECT_EQ(m.models[1].PredictionFor(k), "/abs/pred/delay/k.2-b_c.npy");
}

TEST(ReadManifest, ReadsTheDemoManifest) {
  const std::string path = std::string(AE_ASSET_DIR) + "/demo/manifest.json";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not built";
  const Manifest m = ReadManifest(path);
  EXPECT_EQ(m.sequences.size(), 6u);
  EXPECT_EQ(m.models.size(), 12u);
  for (const ManifestSequence& s : m.sequences) EXPECT_TRUE(fs::exists(s.gt)) << s.gt;
  for (const ManifestModel& mm : m.models)
    for (const ManifestSequence& s : m.sequences)
      EXPECT_TRUE(fs::exists(mm.PredictionFor(s))) << mm.PredictionFor(s);
}

TEST(ReadManifest, UnreadableFileIsAnIoError) {
  const std::string dir = test::FreshTmpDir("manifest_missing");
  ExpectError([&] { ReadManifest(dir + "/nope.json"); }, Error::Kind::kIo, {dir + "/nope.json"});
}

TEST(ReadManifest, NotJson) {
  const std::string dir = test::FreshTmpDir("manifest_not_json");
  const std::string path =
      WriteManifest(dir, "{\"schema\": \"avatar-eval/manifest\", \"version\": 1,");
  ExpectError([&] { ReadManifest(path); }, Error::Kind::kInput, {path, "JSON"});
  const std::string empty = WriteManifest(dir, "", "empty.json");
  ExpectError([&] { ReadManifest(empty); }, Error::Kind::kInput, {empty, "JSON"});
}

TEST(ReadManifest, WrongSchemaOrVersion) {
  const std::string dir = test::FreshTmpDir("manifest_schema");
  const std::string rest = std::string(", ") + kSequences + ", " + kModels + "}";
  const std::string other =
      WriteManifest(dir, R"({"schema": "avatar-eval/results", "version": 1)" + rest, "a.json");
  ExpectError([&] { ReadManifest(other); }, Error::Kind::kInput, {other, "schema"});
  const std::string none = WriteManifest(dir, R"({"version": 1)" + rest, "b.json");
  ExpectError([&] { ReadManifest(none); }, Error::Kind::kInput, {none, "schema"});
  const std::string number = WriteManifest(dir, R"({"schema": 1, "version": 1)" + rest, "c.json");
  ExpectError([&] { ReadManifest(number); }, Error::Kind::kInput, {number, "schema"});
  const std::string array = WriteManifest(dir, "[1, 2]", "d.json");
  ExpectError([&] { ReadManifest(array); }, Error::Kind::kInput, {array, "schema"});

  const std::string v2 =
      WriteManifest(dir, R"({"schema": "avatar-eval/manifest", "version": 2)" + rest, "e.json");
  ExpectError([&] { ReadManifest(v2); }, Error::Kind::kInput, {v2, "version", "2"});
  const std::string no_version =
      WriteManifest(dir, R"({"schema": "avatar-eval/manifest")" + rest, "f.json");
  ExpectError([&] { ReadManifest(no_version); }, Error::Kind::kInput,
              {no_version, "version", "missing"});
}

TEST(ReadManifest, NoSequencesOrNoModels) {
  const std::string dir = test::FreshTmpDir("manifest_empty");
  const std::string empty = WriteManifest(
      dir, std::string("{") + kHead + R"(, "sequences": [], )" + kModels + "}", "a.json");
  ExpectError([&] { ReadManifest(empty); }, Error::Kind::kInput, {empty, "sequences"});
  const std::string missing =
      WriteManifest(dir, std::string("{") + kHead + ", " + kModels + "}", "b.json");
  ExpectError([&] { ReadManifest(missing); }, Error::Kind::kInput, {missing, "sequences"});
  const std::string object = WriteManifest(
      dir, std::string("{") + kHead + R"(, "sequences": {"id": "a"}, )" + kModels + "}", "c.json");
  ExpectError([&] { ReadManifest(object); }, Error::Kind::kInput, {object, "sequences"});
  const std::string no_models = WriteManifest(
      dir, std::string("{") + kHead + ", " + kSequences + R"(, "models": []})", "d.json");
  ExpectError([&] { ReadManifest(no_models); }, Error::Kind::kInput, {no_models, "models"});
}

TEST(ReadManifest, MissingIdOrGt) {
  const std::string dir = test::FreshTmpDir("manifest_missing_field");
  const std::string no_id = OneSequence(dir, R"({"avatar": "amara", "gt": "gt/a.npy"})");
  ExpectError([&] { ReadManifest(no_id); }, Error::Kind::kInput,
              {no_id, "sequences[0].id", "missing"});
  const std::string no_gt = OneSequence(dir, R"({"id": "a", "avatar": "amara"})");
  ExpectError([&] { ReadManifest(no_gt); }, Error::Kind::kInput,
              {no_gt, "sequences[0].gt", "missing"});
  const std::string gt_number = OneSequence(dir, R"({"id": "a", "avatar": "amara", "gt": 3})");
  ExpectError([&] { ReadManifest(gt_number); }, Error::Kind::kInput,
              {gt_number, "sequences[0].gt", "string"});
  const std::string no_avatar = OneSequence(dir, R"({"id": "a", "gt": "gt/a.npy"})");
  ExpectError([&] { ReadManifest(no_avatar); }, Error::Kind::kInput,
              {no_avatar, "sequences[0].avatar", "missing"});
}

TEST(ReadManifest, DuplicateId) {
  const std::string dir = test::FreshTmpDir("manifest_duplicate_id");
  const std::string path = OneSequence(dir,
                                       R"({"id": "a", "avatar": "amara", "gt": "gt/a.npy"},
                                          {"id": "b", "avatar": "amara", "gt": "gt/b.npy"},
                                          {"id": "a", "avatar": "kenji", "gt": "gt/c.npy"})");
  ExpectError([&] { ReadManifest(path); }, Error::Kind::kInput,
              {path, "sequences[2].id", "'a'", "twice"});
}

TEST(ReadManifest, UnsafeId) {
  const std::string dir = test::FreshTmpDir("manifest_unsafe_id");
  for (const std::string id : {"a b", "../x", "a/b", "..", ".", "", "a$b", "a:b"}) {
    SCOPED_TRACE(id);
    const std::string path =
        OneSequence(dir, R"({"id": ")" + id + R"(", "avatar": "amara", "gt": "gt/a.npy"})");
    ExpectError([&] { ReadManifest(path); }, Error::Kind::kInput,
                {path, "sequences[0].id", "'" + id + "'"});
  }
}

TEST(ReadManifest, NonPositiveFps) {
  const std::string dir = test::FreshTmpDir("manifest_fps");
  for (const std::string fps : {"0", "-1", "-0.5", "\"100\"", "null", "true"}) {
    SCOPED_TRACE(fps);
    const std::string path =
        OneSequence(dir, R"({"id": "a", "avatar": "amara", "gt": "gt/a.npy", "fps": )" + fps + "}");
    ExpectError([&] { ReadManifest(path); }, Error::Kind::kInput,
                {path, "sequences[0].fps", fps, "> 0"});
  }
  const std::string ok =
      OneSequence(dir, R"({"id": "a", "avatar": "amara", "gt": "gt/a.npy", "fps": 29.97})");
  EXPECT_DOUBLE_EQ(ReadManifest(ok).sequences[0].fps, 29.97);
}

TEST(ReadManifest, DuplicateOrUnsafeModelName) {
  const std::string dir = test::FreshTmpDir("manifest_models");
  const std::string twice = WriteManifest(dir, std::string("{") + kHead + ", " + kSequences + R"(,
    "models": [{"name": "copy", "predictions": "p/1"}, {"name": "smooth", "predictions": "p/2"},
               {"name": "copy", "predictions": "p/3"}]})",
                                          "a.json");
  ExpectError([&] { ReadManifest(twice); }, Error::Kind::kInput,
              {twice, "models[2].name", "'copy'", "twice"});
  const std::string unsafe = WriteManifest(dir, std::string("{") + kHead + ", " + kSequences + R"(,
    "models": [{"name": "my model", "predictions": "p/1"}]})",
                                           "b.json");
  ExpectError([&] { ReadManifest(unsafe); }, Error::Kind::kInput,
              {unsafe, "models[0].name", "'my model'"});
  const std::string no_predictions = WriteManifest(
      dir, std::string("{") + kHead + ", " + kSequences + R"(, "models": [{"name": "copy"}]})",
      "c.json");
  ExpectError([&] { ReadManifest(no_predictions); }, Error::Kind::kInput,
              {no_predictions, "models[0].predictions", "missing"});
}

// ---------------------------------------------------------------- RunBatchPlan

int CountLinesStartingWith(const std::string& text, const std::string& prefix,
                           const std::string& without = "") {
  int n = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    if (line.rfind(prefix, 0) == 0 && (without.empty() || line.find(without) == std::string::npos))
      ++n;
    pos = end + 1;
  }
  return n;
}

// Shard rules: each runs its avatar's items file.
int ScoreRules(const std::string& mk) {
  return CountLinesStartingWith(mk, "\t$(CLI) score --items ");
}

// The items files a plan into `eval_dir` wrote, all items in avatar order.
std::vector<ScoreItem> PlanItems(const std::string& eval_dir) {
  std::vector<ScoreItem> all;
  for (int k = 0; fs::exists(eval_dir + "/batches/avatar-" + std::to_string(k) + ".items.json");
       ++k) {
    const std::vector<ScoreItem> items =
        ReadScoreItems(eval_dir + "/batches/avatar-" + std::to_string(k) + ".items.json");
    all.insert(all.end(), items.begin(), items.end());
  }
  return all;
}

// The item whose out folder ends in `tail` (e.g. "m1/a.0-25"); fails when
// there is none.
ScoreItem ItemFor(const std::vector<ScoreItem>& items, const std::string& tail) {
  for (const ScoreItem& it : items)
    if (it.out.size() >= tail.size() &&
        it.out.compare(it.out.size() - tail.size(), tail.size(), tail) == 0)
      return it;
  ADD_FAILURE() << "no item for " << tail;
  return {};
}
int MergeRules(const std::string& mk) { return CountLinesStartingWith(mk, "\t$(CLI) merge "); }

// How the fragment names an input file: relative to the working folder when
// under it (make runs from there), else by absolute path.
std::string Named(const std::string& p) {
  const fs::path abs = fs::absolute(p).lexically_normal();
  const fs::path rel = abs.lexically_relative(fs::current_path());
  if (!rel.empty() && *rel.begin() != "..") return rel.string();
  return abs.string();
}

// Changes the working folder for its lifetime.
class InFolder {
 public:
  explicit InFolder(const std::string& dir) : old_(fs::current_path()) { fs::current_path(dir); }
  ~InFolder() { fs::current_path(old_); }

 private:
  fs::path old_;
};

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Files in `dir` (not recursive) other than `keep`.
std::vector<std::string> OtherFiles(const std::string& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
  }
  return out;
}

// A manifest in `dir` with sequences a (25 frames) and b (12 frames) and
// models m1 and m2, all paths relative.
std::string TwoByTwo(const std::string& dir) {
  WriteSequence(dir + "/gt/a.npy", 25);
  WriteSequence(dir + "/gt/b.npy", 12);
  for (const char* m : {"m1", "m2"}) {
    WriteSequence(dir + "/pred/" + m + "/a.npy", 25);
    WriteSequence(dir + "/pred/" + m + "/b.npy", 12);
  }
  return WriteManifest(dir, std::string("{") + kHead + R"(,
    "sequences": [
      {"id": "a", "avatar": "amara", "task": "descriptive", "gt": "gt/a.npy", "fps": 100},
      {"id": "b", "avatar": "kenji", "subject": "k", "gt": "gt/b.npy", "fps": 50}],
    "models": [{"name": "m1", "predictions": "pred/m1"},
               {"name": "m2", "predictions": "pred/m2"}]})");
}

BatchPlanOptions Plan(const std::string& manifest, const std::string& out, long shard = 0,
                      const std::string& frames = "") {
  BatchPlanOptions o;
  o.manifest = manifest;
  o.out = out;
  o.shard_frames = shard;
  o.frames = frames;
  return o;
}

TEST(BatchPlan, OneRulePerModelAndShardAndOneItemsFilePerAvatar) {
  const std::string dir = test::FreshTmpDir("plan_counts");
  const std::string manifest = TwoByTwo(dir);
  const std::string out = dir + "/eval/plan.mk";  // the folder is created
  const BatchPlanResult r = RunBatchPlan(Plan(manifest, out));
  EXPECT_EQ(r.sequences, 2);
  EXPECT_EQ(r.models, 2);
  EXPECT_EQ(r.shards, 2);
  const std::string mk = ReadAll(out);
  ASSERT_FALSE(mk.empty());
  EXPECT_EQ(ScoreRules(mk), 4) << mk;
  EXPECT_EQ(MergeRules(mk), 2) << mk;

  EXPECT_TRUE(Has(mk, "\nAE_MODELS := m1 m2\n")) << mk;
  EXPECT_TRUE(Has(mk, "\nAE_SEQUENCES := a b\n")) << mk;
  EXPECT_TRUE(Has(mk,
                  "\nAE_MODEL_RESULTS := $(EVAL)/models/m1/results.json "
                  "$(EVAL)/models/m2/results.json\n"))
      << mk;
  // One avatar per sequence here: two items files, each avatar's first shard
  // asked for first.
  EXPECT_TRUE(Has(mk,
                  "\nAE_AVATAR_FIRST := $(EVAL)/shards/m1/a.0-25/results.json "
                  "$(EVAL)/shards/m1/b.0-12/results.json\n"))
      << mk;
  const std::string gt_a = Named(dir + "/gt/a.npy"), gt_b = Named(dir + "/gt/b.npy");
  const std::string items_b = Named(dir + "/eval/batches/avatar-1.items.json");
  EXPECT_TRUE(Has(mk, "$(EVAL)/shards/m2/b.0-12/results.json: " + gt_b + " " +
                          Named(dir + "/pred/m2/b.npy") + " $(SETTINGS)\n\t$(CLI) score --items " +
                          items_b +
                          " --skip-fresh --newer-than $(SETTINGS) --batch-progress $(EVAL)/batches "
                          "$(SCORE_FLAGS)\n"))
      << mk;
  // Inputs by path, whole sequences, the labels of each sequence.
  const std::vector<ScoreItem> items = PlanItems(dir + "/eval");
  ASSERT_EQ(items.size(), 4u);
  const ScoreItem a1 = ItemFor(items, "shards/m1/a.0-25");
  EXPECT_EQ(a1.avatar, "amara");
  EXPECT_EQ(a1.gt, gt_a);
  EXPECT_EQ(a1.pred, Named(dir + "/pred/m1/a.npy"));
  EXPECT_EQ(a1.frames, "0:25");
  EXPECT_EQ(a1.name, "m1");
  EXPECT_EQ(a1.id, "a");
  EXPECT_EQ(a1.subject, "amara");
  EXPECT_EQ(a1.task, "descriptive");
  EXPECT_EQ(a1.fps, 100);
  EXPECT_EQ(a1.out, Named(dir + "/eval/shards/m1/a.0-25"));
  const ScoreItem b1 = ItemFor(items, "shards/m1/b.0-12");
  EXPECT_EQ(b1.avatar, "kenji");
  EXPECT_EQ(b1.frames, "0:12");
  EXPECT_EQ(b1.subject, "k");
  EXPECT_EQ(b1.task, "");
  EXPECT_EQ(b1.fps, 50);
  EXPECT_TRUE(Has(mk,
                  "$(EVAL)/models/m1/results.json: $(EVAL)/shards/m1/a.0-25/results.json "
                  "$(EVAL)/shards/m1/b.0-12/results.json\n"))
      << mk;
  EXPECT_TRUE(Has(mk, "\t$(CLI) merge --name m1 --out $(EVAL)/models/m1 ")) << mk;
  // Slurm: one items file per GT shard, every model of it.
  EXPECT_TRUE(Has(mk, "\nAE_SLURM_TASKS := 2\n")) << mk;
  const std::vector<ScoreItem> task1 = ReadScoreItems(dir + "/eval/slurm/task-1.items.json");
  ASSERT_EQ(task1.size(), 2u);
  EXPECT_EQ(task1[0].out, Named(dir + "/eval/shards/m1/b.0-12"));
  EXPECT_EQ(task1[1].out, Named(dir + "/eval/shards/m2/b.0-12"));
  EXPECT_EQ(OtherFiles(dir + "/eval", {"plan.mk", "batches", "slurm"}), std::vector<std::string>{});

  // The same inputs give the same bytes (Make sees no change), and the items
  // files are not rewritten.
  const auto items_time = fs::last_write_time(dir + "/eval/batches/avatar-0.items.json");
  RunBatchPlan(Plan(manifest, out));
  EXPECT_EQ(ReadAll(out), mk);
  EXPECT_EQ(fs::last_write_time(dir + "/eval/batches/avatar-0.items.json"), items_time);
}

TEST(BatchPlan, ShardsSplitEverySequence) {
  const std::string dir = test::FreshTmpDir("plan_shards");
  const std::string manifest = TwoByTwo(dir);
  const std::string out = dir + "/plan.mk";
  const BatchPlanResult r = RunBatchPlan(Plan(manifest, out, 10));
  EXPECT_EQ(r.shards, 5);  // a: 0-10 10-20 20-25; b: 0-10 10-12
  const std::string mk = ReadAll(out);
  EXPECT_EQ(ScoreRules(mk), 10) << mk;
  EXPECT_EQ(MergeRules(mk), 2) << mk;
  const std::vector<ScoreItem> items = PlanItems(dir);
  EXPECT_EQ(items.size(), 10u);
  for (const char* tag : {"a.0-10", "a.10-20", "a.20-25", "b.0-10", "b.10-12"}) {
    SCOPED_TRACE(tag);
    for (const char* m : {"m1", "m2"}) {
      EXPECT_TRUE(Has(mk, std::string("$(EVAL)/shards/") + m + "/" + tag + "/results.json: "))
          << mk;
      std::string range = std::string(tag).substr(2);
      range[range.find('-')] = ':';
      EXPECT_EQ(ItemFor(items, std::string(m) + "/" + tag).frames, range);
    }
  }
  // Each merge takes its model's shards in order.
  EXPECT_TRUE(Has(mk,
                  "$(EVAL)/models/m2/results.json: $(EVAL)/shards/m2/a.0-10/results.json "
                  "$(EVAL)/shards/m2/a.10-20/results.json $(EVAL)/shards/m2/a.20-25/results.json "
                  "$(EVAL)/shards/m2/b.0-10/results.json $(EVAL)/shards/m2/b.10-12/results.json\n"))
      << mk;

  // A shard at least as long as the sequence is the whole sequence.
  EXPECT_EQ(RunBatchPlan(Plan(manifest, out, 25)).shards, 2);
  EXPECT_EQ(ItemFor(PlanItems(dir), "m1/a.0-25").frames, "0:25");
  ExpectError([&] { RunBatchPlan(Plan(manifest, out, -1)); }, Error::Kind::kUsage,
              {"--shard-frames", "-1"});
}

TEST(BatchPlan, FramesRestrictTheRange) {
  const std::string dir = test::FreshTmpDir("plan_frames");
  WriteSequence(dir + "/gt/a.npy", 25);
  WriteSequence(dir + "/pred/copy/a.npy", 25);
  const std::string manifest =
      WriteManifest(dir, std::string("{") + kHead + ", " + kSequences + ", " + kModels + "}");
  const std::string out = dir + "/plan.mk";

  EXPECT_EQ(RunBatchPlan(Plan(manifest, out, 0, "5:17")).shards, 1);
  std::string mk = ReadAll(out);
  EXPECT_TRUE(Has(mk, "$(EVAL)/shards/copy/a.5-17/results.json: ")) << mk;
  EXPECT_EQ(ItemFor(PlanItems(dir), "copy/a.5-17").frames, "5:17");
  EXPECT_EQ(ScoreRules(mk), 1);
  EXPECT_EQ(MergeRules(mk), 1);

  EXPECT_EQ(RunBatchPlan(Plan(manifest, out, 10, "5:17")).shards, 2);
  mk = ReadAll(out);
  EXPECT_EQ(ItemFor(PlanItems(dir), "copy/a.5-15").frames, "5:15");
  EXPECT_EQ(ItemFor(PlanItems(dir), "copy/a.15-17").frames, "15:17");
  EXPECT_EQ(ScoreRules(mk), 2);

  EXPECT_EQ(RunBatchPlan(Plan(manifest, out, 0, "20:")).shards, 1);
  EXPECT_EQ(ItemFor(PlanItems(dir), "copy/a.20-25").frames, "20:25");

  // Outside the sequence, or not a range: errors, and the old fragment stays.
  const std::string before = ReadAll(out);
  ExpectError([&] { RunBatchPlan(Plan(manifest, out, 0, "20:30")); }, Error::Kind::kUsage,
              {"20:30", Named(dir + "/gt/a.npy"), "25"});
  ExpectError([&] { RunBatchPlan(Plan(manifest, out, 0, "30:")); }, Error::Kind::kUsage,
              {"30:", Named(dir + "/gt/a.npy")});
  ExpectError([&] { RunBatchPlan(Plan(manifest, out, 0, "7")); }, Error::Kind::kUsage,
              {"--frames", "'7'"});
  EXPECT_EQ(ReadAll(out), before);
  EXPECT_EQ(OtherFiles(dir, {"plan.mk", "m.json", "gt", "pred", "batches", "slurm"}),
            std::vector<std::string>{});
}

TEST(BatchPlan, MissingPredictionIsAnErrorNamingIt) {
  const std::string dir = test::FreshTmpDir("plan_missing");
  const std::string manifest = TwoByTwo(dir);
  const std::string pred = Named(dir + "/pred/m2/b.npy");
  fs::remove(pred);
  const std::string out = dir + "/eval/plan.mk";
  ExpectError([&] { RunBatchPlan(Plan(manifest, out)); }, Error::Kind::kIo, {pred, "missing"});
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir + "/eval") && !fs::is_empty(dir + "/eval"));

  // A missing GT too; an old fragment is left as it was.
  WriteText(out, "# old\n");
  fs::remove(dir + "/gt/a.npy");
  ExpectError([&] { RunBatchPlan(Plan(manifest, out)); }, Error::Kind::kIo,
              {Named(dir + "/gt/a.npy"), "missing"});
  EXPECT_EQ(ReadAll(out), "# old\n");
  EXPECT_EQ(OtherFiles(dir + "/eval", {"plan.mk"}), std::vector<std::string>{});
}

TEST(BatchPlan, PredictionOfAnotherLengthIsAnErrorNamingBoth) {
  const std::string dir = test::FreshTmpDir("plan_length");
  const std::string manifest = TwoByTwo(dir);
  const std::string pred = Named(dir + "/pred/m1/a.npy");
  WriteSequence(pred, 24);
  const std::string out = dir + "/eval/plan.mk";
  ExpectError([&] { RunBatchPlan(Plan(manifest, out)); }, Error::Kind::kInput,
              {pred, "24", "25", Named(dir + "/gt/a.npy")});
  EXPECT_FALSE(fs::exists(out));
  // Also when only a later shard's range would be affected.
  ExpectError([&] { RunBatchPlan(Plan(manifest, out, 10, "0:10")); }, Error::Kind::kInput,
              {pred, "24", "25"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(BatchPlan, NamesInputsRelativeToTheWorkingFolderWhenUnderIt) {
  const std::string dir = test::FreshTmpDir("plan_names");
  const std::string manifest = TwoByTwo(dir);
  fs::create_directories(dir + "/sub");
  {
    InFolder in(dir);
    RunBatchPlan(Plan("m.json", "eval/plan.mk"));
  }
  std::string mk = ReadAll(dir + "/eval/plan.mk");
  EXPECT_TRUE(
      Has(mk, "$(EVAL)/shards/m1/a.0-25/results.json: gt/a.npy pred/m1/a.npy $(SETTINGS)\n"))
      << mk;
  EXPECT_TRUE(Has(mk, "\t$(CLI) score --items eval/batches/avatar-0.items.json ")) << mk;
  ScoreItem it = ItemFor(PlanItems(dir + "/eval"), "m2/b.0-12");
  EXPECT_EQ(it.gt, "gt/b.npy");
  EXPECT_EQ(it.pred, "pred/m2/b.npy");
  EXPECT_EQ(it.out, "eval/shards/m2/b.0-12");
  {
    InFolder in(dir + "/sub");  // the inputs are outside: absolute paths
    RunBatchPlan(Plan("../m.json", "plan.mk"));
  }
  mk = ReadAll(dir + "/sub/plan.mk");
  const std::string abs = fs::absolute(dir).lexically_normal().string();
  EXPECT_TRUE(Has(mk, "$(EVAL)/shards/m1/a.0-25/results.json: " + abs + "/gt/a.npy ")) << mk;
  it = ItemFor(PlanItems(dir + "/sub"), "m2/b.0-12");
  EXPECT_EQ(it.pred, abs + "/pred/m2/b.npy");
  EXPECT_EQ(it.out, "shards/m2/b.0-12");
}

TEST(BatchPlan, FreeTextLabelsReachTheItemsAsTheyAre) {
  const std::string dir = test::FreshTmpDir("plan_quotes");
  WriteSequence(dir + "/gt/a.npy", 5);
  WriteSequence(dir + "/pred/copy/a.npy", 5);
  const std::string manifest = OneSequence(dir, R"json({"id": "a", "avatar": "amara",
      "gt": "gt/a.npy", "subject": "O'Brien", "task": "picture description ($5; a&b)"})json");
  const std::string out = dir + "/plan.mk";
  RunBatchPlan(Plan(manifest, out));
  const std::string mk = ReadAll(out);
  const ScoreItem it = ItemFor(PlanItems(dir), "copy/a.0-5");
  EXPECT_EQ(it.subject, "O'Brien");
  EXPECT_EQ(it.task, "picture description ($5; a&b)");
  EXPECT_EQ(ScoreRules(mk), 1);
  // A label with a line break cannot be a table cell.
  const std::string bad =
      OneSequence(dir, R"({"id": "a", "avatar": "amara", "gt": "gt/a.npy", "task": "two\nlines"})");
  ExpectError([&] { RunBatchPlan(Plan(bad, out)); }, Error::Kind::kInput, {"task", "line break"});
  EXPECT_EQ(ReadAll(out), mk);
}

TEST(BatchPlan, BadManifestIsAnErrorAndWritesNothing) {
  const std::string dir = test::FreshTmpDir("plan_bad_manifest");
  const std::string manifest = OneSequence(dir, R"({"id": "a b", "avatar": "amara", "gt": "x"})");
  const std::string out = dir + "/eval/plan.mk";
  ExpectError([&] { RunBatchPlan(Plan(manifest, out)); }, Error::Kind::kInput,
              {manifest, "sequences[0].id"});
  EXPECT_FALSE(fs::exists(out));
  ExpectError([&] { RunBatchPlan(Plan("", out)); }, Error::Kind::kUsage, {"--manifest"});
  ExpectError([&] { RunBatchPlan(Plan(manifest, "")); }, Error::Kind::kUsage, {"--out"});
}

}  // namespace
}  // namespace ae
