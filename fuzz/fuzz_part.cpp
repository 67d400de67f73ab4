// The part reader and the studies' part checks on arbitrary part bodies (the
// envelope's checksum filled in, so the bytes reach the decoder and the
// checks rather than stopping at a checksum mismatch).
#include "fuzz_support.hpp"

#include "run/part.hpp"
#include "run/study.hpp"

#include <cstdint>
#include <string>

namespace {

// The plan of tests/part_check_test.cpp: two ablation jobs over three queries, one paradigm method.
const advpr::RunPlan& plan() {
  static const advpr::RunPlan run = [] {
    advpr::RunPlan r;
    r.id.result_hash = "result";
    r.id.inputs_hash = "inputs";
    r.shapes["attack_ablation"] = advpr::Json{{"groups", {"clean", "flat"}}, {"fractions", {0.5}}, {"trials", 1},
                                              {"descriptors", 1},          {"query_frames", 3},   {"image_space", false}};
    r.shapes["paradigm"] = advpr::Json{{"methods", {"baseline"}}, {"query_frames", 5}};
    r.shapes["detector_evaluation"] = advpr::Json::object();
    return r;
  }();
  return run;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  fuzz::expectCleanErrors([&] {
    const advpr::Part part = advpr::partFromBytes(advpr::partEnvelope(body), "fuzz.part");
    const advpr::WorkUnit unit{part.unit, part.study, 0, 0, 2, 1.0};
    (void)advpr::studyNamed(part.study).problemIn(plan(), unit, part);
  });
  return 0;
}
