#include "drivers/ros_camera/image_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace rfgrasp::drivers::ros_camera {
namespace {

TEST(ImageCodecTest, ColourRowsWithPaddingBecomeTightRgb) {
  // 2x2 bgr8 with a 2-byte pad per row.
  const std::vector<std::uint8_t> data = {1, 2, 3, 4, 5, 6, 0, 0, 7, 8, 9, 10, 11, 12, 0, 0};
  auto rgb = colorToRgb({2, 2, 8, "bgr8", false, data});
  ASSERT_TRUE(rgb) << rgb.error().message;
  EXPECT_EQ(*rgb, (std::vector<std::uint8_t>{3, 2, 1, 6, 5, 4, 9, 8, 7, 12, 11, 10}));
  auto same = colorToRgb({2, 1, 6, "rgb8", false, std::span(data).first(6)});
  ASSERT_TRUE(same);
  EXPECT_EQ(*same, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6}));
}

TEST(ImageCodecTest, DepthInMillimetresOrMetresWithInvalidAsZero) {
  // 16UC1 little endian: 500 mm and 0 (invalid); big endian: 0x01F4 = 500.
  const std::vector<std::uint8_t> le = {0xF4, 0x01, 0x00, 0x00};
  auto d = depthToMeters({2, 1, 4, "16UC1", false, le});
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_FLOAT_EQ((*d)[0], 0.5f);
  EXPECT_EQ((*d)[1], 0.0f);
  const std::vector<std::uint8_t> be = {0x01, 0xF4};
  EXPECT_FLOAT_EQ((*depthToMeters({1, 1, 2, "16UC1", true, be}))[0], 0.5f);
  std::vector<std::uint8_t> f(8);
  const float metres = 1.25f, nan = std::nanf("");
  std::memcpy(f.data(), &metres, 4);
  std::memcpy(f.data() + 4, &nan, 4);
  auto m = depthToMeters({2, 1, 8, "32FC1", false, f});
  ASSERT_TRUE(m);
  EXPECT_FLOAT_EQ((*m)[0], 1.25f);
  EXPECT_EQ((*m)[1], 0.0f);
}

TEST(ImageCodecTest, MalformedImagesAreErrorsThatSayWhat) {
  const std::vector<std::uint8_t> data(10);
  EXPECT_EQ(colorToRgb({2, 2, 6, "yuv422", false, data}).error().message,
            "colour image encoding 'yuv422' is not one of rgb8, bgr8, rgba8, bgra8; set the camera "
            "node's colour format");
  EXPECT_EQ(colorToRgb({2, 2, 5, "rgb8", false, data}).error().message,
            "rgb8 image: step 5 is shorter than a row of 2 pixels (6 bytes)");
  EXPECT_EQ(colorToRgb({2, 2, 6, "rgb8", false, data}).error().message,
            "rgb8 image of 2x2: 10 bytes of data, its shape needs 12");
  EXPECT_EQ(colorToRgb({100000, 2, 300000, "rgb8", false, data}).error().message,
            "image of 100000x2 pixels: expected 1..8192 a side");
  EXPECT_EQ(depthToMeters({2, 2, 4, "rgb8", false, data}).error().message,
            "depth image encoding 'rgb8' is not 16UC1 or 32FC1; subscribe to the aligned depth "
            "topic");
}

TEST(ImageCodecTest, IntrinsicsComeFromAPinholeK) {
  auto k = intrinsicsFromK(640, 480, {615, 0, 321, 0, 616, 239, 0, 0, 1}, 0.16, 3.0);
  ASSERT_TRUE(k);
  EXPECT_EQ(k->width_px, 640);
  EXPECT_DOUBLE_EQ(k->fy_px, 616);
  EXPECT_DOUBLE_EQ(k->cx_px, 321);
  EXPECT_DOUBLE_EQ(k->depth_max_m, 3.0);
  EXPECT_FALSE(intrinsicsFromK(640, 480, {0, 0, 0, 0, 0, 0, 0, 0, 0}, 0.16, 3.0));
}

}  // namespace
}  // namespace rfgrasp::drivers::ros_camera
