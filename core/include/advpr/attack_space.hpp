// Where an attack works: on descriptors (feature space) or on query images
// (image space). Parsed from a manifest's attacks.space once, into this enum.
#pragma once
#include <advpr/enum_names.hpp>

namespace advpr {

enum class AttackSpace { Feature = 1, Image = 2, Both = 3 };
bool supports(AttackSpace declared, AttackSpace wanted);
const char* toString(AttackSpace space);  // "feature", "image", "both"

}  // namespace advpr

ADVPR_ENUM_NAMES(AttackSpace, {AttackSpace::Feature, "feature"}, {AttackSpace::Image, "image"}, {AttackSpace::Both, "both"});
