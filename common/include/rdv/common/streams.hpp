#pragma once

#include <cstdint>

#include "rdv/common/energy_model.hpp"
#include "rdv/common/rng.hpp"

namespace rdv::common {

/// The random streams of one trial (docs/simulation.md, "Random streams"). Every draw of trial t is a pure function of
/// (seed, t, stream), so a trial is reproducible alone, in parallel, or across processes
/// (the distributed UAV agent draws its legs with the same function).
///
/// Leg streams: leg j is the j-th leg the UAV flies in the trial, counted from 0; a forward
/// action flies one leg (a -> a'), a rendezvous two (a -> p, then p -> a').
inline constexpr std::uint64_t kDecisionStreamBase = 1ULL << 32;
inline constexpr std::uint64_t kLevelStreamBase = 2ULL << 32;

/// The random inputs (weight, wind) of leg j of trial t.
inline LegDraw leg_draw(const EnergyParams& p, std::uint64_t seed, std::uint64_t trial, std::uint64_t leg) {
  CounterRng rng(seed, trial, leg);
  return draw_leg(p, rng);
}

/// The uniform number u in [0, 1) used to sample the policy's action at tour node k of trial t.
inline double decision_uniform(std::uint64_t seed, std::uint64_t trial, int k) {
  CounterRng rng(seed, trial, kDecisionStreamBase + static_cast<std::uint64_t>(k));
  return rng.uniform();
}

/// The uniform number used to round the measured energy to a battery level at tour node k of
/// trial t, for policies built with interpolated battery levels (Situation::level_u).
inline double level_uniform(std::uint64_t seed, std::uint64_t trial, int k) {
  CounterRng rng(seed, trial, kLevelStreamBase + static_cast<std::uint64_t>(k));
  return rng.uniform();
}

}  // namespace rdv::common
