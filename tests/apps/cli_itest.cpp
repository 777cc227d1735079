// The command line as a user meets it: help, exit codes, CSV contracts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "tests/support/run_command.hpp"

namespace beatsim::test {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(Cli, HelpListsTheCommands) {
  const auto r = run_beatsim("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("roark"));
}

TEST(Cli, RoarkPrintsTheIndentationSweep) {
  const auto r = run_beatsim("roark --scene membrane --deflection 0:0.5:5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "deflection_mm,force_N");
  int rows = 0;
  double last = -1;
  while (std::getline(in, line)) {
    const double force = std::stod(line.substr(line.find(',') + 1));
    EXPECT_GT(force, last);
    last = force;
    ++rows;
  }
  EXPECT_EQ(rows, 11);
}

TEST(Cli, RoarkForceTableHasItsHeader) {
  const auto r = run_beatsim("roark --force 0:0.25:2 --load-radius 10");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("force_N,deflection_mm\n"));
}

TEST(Cli, BadSceneValueExitsTwoNamingKey) {
  const auto r = run_beatsim("roark --set material.nu=0.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("material.nu"));
  EXPECT_THAT(r.err, HasSubstr("membrane.yaml"));
}

TEST(Cli, BadRangeAndUnknownOptionExitTwo) {
  EXPECT_EQ(run_beatsim("roark --deflection 5:0.5:0").exit_code, 2);
  EXPECT_EQ(run_beatsim("roark --no-such-flag").exit_code, 2);
  EXPECT_EQ(run_beatsim("roark --scene /no/such/file.yaml").exit_code, 2);
}

}  // namespace
}  // namespace beatsim::test
