// Internal to libadvpr_core: an experiment kind as the run stage sees it.
// A study plans a run's work units, computes them into parts, merges the
// parts and writes its results; the stage (plan.cpp, execute.cpp, merge.cpp)
// only loops over the registered studies. Each kind is one file under
// run/studies/ and one line in studies.cpp (docs/architecture.md).
#pragma once
#include <advpr/detector.hpp>

#include "config/manifest.hpp"
#include "db/results_db.hpp"
#include "describe/run_inputs.hpp"
#include "loop/shared_images.hpp"
#include "run/part.hpp"
#include "run/plan.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace advpr {

struct MethodFactory;

// Shared by the studies' cost estimates (only the balance between shards depends on them).
// Work is cut into this many blocks per descriptor, whatever the number of
// processes: enough units to keep 8+ ranks busy on a one-descriptor run, few
// enough that a part's fixed cost stays small.
constexpr int kUnitBlocks = 8;
// An image-space step attacks and describes an image: roughly this many
// feature-space steps (measured on the Corridor CNN manifests).
constexpr double kImageStepCost = 200.0;
inline double stepCost(const Manifest& m) { return m.attacks.space == AttackSpace::Image ? kImageStepCost : 1.0; }

// One descriptor group's loaded inputs, shared by the group's units.
struct StudyInputs {
  const RunPlan& run;
  const Manifest& manifest;  // cut to the group's descriptor (all of them for descriptor -1)
  const RunInputs& inputs;
  const std::vector<MethodFactory>& methods;  // built when a study of the group needsMethods()
  Registry& registry;
  std::ostream* log;
  // Image space: attacked images kept across this run's descriptor groups in this process.
  SharedAttackedImages* shared_images = nullptr;
};

using UnitProgress = std::function<void(int done, int count)>;

struct UnitOutcome {
  PartPayload payload;
  long long steps = 0;  // what the unit computed: query steps, ablation samples, scored queries
};

// What a study's merge adds to the run: its part of the printed summary and the record's steps.
struct StudyOutput {
  std::string table;
  long long steps = 0;
};

// Receives the run's parts of one study in plan order, then writes the results.
class StudyMerge {
 public:
  virtual ~StudyMerge() = default;
  virtual void add(const WorkUnit& unit, const Part& part) = 0;
  virtual StudyOutput write() = 0;
};

class Study {
 public:
  virtual ~Study() = default;
  // The unit kind, and the experiment kind (manifest `kind:`) whose record counts its steps.
  virtual const char* name() const = 0;
  // Does a run of this manifest have units of this study?
  virtual bool runsIn(const Manifest& m) const = 0;
  // Appends the run's units, each with a relative cost estimate (only the balance between shards depends on it).
  virtual void planUnits(const Manifest& m, std::size_t queries, std::vector<WorkUnit>& units) const = 0;
  virtual bool needsMethods() const = 0;
  // The manifest cut to what this study's units read, every other section
  // at its default: sweep points whose cuts (and the bytes those name) agree
  // share its units, computed once (WorkUnit::shared). nullopt: its units
  // read the whole manifest, and every point computes its own.
  virtual std::optional<Manifest> sharedInputs(const Manifest&) const { return std::nullopt; }
  // What its parts must hold in this run (plan.json "shapes"), for problemIn.
  virtual Json shape(const Manifest& m, std::size_t queries) const = 0;
  // Why `part` cannot be `unit`'s: an index, a length or a name that does not
  // fit the plan (run.shapes[name()]); "" when it fits. A part is checked
  // before it is resumed from or merged, so a bad one never reaches a writer.
  virtual std::string problemIn(const RunPlan& run, const WorkUnit& unit, const Part& part) const = 0;
  // Computes one unit of the group `in` was loaded for, reporting (done, count)
  // of its trials or jobs; its part is written when it returns.
  virtual UnitOutcome execute(const StudyInputs& in, const WorkUnit& unit, const UnitProgress& progress) const = 0;
  virtual std::unique_ptr<StudyMerge> merger(const RunPlan& run) const = 0;
  // The files its merge writes in the run's folder (a run that is cleared or
  // replaced loses them, and a folder holding them is advpr's).
  virtual std::vector<std::string> resultFiles() const = 0;
  // The database's tables of its result files (`advpr db add` fills them, `advpr db query NAME` reads them).
  virtual db::ResultTables databaseTables() const = 0;
  virtual Json payloadJson(const PartPayload& payload) const = 0;
  virtual PartPayload payloadFrom(const Json& j, const std::filesystem::path& file) const = 0;
};

// The skeleton every study shares: its parts carry one `Payload` type,
// written to and read from a part's JSON by the type's to_json/from_json
// (ADVPR_JSON_FIELDS in the study's file; large arrays as PackedArray), with
// typed access to a part's payload.
template <typename Payload>
class StudyOf : public Study {
 public:
  Json payloadJson(const PartPayload& payload) const final { return Json(payloadOf(payload)); }
  PartPayload payloadFrom(const Json& j, const std::filesystem::path& file) const final {
    try {
      return j.get<Payload>();
    } catch (const Error& e) {  // a PackedArray of the wrong length: name the file (Json's errors are named by readPart)
      fail("{}: {}", file.string(), e.what());
    }
  }
  static const Payload& payloadOf(const Part& part) { return payloadOf(part.payload); }
  static const Payload& payloadOf(const PartPayload& payload) {
    if (const auto* p = std::any_cast<Payload>(&payload)) return *p;
    fail("internal: a part's payload is not this study's type");
  }
};

// The registered studies, in the order their results are written.
const std::vector<const Study*>& studies();
// Adds a study after the kernel's own (an experiment kind defined outside
// run/studies/, e.g. by a test). Fails on a taken name.
void registerStudy(const Study& study);
// Every registered study's database tables, in order.
db::ResultTables studyTables();
// Fails naming `where` (a plan or part file) and the known studies when none has that name.
const Study& studyNamed(const std::string& name, const std::string& where = "internal");

}  // namespace advpr
