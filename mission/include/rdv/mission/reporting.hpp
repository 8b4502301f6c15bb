#pragma once

// Reports of evaluations: the paper's reference numbers, the Fig. 5-style table, JSON, and
// gnuplot plots (JSON for programs, a plain table for people, CSV + PNG).

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rdv/mission/evaluation.hpp"
#include "rdv/planner/policy.hpp"

namespace rdv::mission {

/// The paper's reported results for one scenario, from scenarios/reference/paper_results.json
/// (the "scenarios.<name>" object); nullopt when the file or the scenario is missing.
std::optional<nlohmann::json> load_paper_reference(const std::filesystem::path& file, const std::string& scenario);

/// The paper's Fig. 5 column for `delta` ("by_delta" key equal to delta within 1e-9).
std::optional<nlohmann::json> paper_row(const nlohmann::json& reference, double delta);

/// The Fig. 5 rows (failure rate + Wilson 95 %, time over successes and its overhead against
/// the best-range tour, distance and its overhead against the tour length, rendezvous), the
/// LP's planned risk and expected time, off-model share and mean UGV match; with a `paper`
/// column when given.
std::string format_evaluation_table(const EvalSummary& s, const TourBaseline& base, const planner::PolicyInfo* planned,
                                    const nlohmann::json* paper);

nlohmann::json to_json(const EvalSummary& s, const TourBaseline& base, const planner::PolicyInfo* planned);

/// Runs `gnuplot script`; returns false (and leaves the script) when gnuplot fails.
bool run_gnuplot(const std::filesystem::path& script);

/// Quotes a string for a gnuplot script.
std::string gnuplot_quote(const std::string& s);

}  // namespace rdv::mission
