#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

#include "analysis/events_io.hpp"
#include "test_helpers.hpp"

using namespace crackle::analysis;

TEST(EventsIo, RoundTripIsExact) {
  std::vector<BreakEvent> in;
  for (std::uint32_t i = 0; i < 5; ++i) {
    auto e = test::ev(10 * i + 3, 0.1 * i + 1.0 / 3.0, i, 0.7 * i);
    e.eps = 1e-3 * i;
    e.theta1 = -0.25 * i;
    e.theta2 = 1.0 / (i + 7.0);
    e.energy = 3.0e-9 * i;
    e.mode = i % 2 ? crackle::model::BreakMode::bending : crackle::model::BreakMode::stretching;
    in.push_back(e);
  }
  std::stringstream ss;
  write_events_csv(ss, in);
  const auto out = read_events_csv(ss);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].step, in[i].step);
    EXPECT_EQ(out[i].t, in[i].t);  // %.17g round-trips doubles bit for bit
    EXPECT_EQ(out[i].beam, in[i].beam);
    EXPECT_EQ(out[i].rank, in[i].rank);
    EXPECT_EQ(out[i].y, in[i].y);
    EXPECT_EQ(out[i].theta2, in[i].theta2);
    EXPECT_EQ(out[i].mode, in[i].mode);
    EXPECT_EQ(out[i].energy, in[i].energy);
  }
}

TEST(EventsIo, ColumnsByNameAndModeWords) {
  std::stringstream ss("y,rank,t,step,mode\n0.5,3,2.25,7,bending\n1.5, 4 ,3,8,0\n");
  const auto e = read_events_csv(ss);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].rank, 3u);
  EXPECT_EQ(e[0].t, 2.25);
  EXPECT_EQ(e[0].step, 7u);
  EXPECT_EQ(e[0].mode, crackle::model::BreakMode::bending);
  EXPECT_EQ(e[1].rank, 4u);
  EXPECT_EQ(e[1].mode, crackle::model::BreakMode::stretching);
}

TEST(EventsIo, MalformedInputThrows) {
  std::stringstream missing("step,t,y\n1,2,3\n");
  EXPECT_THROW(read_events_csv(missing), std::runtime_error);
  std::stringstream bad("step,t,rank,y\n1,2.x,3,4\n");
  EXPECT_THROW(read_events_csv(bad), std::runtime_error);
}

TEST(ForceIo, RoundTrip) {
  std::vector<ForceSample> in{{1, 0.5, 0.01, 2.0, -0.1}, {2, 1.0, 0.02, 2.5, 0.2}};
  std::stringstream ss;
  write_force_csv(ss, in);
  const auto out = read_force_csv(ss);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].step, 2u);
  EXPECT_EQ(out[1].f_elastic, 2.5);
  EXPECT_EQ(out[1].f_damping, 0.2);
  EXPECT_EQ(out[0].deflection, 0.01);
}

TEST(TidyTable, WritesHeaderAndRejectsWrongWidth) {
  TidyTable t;
  t.columns = {"m", "D"};
  t.add_row({2, 0.25});
  EXPECT_THROW(t.add_row({1.0}), std::invalid_argument);
  std::stringstream ss;
  write_tidy_csv(ss, t);
  EXPECT_EQ(ss.str(), "m,D\n2,0.25\n");
}
