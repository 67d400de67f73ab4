// Internal to libadvpr_core: what a paradigm unit's part carries (run/studies/paradigm.cpp).
#pragma once
#include "loop/paradigm.hpp"
#include "record/packed_array.hpp"

#include <string>
#include <vector>

namespace advpr {

struct ParadigmPart {  // one descriptor's cells, per method, for the unit's trials
  std::vector<std::string> methods;
  std::vector<CellResult> cells;
};

// A cell's trials go as their keys and their values packed: a trial's NaN
// keeps its sign bit (a CBOR number would not), so a sharded run's files
// match a single process's byte for byte.
void to_json(Json& j, const CellResult& cell);
void from_json(const Json& j, CellResult& cell);
ADVPR_JSON_FIELDS(ParadigmPart, methods, cells)

}  // namespace advpr
