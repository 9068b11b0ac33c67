#pragma once
/// @file
/// `torsomorph bench`: timings of the solver and its phases.

#include <ostream>

namespace torsomorph {

struct BenchOptions {
  int chain_repeats = 200;     ///< solves of the spine chain
  int random_bodies = 5000;    ///< bodies of the larger random system
  int random_repeats = 3;
};

/// Runs the benchmarks and prints a table per problem to `out`.
void run_bench(const BenchOptions& options, std::ostream& out);

}  // namespace torsomorph
