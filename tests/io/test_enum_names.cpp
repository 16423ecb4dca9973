// The enum names are written once, as tables (opspace/io/detail/enum_names.hpp): every public
// toString/parse pair round-trips over every value, and a bad name is a BadInput listing the
// names in the table's order.

#include <gtest/gtest.h>

#include <opspace/control/augmented_object_controller.hpp>
#include <opspace/control/singularity_control.hpp>
#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/errors.hpp>
#include <opspace/model.hpp>
#include <opspace/sim/integrator.hpp>

namespace opspace::test {
namespace {

template <class E, class Parse>
void roundTrips(std::initializer_list<E> values, Parse parse) {
  for (E v : values) {
    const std::string name = toString(v);
    EXPECT_NE(name, "?");
    EXPECT_EQ(parse(name), v) << name;
  }
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const BadInput& e) {
    return e.what();
  }
  return "no BadInput";
}

TEST(EnumNames, EveryValueRoundTripsAndBadNamesListTheTable) {
  roundTrips({ModelRoute::Kernel, ModelRoute::Simbody}, parseModelRoute);
  roundTrips({IntegratorKind::CvodeAdams, IntegratorKind::CvodeBdf, IntegratorKind::ArkodeErk, IntegratorKind::Ida,
              IntegratorKind::SimbodyRkm},
             parseIntegratorKind);
  roundTrips({SingularityStrategy::Consistent, SingularityStrategy::Naive, SingularityStrategy::DampedLeastSquares,
              SingularityStrategy::Truncation},
             parseSingularityStrategy);
  roundTrips({SingularityCommand::Cross, SingularityCommand::Approach, SingularityCommand::StayOut}, parseSingularityCommand);
  roundTrips({ForceSplit::MinimumEffort, ForceSplit::EqualSplit}, parseForceSplit);
  for (const auto& r : OrientationRepresentation::all())
    EXPECT_EQ(OrientationRepresentation::parse(r.name()).name(), r.name());
  EXPECT_EQ(std::string(toString(RegularizedInverse::Method::Truncate)), "truncate");

  EXPECT_EQ(messageOf([] { parseForceSplit("half"); }), "unknown force split 'half' (expected minimum-effort or equal)");
  EXPECT_EQ(messageOf([] { parseIntegratorKind("euler"); }),
            "unknown integrator 'euler' (expected cvode-adams, cvode-bdf, arkode-erk, ida or simbody-rkm)");
  EXPECT_EQ(messageOf([] { parseModelRoute("fast"); }), "unknown model route 'fast' (expected kernel or simbody)");
  EXPECT_EQ(messageOf([] { OrientationRepresentation::parse("euler"); }),
            "unknown orientation representation 'euler' (expected euler-zyz, euler-zyx, dcm, quaternion or rotvec)");
}

}  // namespace
}  // namespace opspace::test
