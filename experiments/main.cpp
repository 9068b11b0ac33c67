// The torsomorph command.

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "core/errors.h"
#include "experiments/bench.h"
#include "experiments/demo.h"

int main(int argc, char** argv) {
  CLI::App app{"torsomorph: personalized torso skeleton models of scoliosis patients from biplanar radiographs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "torsomorph 0.1.0");

  torsomorph::DemoOptions demo;
  std::string demo_out = "out/demo";
  CLI::App* demo_cmd = app.add_subcommand("demo", "Solve the 17-vertebra spine chain pulled into a scoliosis and write the result");
  demo_cmd->add_option("--out", demo_out, "output folder (written atomically)")->capture_default_str();
  demo_cmd->add_option("--apex-weight", demo.apex_rotation_weight, "apex rotation weight [N m/rad]")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  demo_cmd->add_option("--stiffness-scale", demo.joint_stiffness_scale, "factor on every joint stiffness")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  demo_cmd->add_option("--max-iterations", demo.max_iterations, "Newton iteration budget")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  demo_cmd->add_flag("--quiet", demo.quiet, "no progress output");

  torsomorph::BenchOptions bench;
  CLI::App* bench_cmd = app.add_subcommand("bench", "Print solver timings per Newton iteration and per phase");
  bench_cmd->add_option("--chain-repeats", bench.chain_repeats, "solves of the spine chain")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--bodies", bench.random_bodies, "bodies of the random system")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000000));
  bench_cmd->add_option("--random-repeats", bench.random_repeats, "solves of the random system")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);

  bench_cmd->add_option("--tissue-sizes", bench.tissue_sizes, "approximate tetrahedron counts of the soft-tissue runs")
      ->capture_default_str();
  bool no_chain = false, no_random = false;
  bench_cmd->add_flag("--no-chain", no_chain, "skip the spine chain");
  bench_cmd->add_flag("--no-random", no_random, "skip the random multibody system");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*demo_cmd) return torsomorph::run_demo(demo_out, demo);
    if (*bench_cmd) {
      bench.chain = !no_chain;
      bench.random = !no_random;
      torsomorph::run_bench(bench, std::cout);
      return 0;
    }
  } catch (const torsomorph::InputError& e) {
    std::fprintf(stderr, "torsomorph: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torsomorph: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
