#include "work_cell_pair.hpp"

#include "recal/geometry/backproject.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::peers {

WorkCellPair make_work_cell_pair(const std::string& motion, unsigned seed) {
  const sim::ScenarioResult scenario = sim::make_scenario("camera-bump", motion, seed);
  WorkCellPair pair;
  pair.calibration = scenario.reference.calibration;
  pair.reference = backproject(scenario.reference.frames.front().frame, pair.calibration);
  pair.moved = backproject(scenario.current.frames.front().frame, scenario.current.calibration);
  pair.T_reference_moved = scenario.T_reference_current;
  return pair;
}

}  // namespace recal::peers
