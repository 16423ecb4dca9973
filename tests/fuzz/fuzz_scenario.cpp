// libFuzzer target: the scenario parser (docs/reliability.md "Fuzzing"). Input: scenario TOML.
// A scenario that loads is also built (its robot, controller, sensor and simulation); it is not
// run (its work bounds are checked by run(), before anything is written).

#include <opspace/studies/scenario.hpp>
#include <opspace/studies/scenario_simulation.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;
  const std::string path = opspace::fuzz::writeInput(data, size, ".toml");
  opspace::fuzz::expectOnlyOpspaceErrors("scenario", [&] {
    opspace::studies::Scenario sc = opspace::studies::loadScenario(path);
    const opspace::studies::ScenarioSimulation sim(std::move(sc));
    (void)sim;
  });
  return 0;
}
