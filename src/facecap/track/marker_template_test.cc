#include "facecap/track/marker_template.h"

#include <gtest/gtest.h>

#include "facecap/face/face_model.h"
#include "facecap/track/face_template.h"
#include "facecap/track/synthetic_take.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

TEST(MarkerTemplateTest, TestLayoutHasTheRolesTheTrackerNeeds) {
  const MarkerTemplate layout = MakeTestTemplate();
  EXPECT_NO_THROW(layout.Check("test layout"));
  EXPECT_EQ(layout.size(), 50);
  EXPECT_EQ(layout.RigidIndices().size(), 7u);
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const std::optional<EyeMarkers> eye = layout.Eye(side);
    ASSERT_TRUE(eye);
    EXPECT_NEAR(layout.NeutralLidDistance(*eye), 10.0, 1e-9);
    // The subject's left is +x in the face frame.
    EXPECT_EQ(layout.markers[eye->outer_canthus].neutral_in_face.x() > 0, side == Side::kLeft);
  }
  const std::optional<std::array<int, 6>> mouth = layout.MouthHexagon();
  ASSERT_TRUE(mouth);
  EXPECT_EQ(layout.markers[(*mouth)[2]].role, MarkerRole::kMouthC);
  EXPECT_EQ(layout.IndexOf("nose_tip"), 6);
  EXPECT_EQ(layout.IndexOf("no such marker"), -1);
}

TEST(MarkerTemplateTest, RoleNamesRoundTrip) {
  for (int r = 0; r <= static_cast<int>(MarkerRole::kMouthF); ++r) {
    const MarkerRole role = static_cast<MarkerRole>(r);
    EXPECT_EQ(ParseMarkerRole(MarkerRoleName(role)), role);
  }
  EXPECT_FALSE(ParseMarkerRole("eyebrow"));
}

TEST(MarkerTemplateTest, CheckRejectsBrokenLayoutsNamingTheMarker) {
  const auto expect_rejected = [](MarkerTemplate layout, const std::string& needle) {
    try {
      layout.Check("layout.yaml");
      ADD_FAILURE() << "accepted; expected: " << needle;
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) << error.what();
    }
  };
  MarkerTemplate repeated = MakeTestTemplate();
  repeated.markers[3].name = repeated.markers[0].name;
  expect_rejected(repeated, "forehead_left");
  MarkerTemplate few_rigid = MakeTestTemplate();  // Three of its seven rigid markers left.
  for (int m = 3; m < 7; ++m) few_rigid.markers[m].group = "forehead";
  expect_rejected(few_rigid, "fewer than 4 markers in group 'rigid'");
  MarkerTemplate half_eye = MakeTestTemplate();
  half_eye.markers[half_eye.IndexOf("eye_left_upper")].role = MarkerRole::kNone;
  expect_rejected(half_eye, "eye_left");
  MarkerTemplate eye_role_outside = MakeTestTemplate();
  eye_role_outside.markers[eye_role_outside.IndexOf("eye_left_upper")].group = "brow_left";
  expect_rejected(eye_role_outside, "eye_left_upper");
  MarkerTemplate not_finite = MakeTestTemplate();
  not_finite.markers[10].neutral_in_face.x() = std::nan("");
  expect_rejected(not_finite, "not finite");
}

TEST(MarkerTemplateTest, DefaultFaceModelGivesACompleteTemplate) {
  const FaceModel face = DefaultFaceModel();
  const MarkerTemplate layout = MarkerTemplateFromFaceModel(face);
  ASSERT_EQ(layout.size(), static_cast<int>(face.layout.markers.size()));
  EXPECT_GE(layout.RigidIndices().size(), 6u);
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const std::optional<EyeMarkers> eye = layout.Eye(side);
    ASSERT_TRUE(eye);
    // The upper lid above the lower, the eye on its own side of the face.
    EXPECT_GT(layout.markers[eye->upper_lid].neutral_in_face.y(),
              layout.markers[eye->lower_lid].neutral_in_face.y());
    EXPECT_EQ(layout.markers[eye->outer_canthus].neutral_in_face.x() > 0, side == Side::kLeft);
  }
  const std::optional<std::array<int, 6>> mouth = layout.MouthHexagon();
  ASSERT_TRUE(mouth);
  // C and F are the corners: the widest points of the hexagon.
  const auto x = [&](int v) { return std::abs(layout.markers[(*mouth)[v]].neutral_in_face.x()); };
  for (const int lip : {0, 1, 3, 4}) {
    EXPECT_LT(x(lip), x(2));
    EXPECT_LT(x(lip), x(5));
  }
}

}  // namespace
}  // namespace facecap
