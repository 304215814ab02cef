#include "core/calibration/charuco_board.hpp"

#include <gtest/gtest.h>

namespace rfgrasp::calibration {
namespace {

TEST(CharucoBoardSpec, DefaultIsValid) {
  const CharucoBoardSpec spec;
  EXPECT_TRUE(validateBoardSpec(spec).has_value());
  EXPECT_EQ(markerCount(spec), 17);
  EXPECT_EQ(cornerCount(spec), 24);
  EXPECT_NEAR(boardCenter_T(spec).x(), 0.10, 1e-12);
  EXPECT_NEAR(boardCenter_T(spec).y(), 0.14, 1e-12);
}

TEST(CharucoBoardSpec, UnknownDictionaryNamesTheValueAndValidOnes) {
  auto d = parseDictionary("DICT_5X5_101");
  ASSERT_FALSE(d.has_value());
  EXPECT_EQ(d.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(d.error().message.find("'DICT_5X5_101'"), std::string::npos) << d.error().message;
  EXPECT_NE(d.error().message.find("DICT_5X5_100"), std::string::npos) << d.error().message;
  EXPECT_NE(d.error().message.find("DICT_APRILTAG_36h11"), std::string::npos);

  CharucoBoardSpec spec;
  spec.dictionary = "5x5";
  auto v = validateBoardSpec(spec);
  ASSERT_FALSE(v.has_value());
  EXPECT_NE(v.error().message.find("dictionary: '5x5'"), std::string::npos) << v.error().message;
}

TEST(CharucoBoardSpec, KnownDictionaryParses) {
  auto d = parseDictionary("DICT_6X6_250");
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->marker_bits, 6);
  EXPECT_EQ(d->marker_count, 250);
}

struct BadSpec {
  const char* name;
  CharucoBoardSpec spec;
  const char* message_part;
};

class CharucoBoardSpecInvalid : public ::testing::TestWithParam<BadSpec> {};

TEST_P(CharucoBoardSpecInvalid, SaysWhatToFix) {
  auto v = validateBoardSpec(GetParam().spec);
  ASSERT_FALSE(v.has_value());
  EXPECT_EQ(v.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(v.error().message.find(GetParam().message_part), std::string::npos)
      << v.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Specs, CharucoBoardSpecInvalid,
    ::testing::Values(
        BadSpec{"TooFewSquaresX", {2, 7, 0.04, 0.03, "DICT_5X5_100"}, "at least 3 (got 2 x 7)"},
        BadSpec{"TooFewSquaresY", {5, 1, 0.04, 0.03, "DICT_5X5_100"}, "at least 3 (got 5 x 1)"},
        BadSpec{"ZeroSquare", {5, 7, 0.0, 0.03, "DICT_5X5_100"}, "square_m must be"},
        BadSpec{"SquareInMillimetres", {5, 7, 40.0, 30.0, "DICT_5X5_100"}, "below 1"},
        BadSpec{"NegativeMarker", {5, 7, 0.04, -0.03, "DICT_5X5_100"}, "marker_m must be"},
        BadSpec{"MarkerAsLargeAsSquare",
                {5, 7, 0.04, 0.04, "DICT_5X5_100"},
                "must be smaller than square_m"},
        BadSpec{"DictionaryTooSmall",
                {11, 11, 0.02, 0.015, "DICT_4X4_50"},
                "needs 60 markers but DICT_4X4_50 has 50"}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(DrawBoard, ImageMapsOntoTheBoardFrame) {
  const CharucoBoardSpec spec;
  auto img = drawBoard(spec, 50);
  ASSERT_TRUE(img.has_value()) << img.error().message;
  EXPECT_EQ(img->width_px, 250);
  EXPECT_EQ(img->height_px, 350);
  EXPECT_DOUBLE_EQ(img->metres_per_px, 0.04 / 50);
  // The square at the board's origin (top left of the print) is black, its neighbours hold
  // markers inside a white margin.
  auto at = [&](int c, int r) { return img->gray[static_cast<std::size_t>(r) * 250 + c]; };
  EXPECT_EQ(at(0, 0), 0);
  EXPECT_EQ(at(49, 49), 0);
  EXPECT_EQ(at(51, 1), 255);
  EXPECT_EQ(at(1, 51), 255);
  EXPECT_EQ(at(249, 349), 0);  // 5 x 7: the far corner square is black too
}

TEST(DrawBoard, EveryDictionaryDraws) {
  // Also checks the dictionary table against OpenCV's (makeCvBoard aborts on a mismatch).
  for (const DictionaryInfo& d : dictionaries()) {
    CharucoBoardSpec spec;
    spec.squares_x = 3;
    spec.squares_y = 3;
    spec.dictionary = std::string(d.name);
    EXPECT_TRUE(drawBoard(spec, 20).has_value()) << d.name;
  }
}

TEST(DrawBoard, RejectsTooFewPixels) {
  auto img = drawBoard(CharucoBoardSpec{}, 5);
  ASSERT_FALSE(img.has_value());
  EXPECT_NE(img.error().message.find("px_per_square must be between 10 and 1000 (got 5)"),
            std::string::npos)
      << img.error().message;
}

}  // namespace
}  // namespace rfgrasp::calibration
