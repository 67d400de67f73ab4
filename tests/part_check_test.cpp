// Parts are checked before they are used (issue 24): a damaged, truncated,
// mislabelled or foreign part, or one whose indices or lengths do not fit
// the plan, is named as such and never reaches a writer.
#include "base/cbor_depth.hpp"
#include "run/part_check.hpp"
#include "run/studies/paradigm_part.hpp"
#include "run/study.hpp"
#include "loop/ablation.hpp"

#include <advpr/atomic_file.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;
using advpr::Json;

namespace {

struct PartCheckTest : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("advpr-part-check-" + std::to_string(::getpid()));
  advpr::RunPlan run;
  advpr::WorkUnit ablation{"ablation-d0-j0000-0002", "attack_ablation", 0, 0, 2, 1.0};
  advpr::WorkUnit paradigm{"paradigm-d0-t0000-0001", "paradigm", 0, 0, 1, 1.0};

  void SetUp() override {
    fs::create_directories(dir);
    run.output = dir;
    run.id.result_hash = "result";
    run.id.inputs_hash = "inputs";
    run.units = {ablation, paradigm};
    run.shapes["attack_ablation"] = Json{{"groups", {"clean", "flat"}}, {"fractions", {0.5}}, {"trials", 1},
                                         {"descriptors", 1},          {"query_frames", 3},   {"image_space", false}};
    run.shapes["paradigm"] = Json{{"methods", {"baseline"}}, {"query_frames", 5}};
  }
  void TearDown() override { fs::remove_all(dir); }

  advpr::Part part(const advpr::WorkUnit& unit, advpr::PartPayload payload, long long steps) const {
    advpr::Part p;
    p.unit = unit.id;
    p.study = unit.study;
    p.result_hash = run.id.result_hash;
    p.inputs_hash = run.id.inputs_hash;
    p.steps = steps;
    p.payload = std::move(payload);
    return p;
  }
  // Two jobs over three queries: the clean group, then the one attack at the one share.
  advpr::AblationResult ablationSamples() const {
    advpr::AblationResult a;
    a.descriptors = {"d"};
    a.groups = {"clean", "flat"};
    a.fractions = {0.5};
    for (int g = 0; g < 2; ++g)
      for (int q = 0; q < 3; ++q) a.samples.push_back({0, g, 0, 0, q, 1.0f});
    return a;
  }
  advpr::ParadigmPart paradigmCells(std::size_t errors) const {
    advpr::CellResult cell;
    cell.trials = {{{"steps", 5.0}, {"excluded_share", 0.0}}};
    cell.trial_steps = {errors};
    cell.errors.assign(errors, 0.5f);
    return {{"baseline"}, {cell}};
  }
  std::string problemOf(const advpr::WorkUnit& unit, const advpr::Part& p) const {
    const fs::path file = advpr::partFile(run, unit);
    advpr::writePart(file, p);
    const auto check = advpr::checkPart(run, unit, file);
    EXPECT_NE(check.part.has_value(), !check.problem.empty());
    return check.problem;
  }
};

}  // namespace

TEST_F(PartCheckTest, AGoodPartIsUsable) {
  EXPECT_EQ(problemOf(ablation, part(ablation, ablationSamples(), 6)), "");
  EXPECT_EQ(problemOf(paradigm, part(paradigm, paradigmCells(5), 5)), "");
}

TEST_F(PartCheckTest, IndicesAndLengthsOutsideThePlanAreNamed) {
  auto out_of_range = ablationSamples();
  out_of_range.samples[4].group = 7;  // crashed writeAblationResults before
  EXPECT_NE(problemOf(ablation, part(ablation, out_of_range, 6)).find("does not fit the plan"), std::string::npos);
  auto short_of_samples = ablationSamples();
  short_of_samples.samples.pop_back();
  EXPECT_NE(problemOf(ablation, part(ablation, short_of_samples, 5)).find("fewer than"), std::string::npos);
  auto other_groups = ablationSamples();
  other_groups.groups = {"clean", "random"};
  EXPECT_NE(problemOf(ablation, part(ablation, other_groups, 6)).find("attack groups"), std::string::npos);
  // A trial with fewer errors than its steps (merged with other numbers before).
  EXPECT_NE(problemOf(paradigm, part(paradigm, paradigmCells(4), 4)).find("trial 0 has 4 errors"), std::string::npos);
  EXPECT_NE(problemOf(paradigm, part(paradigm, paradigmCells(5), 9)).find("counts 9 steps"), std::string::npos);
}

TEST_F(PartCheckTest, DamagedTruncatedMislabelledAndForeignPartsAreNamed) {
  const fs::path file = advpr::partFile(run, ablation);
  advpr::writePart(file, part(ablation, ablationSamples(), 6));
  std::string bytes = advpr::readFile(file);
  for (std::size_t at : {bytes.size() / 2, bytes.size() - 3}) {  // any one flipped byte
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    advpr::writeFileAtomic(file, flipped);
    const auto check = advpr::checkPart(run, ablation, file);
    EXPECT_FALSE(check.part);
    EXPECT_TRUE(check.problem.find("damaged") != std::string::npos || check.problem.find("truncated") != std::string::npos)
        << check.problem;
  }
  advpr::writeFileAtomic(file, bytes.substr(0, bytes.size() / 3));
  EXPECT_NE(advpr::checkPart(run, ablation, file).problem.find("truncated"), std::string::npos);
  auto foreign = part(ablation, ablationSamples(), 6);
  foreign.result_hash = "another";
  EXPECT_NE(problemOf(ablation, foreign).find("foreign"), std::string::npos);
  // The paradigm unit's part under the ablation unit's name.
  advpr::writePart(file, part(paradigm, paradigmCells(5), 5));
  EXPECT_NE(advpr::checkPart(run, ablation, file).problem.find("mislabelled"), std::string::npos);
  // A part that is a link to a source with no end is named, not read until memory runs out (issue 41, finding 7).
  fs::remove(file);
  fs::create_symlink("/dev/zero", file);
  EXPECT_NE(advpr::checkPart(run, ablation, file).problem.find("gave more than 256 MiB without saying its size"),
            std::string::npos) << advpr::checkPart(run, ablation, file).problem;
  // Nested 200,000 deep, as the envelope and as a body with a valid checksum: refused before the recursive
  // reader overflows the stack (issue 41's CBOR part depth); a part's real nesting passes.
  fs::remove(file);
  const std::string deep = std::string(200000, '\x81') + '\x00';
  for (const std::string& bytes : {deep, advpr::partEnvelope(deep)}) {
    advpr::writeFileAtomic(file, bytes);
    EXPECT_NE(advpr::checkPart(run, ablation, file).problem.find("CBOR nested more than 64 levels deep"),
              std::string::npos) << advpr::checkPart(run, ablation, file).problem;
  }
  EXPECT_EQ(advpr::cborDepth(std::string("\x9f\x81\x81\x00\xff", 5)), 3);  // indefinite, then two definite arrays
  EXPECT_EQ(advpr::cborDepth(std::string("\xa1\x61k\x82\x01\x02", 6)), 2);  // {"k": [1, 2]}
  advpr::writePart(file, part(paradigm, paradigmCells(5), 5));
  // Set aside: out of the way of a good copy, kept for a look.
  const fs::path moved = advpr::setAside(run, file);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::exists(moved));
  EXPECT_EQ(advpr::checkPart(run, ablation, file).problem, "");  // absent now
}
