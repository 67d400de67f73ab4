// Internal to libadvpr_core: the keys of a run's random streams
// (docs/detectors.md, "What a plugin can draw").
//
// A plugin that can reproduce a stream of the simulation can read the truth
// through it: the true motion gives the position, the attack draws say which
// steps are attacked. So the generators handed to real plugins are keyed by
// what the robot knows (trial, step), under a key derived from the seed *and
// the query traverse's content*, which no plugin holds (it sees one query at
// a time); a plugin cannot brute-force a small seed from its generator. A
// sealed run keys the simulation's own streams the same way, so guessing the
// manifest's seed (1, 2, 3...) replays nothing either.
//
// Unsealed runs -- the paper's exact motion, where the commanded advances
// already give a detector the frame, so no real detector is judged fairly
// there -- keep the paper's streams keyed by the seed, so its manifests keep
// their numbers. In every run a real detector's generator is keyed by the
// step, never the frame; only a simulated one draws by place (the paper's
// common random numbers: it reads the ground truth anyway).
#pragma once
#include <advpr/hash.hpp>

#include <cstdint>
#include <string>

namespace advpr {

struct StreamKeys {
  std::uint64_t truth = 1;   // zones, attack draws and content, true motion, odometer, simulated detectors
  std::uint64_t plugin = 1;  // generators handed to real detectors and navigators (by trial and step)
};

// A sealed run is one that judges real detectors: realistic motion.

inline StreamKeys streamKeys(std::uint64_t seed, const std::string& query_content, bool sealed) {
  auto key = [&](const char* domain) {
    return Hasher().add(domain).add(std::to_string(seed)).add("|").add(query_content).value();
  };
  if (!sealed) return {seed, seed};
  return {key("advpr truth streams|"), key("advpr plugin streams|")};
}

}  // namespace advpr
