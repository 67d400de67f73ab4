// Deterministic random inputs shared by the tests and benchmarks (the same
// generators the installed conformance suite uses).
#pragma once
#include <advpr/conformance.hpp>

namespace test_support {
using advpr::conformance::randomImage;
using advpr::conformance::randomMatrix;
}  // namespace test_support
