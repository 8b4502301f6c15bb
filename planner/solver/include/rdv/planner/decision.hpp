#pragma once

#include <array>
#include <memory>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "rdv/common/rendezvous.hpp"
#include "rdv/planner/policy.hpp"

namespace rdv::planner {

/// A live decision point (docs/solver.md, "Decision service").
struct Situation {
  int k = 0;               ///< tour index the UAV stands on
  double energy_j = 0.0;   ///< measured battery energy
  common::UgvState ugv;    ///< continuous road position + heading task
  double u = 0.0;          ///< uniform number in [0, 1) for the randomized choice
  /// For policies built with interpolated battery levels: a uniform number in [0, 1) that rounds
  /// the energy up with probability frac(e (B-1) / E), as the model's own transitions do, so the
  /// live process visits the states the model planned for. Negative: always floor.
  double level_u = -1.0;
};

struct Decision {
  Action action = Action::kForwardBe;
  std::array<double, kNumActions> probabilities{};
  int k = 0;
  int battery_level = 0;       ///< the live energy floored to a level
  int state = -1;              ///< the built state used (-1: none)
  int ugv_g = -1;              ///< the built UGV state matched (-1: none with this heading)
  double ugv_match_m = 0.0;    ///< road distance from the live UGV to the matched built one
  bool off_model = false;      ///< the live situation maps to no built state
  std::optional<common::RendezvousPoint> rendezvous;  ///< from the live positions
};

/// Maps live situations to actions through a policy. The planner process, the CLI and the
/// simulators all decide through this one class.
class DecisionService {
 public:
  explicit DecisionService(std::shared_ptr<const Policy> policy);

  /// Throws InputError for a situation outside the scenario (k out of range, bad u, NaN energy).
  /// `trees`: the calling thread's cache of shortest-path trees of the policy's road graph (the
  /// same decision, without building the tree from the live UGV position again); null, or a
  /// cache of another graph: the tree is built.
  Decision decide(const Situation& s, common::PathTreeCache* trees = nullptr) const;

  const Policy& policy() const { return *policy_; }

 private:
  /// The nearest built UGV state of epoch k with the live heading task (-1: none), and its
  /// road distance: the lowest g among the nearest, as a scan in g order would find it.
  std::pair<int, double> nearest_ugv(int k, const common::UgvState& live, const common::ShortestPathTree& tree) const;

  std::shared_ptr<const Policy> policy_;
  /// Built UGV states of one (k, heading task): those inside an edge by (lower node, upper
  /// node) with their offsets from the lower node sorted, and those at a node.
  struct EpochIndex {
    std::map<std::pair<int, int>, std::vector<std::pair<double, int>>> on_edge;
    std::map<int, int> at_node;
  };
  std::vector<std::vector<EpochIndex>> index_;  ///< [k][heading task]
  std::vector<common::LegDistances> legs_;     ///< [k]: the rendezvous point's UAV distances of leg k
};

/// JSON forms used by `rdv_plan decide` and the planner process.
Situation situation_from_json(const nlohmann::json& j, const common::World& world);
nlohmann::json to_json(const Decision& d, const Policy& p);

}  // namespace rdv::planner
