// The results database's record reader (db/run_row.hpp): a record.json of
// the wrong shape or types is refused by name, before SQLite sees a value.
#include "db/run_row.hpp"

#include <advpr/error.hpp>

#include <gtest/gtest.h>

namespace {

std::string errorOf(const std::string& text) {
  try {
    (void)advpr::db::parseRunRecord(text, "runs/x/record.json", "x");
  } catch (const advpr::Error& e) {
    return e.what();
  }
  return "";
}

const std::string kHashes =
    R"("complete": true, "result_hash": "r", "inputs_hash": "i", "manifest_hash": "m", "resolved_manifest": "name: study\nkind: paradigm\n")";

TEST(RunRecord, ReadsEachFieldWithItsType) {
  const auto row = advpr::db::parseRunRecord(
      "{" + kHashes + R"(, "seed": 7, "trials": 20, "seconds": 1.5, "dataset": {"name": "corridor", "unit": "frames"}})",
      "record.json", "run000");
  EXPECT_EQ(row.name, "study");
  EXPECT_EQ(row.seed, 7);
  EXPECT_EQ(row.trials, 20);
  EXPECT_DOUBLE_EQ(row.seconds, 1.5);
  EXPECT_EQ(row.dataset, "corridor");
  EXPECT_EQ(row.unit, "frames");
  EXPECT_EQ(advpr::db::parseRunRecord("{" + kHashes + R"(, "resolved_manifest": "kind: x"})", "r.json", "run003").name,
            "run003");
}

TEST(RunRecord, RefusesWrongShapesAndTypesByName) {
  EXPECT_NE(errorOf("[1, 2]").find("runs/x/record.json: a run record is a JSON object, this is array"), std::string::npos);
  EXPECT_NE(errorOf(R"({"complete": true, "result_hash": "r"})").find("no 'inputs_hash'; it was written by an older advpr"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"complete": "yes"})").find("'complete' is \"yes\", not true or false"), std::string::npos);
  // An unfinished run's record is not read further: it is skipped, not refused.
  EXPECT_FALSE(advpr::db::parseRunRecord(R"({"complete": false, "seed": "x"})", "r.json", "run000").complete);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "seed": "3"})").find("'seed' is \"3\", not a whole number"), std::string::npos);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "trials": -1})").find("'trials' is -1"), std::string::npos);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "seed": 1e30})").find("'seed' is 1e+30"), std::string::npos);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "dataset": [1]})").find("'dataset' is array, not an object"), std::string::npos);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "dataset": {"name": 5}})").find("'name' is number, not a string"),
            std::string::npos);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "host": {}})").find("'host' is object, not a string"), std::string::npos);
  EXPECT_NE(errorOf("{" + kHashes + R"(, "seconds": "soon"})").find("'seconds' is \"soon\", not a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf("{\"a\": ").find("not valid JSON"), std::string::npos);
}

}  // namespace
