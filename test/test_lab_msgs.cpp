// The ROS messages carry every record field (src/ros/record_msg.hpp): names match the descriptors, values
// and enums arrive unchanged, and nested definitions are not read as the message's fields.
#include <gtest/gtest.h>
#include <ros/time.h>

#include "lab_msgs.hpp"
#include "record_msg.hpp"

namespace {

TEST(LabMsgs, EveryDescriptorFieldIsPublished) {
  EXPECT_TRUE((pcc_ros::unpublished_fields<pcc::CrackEvent, pcc_lab::CrackEvent>().empty()));
  EXPECT_TRUE((pcc_ros::unpublished_fields<pcc::StressStrainSample, pcc_lab::StressStrain>().empty()));
  const auto names = pcc_ros::msg_field_names<pcc_lab::CrackEvent>();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "header");  // the Header's own fields (seq, stamp, frame_id) come after "===="
  EXPECT_EQ(std::count(names.begin(), names.end(), "frame_id"), 0);
  EXPECT_EQ(std::count(names.begin(), names.end(), "TENSILE"), 0);  // constants are not fields
}

TEST(LabMsgs, CrackEventArrivesUnchanged) {
  ros::Time::init();
  pcc::CrackEvent e;
  e.step = 123456789012LL;
  e.time = 1.25e-3;
  e.axial_strain = 2.5e-3;
  e.axial_stress = 1.875e8;
  e.x = -0.01;
  e.y = 0.02;
  e.orientation = 1.0;
  e.size = 3.5e-4;
  e.mode = pcc::CrackMode::shear;
  e.cause = pcc::CrackCause::corrosion;
  e.bond = 4242;
  const pcc_lab::CrackEvent m = pcc_ros::to_msg(e, 7, "sample");
  EXPECT_EQ(m.seq_no, 7u);
  EXPECT_EQ(m.header.frame_id, "sample");
  EXPECT_EQ(m.step, e.step);
  EXPECT_EQ(m.time, e.time);
  EXPECT_EQ(m.axial_strain, e.axial_strain);
  EXPECT_EQ(m.axial_stress, e.axial_stress);
  EXPECT_EQ(m.x, e.x);
  EXPECT_EQ(m.y, e.y);
  EXPECT_EQ(m.orientation, e.orientation);
  EXPECT_EQ(m.size, e.size);
  EXPECT_EQ(m.mode, pcc_lab::CrackEvent::SHEAR);
  EXPECT_EQ(m.cause, pcc_lab::CrackEvent::CAUSE_CORROSION);
  EXPECT_EQ(m.bond_id, e.bond);
  pcc_lab::CrackEvent again;
  EXPECT_EQ(pcc_ros::fill_from_record(e, again), std::tuple_size_v<decltype(pcc::CrackEvent::fields())>);
}

TEST(LabMsgs, StressStrainArrivesUnchanged) {
  ros::Time::init();
  pcc::StressStrainSample s;
  s.step = 99;
  s.time = 0.5;
  s.axial_strain = 1e-3;
  s.lateral_strain = -2e-4;
  s.volumetric_strain = 6e-4;
  s.axial_stress = 1.5e8;
  s.lateral_stress = 1e7;
  s.deviatoric_stress = 1.4e8;
  s.tensile_cracks = 11;
  s.shear_cracks = 3;
  const pcc_lab::StressStrain m = pcc_ros::to_msg(s, 2, "sample");
  EXPECT_EQ(m.seq_no, 2u);
  EXPECT_EQ(m.step, s.step);
  EXPECT_EQ(m.time, s.time);
  EXPECT_EQ(m.axial_strain, s.axial_strain);
  EXPECT_EQ(m.lateral_strain, s.lateral_strain);
  EXPECT_EQ(m.volumetric_strain, s.volumetric_strain);
  EXPECT_EQ(m.axial_stress, s.axial_stress);
  EXPECT_EQ(m.lateral_stress, s.lateral_stress);
  EXPECT_EQ(m.deviatoric_stress, s.deviatoric_stress);
  EXPECT_EQ(m.tensile_cracks, 11u);
  EXPECT_EQ(m.shear_cracks, 3u);
}

}  // namespace
