// The recalibrator and the monitor share ownership of their reference model: no way of building one leaves it
// pointing at a model that is gone (issue 19: `Recalibrator r(*load_reference_model(...))` used to dangle).

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <type_traits>

#include "recal/core/error.hpp"
#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "scenario_fixture.hpp"

namespace recal {
namespace {

using testing::make_pipeline_scenario;

// Neither a model nor a pointer to one turns into a recalibrator or a monitor behind the caller's back.
static_assert(!std::is_convertible_v<std::shared_ptr<const ReferenceModel>, Recalibrator>);
static_assert(!std::is_convertible_v<ReferenceModel, Recalibrator>);
static_assert(!std::is_convertible_v<std::shared_ptr<const ReferenceModel>, BumpMonitor>);
static_assert(!std::is_convertible_v<ReferenceModel, BumpMonitor>);

std::shared_ptr<const ReferenceModel> build_model(const testing::PipelineScenario& s) {
  return std::make_shared<const ReferenceModel>(s.scenario.reference.calibration,
                                                testing::frames_of(s.scenario.reference), ReferenceOptions{});
}

TEST(Ownership, ARecalibratorOutlivesTheScopeThatBuiltItsModel) {
  const auto s = make_pipeline_scenario("camera-bump", "x5", 7);
  std::optional<Recalibrator> shared;
  std::optional<Recalibrator> from_temporary;
  {
    std::shared_ptr<const ReferenceModel> model = build_model(s);
    shared.emplace(model);
    // The shape that dangled: a recalibrator built from the object a temporary pointer owns.
    from_temporary.emplace(*build_model(s));
  }  // the last pointer this scope held is gone; the recalibrators keep what they need
  const RecalibrationResult expected = Recalibrator(s.reference).recalibrate(s.current());
  ASSERT_TRUE(expected.accepted) << expected.explanation;
  for (const Recalibrator* r : {&*shared, &*from_temporary}) {
    const RecalibrationResult result = r->recalibrate(s.current());
    ASSERT_TRUE(result.accepted) << result.explanation;
    // The same model gives the same bits, owned or shared.
    EXPECT_TRUE(result.T_reference_current.matrix() == expected.T_reference_current.matrix());
  }
}

TEST(Ownership, AMonitorOutlivesTheScopeThatBuiltItsModel) {
  const auto s = make_pipeline_scenario("camera-bump", "x5", 7);
  std::optional<BumpMonitor> monitor;
  {
    monitor.emplace(*build_model(s));
  }
  BumpMonitor expected(s.reference);
  const MonitorObservation observed = monitor->observe(s.current());
  const MonitorObservation reference = expected.observe(s.current());
  EXPECT_TRUE(observed.moved);
  EXPECT_EQ(observed.moved, reference.moved);
  EXPECT_EQ(observed.translation_m, reference.translation_m);
}

TEST(Ownership, ANullModelIsAUsageError) {
  EXPECT_THROW(Recalibrator(std::shared_ptr<const ReferenceModel>()), Error);
  EXPECT_THROW(BumpMonitor(std::shared_ptr<const ReferenceModel>()), Error);
}

}  // namespace
}  // namespace recal
