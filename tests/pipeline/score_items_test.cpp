// `score --items`: many items in one process give each item the folder a
// separate `score` gives it; --skip-fresh redoes exactly the stale items;
// a bad items file is one error naming the file, item and field.
#include "pipeline/scoring/score_items.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "decoder/error.h"
#include "tests/test_dirs.h"
#include "tests/test_folders.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Demo(const std::string& rel) { return std::string(AE_ASSET_DIR) + "/demo/" + rel; }

ScoreItem Item(const std::string& dir, const std::string& avatar, const std::string& seq,
               const std::string& model, const std::string& frames) {
  ScoreItem it;
  it.avatar = avatar;
  it.gt = Demo("gt/" + seq + ".npy");
  it.pred = Demo("predictions/" + model + "/" + seq + ".npy");
  it.frames = frames;
  it.name = model;
  it.id = seq;
  it.subject = avatar;
  it.task = "t";
  it.fps = 100;
  it.out = dir + "/items/" + model + "/" + seq;
  return it;
}

ScoreJobOptions Shared(const std::string& dir) {
  ScoreJobOptions o;
  o.detector = "oracle";
  o.cache_dir = dir + "/cache";
  o.render.threads = 2;
  o.summary.bootstrap.resamples = 50;
  return o;
}

std::vector<ScoreItem> Items(const std::string& dir) {
  return {Item(dir, "kenji", "kenji_descriptive", "delay_80ms", "600:620"),
          Item(dir, "amara", "amara_conversation", "noise_0.05", "610:625"),
          Item(dir, "kenji", "kenji_conversation", "smooth_s4", "600:610")};
}

TEST(ScoreItems, EveryItemMatchesItsOwnScoreRun) {
  const std::string dir = test::FreshTmpDir("items_match");
  const std::vector<ScoreItem> items = Items(dir);
  WriteScoreItems(dir + "/items.json", items);
  EXPECT_EQ(ReadScoreItems(dir + "/items.json").size(), items.size());
  ScoreItemsOptions o;
  o.items = dir + "/items.json";
  o.shared = Shared(dir);
  int calls = 0;
  const ScoreItemsResult r =
      RunScoreItems(o, [&](int, int n, const ScoreItem&, const ScoreJobResult* res) {
        EXPECT_EQ(n, 3);
        EXPECT_NE(res, nullptr);
        ++calls;
      });
  EXPECT_EQ(r.scored, 3);
  EXPECT_EQ(r.frames, 20 + 15 + 10);
  EXPECT_EQ(calls, 3);
  for (size_t k = 0; k < items.size(); ++k) {
    ScoreJobOptions s = Shared(dir);
    s.cache_dir = dir + "/cache_single_" + std::to_string(k);
    s.avatar = items[k].avatar;
    s.gt = items[k].gt;
    s.pred = items[k].pred;
    s.frames = items[k].frames;
    s.model_name = items[k].name;
    s.sequence_id = items[k].id;
    s.subject = items[k].subject;
    s.task = items[k].task;
    s.out = dir + "/single_" + std::to_string(k);
    RunScoreJob(s);
    test::ExpectSameFolder(s.out, items[k].out);
  }
}

TEST(ScoreItems, SkipFreshRedoesOnlyStaleItems) {
  const std::string dir = test::FreshTmpDir("items_fresh");
  std::vector<ScoreItem> items = Items(dir);
  // Its own copy of one prediction, so the test can make it newer.
  fs::create_directories(dir + "/pred");
  fs::copy_file(items[1].pred, dir + "/pred/p.npy");
  items[1].pred = dir + "/pred/p.npy";
  WriteScoreItems(dir + "/items.json", items);
  std::ofstream(dir + "/settings") << "flags\n";
  ScoreItemsOptions o;
  o.items = dir + "/items.json";
  o.shared = Shared(dir);
  o.skip_fresh = true;
  o.newer_than = {dir + "/settings"};
  EXPECT_EQ(RunScoreItems(o).scored, 3);
  const auto t0 = fs::last_write_time(items[0].out + "/results.json");
  const ScoreItemsResult again = RunScoreItems(o);
  EXPECT_EQ(again.scored, 0);
  EXPECT_EQ(again.fresh, 3);
  EXPECT_EQ(fs::last_write_time(items[0].out + "/results.json"), t0);
  // A newer prediction makes its item stale; newer settings make all stale.
  fs::last_write_time(items[1].pred, fs::file_time_type::clock::now() + std::chrono::seconds(5));
  EXPECT_EQ(RunScoreItems(o).scored, 1);
  fs::last_write_time(dir + "/settings",
                      fs::file_time_type::clock::now() + std::chrono::seconds(10));
  EXPECT_EQ(RunScoreItems(o).scored, 3);
}

void ExpectItemsError(const std::string& text, const std::string& expected) {
  const std::string dir = test::FreshTmpDir("items_bad");
  std::ofstream(dir + "/items.json") << text;
  try {
    ReadScoreItems(dir + "/items.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_EQ(std::string(e.what()), dir + "/items.json" + expected);
  }
}

TEST(ScoreItems, ABadItemsFileNamesTheItemAndField) {
  const std::string head = R"({"schema": "avatar-eval/score-items", "version": 1, "items": )";
  ExpectItemsError("{", ": not valid JSON (byte 2)");
  ExpectItemsError(R"({"schema": "x", "version": 1, "items": []})",
                   ": schema: expected \"avatar-eval/score-items\"");
  ExpectItemsError(head + R"([{"avatar": "a", "gt": "g", "out": "o"}]})",
                   ": items[0].pred: required");
  ExpectItemsError(head + R"([{"avatar": "a", "gt": "g", "pred": "p", "out": "o", "fps": -1}]})",
                   ": items[0].fps = -1: must be >= 0");
  ExpectItemsError(head + R"([{"avatar": "a", "gt": "g", "pred": "p", "out": "o", "fsp": 1}]})",
                   ": items[0].fsp: unknown field");
  try {
    ScoreItemsOptions o;
    o.items = test::FreshTmpDir("items_missing") + "/none.json";
    RunScoreItems(o);
    ADD_FAILURE() << "a missing items file was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
  }
}

TEST(ScoreItems, AFailingItemNamesItselfAndKeepsTheItemsBefore) {
  const std::string dir = test::FreshTmpDir("items_fail");
  std::vector<ScoreItem> items = Items(dir);
  items[1].pred = dir + "/missing.npy";
  WriteScoreItems(dir + "/items.json", items);
  ScoreItemsOptions o;
  o.items = dir + "/items.json";
  o.shared = Shared(dir);
  try {
    RunScoreItems(o);
    ADD_FAILURE() << "a missing prediction was scored";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/items.json: items[1] ("), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(items[0].out + "/results.json"));
  EXPECT_FALSE(fs::exists(items[1].out));
  EXPECT_FALSE(fs::exists(items[2].out));
}

}  // namespace
}  // namespace ae
