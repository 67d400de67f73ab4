// Internal to libadvpr_core (and the in-tree tools and tests): a per-trial
// metric registered once, as OMPL's benchmark adds a run property through a
// hook. Computed from a trial's steps when it ends, it becomes a property of
// every trial of every method -- trials.csv, summary.csv (the mean over
// trials), results.json, the database's trials and metrics tables -- and,
// given a label, a row of table2.md's share table. Nothing else is edited.
#pragma once
#include "loop/trial_record.hpp"

#include <functional>
#include <string>
#include <vector>

namespace advpr {

struct TrialMetric {
  std::string name;         // the property key; must not be a built-in one
  std::string label;        // its row in table2.md ("" : none)
  bool percent = false;     // shown as a percentage there
  // The value of one trial from its scored steps, in order.
  std::function<double(const std::vector<StepRecord>& steps, const ParadigmInputs& in)> compute;
};

// Registers a metric for every later run (before runs start: the list is not locked).
// Fails on an empty name, a missing function or a name already registered.
void registerTrialMetric(TrialMetric metric);
// Removes a registered metric (a test's, when it is done); unknown names are ignored.
void unregisterTrialMetric(const std::string& name);
const std::vector<TrialMetric>& trialMetrics();

}  // namespace advpr
