#include "core/calibration/charuco_board.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/aruco/charuco.hpp>

#include "core/calibration/opencv_board.hpp"

namespace rfgrasp::calibration {
namespace {

// In cv::aruco::PREDEFINED_DICTIONARY_NAME's order, so that the index is OpenCV's id.
constexpr std::array<DictionaryInfo, 21> kDictionaries = {{
    {"DICT_4X4_50", 4, 50},           {"DICT_4X4_100", 4, 100},
    {"DICT_4X4_250", 4, 250},         {"DICT_4X4_1000", 4, 1000},
    {"DICT_5X5_50", 5, 50},           {"DICT_5X5_100", 5, 100},
    {"DICT_5X5_250", 5, 250},         {"DICT_5X5_1000", 5, 1000},
    {"DICT_6X6_50", 6, 50},           {"DICT_6X6_100", 6, 100},
    {"DICT_6X6_250", 6, 250},         {"DICT_6X6_1000", 6, 1000},
    {"DICT_7X7_50", 7, 50},           {"DICT_7X7_100", 7, 100},
    {"DICT_7X7_250", 7, 250},         {"DICT_7X7_1000", 7, 1000},
    {"DICT_ARUCO_ORIGINAL", 5, 1024}, {"DICT_APRILTAG_16h5", 4, 30},
    {"DICT_APRILTAG_25h9", 5, 35},    {"DICT_APRILTAG_36h10", 6, 2320},
    {"DICT_APRILTAG_36h11", 6, 587},
}};
static_assert(cv::aruco::DICT_APRILTAG_36h11 == kDictionaries.size() - 1);

// The dictionary's index (OpenCV's id), or kDictionaries.size() when there is none by that name.
std::size_t findDictionary(std::string_view name) {
  std::size_t i = 0;
  while (i < kDictionaries.size() && kDictionaries[i].name != name) ++i;
  return i;
}

std::string allNames() {
  std::string names;
  for (const DictionaryInfo& d : kDictionaries) {
    if (!names.empty()) names += ", ";
    names += d.name;
  }
  return names;
}

}  // namespace

std::span<const DictionaryInfo> dictionaries() { return kDictionaries; }

Expected<DictionaryInfo> parseDictionary(std::string_view name) {
  if (const std::size_t i = findDictionary(name); i < kDictionaries.size()) return kDictionaries[i];
  return fail(ErrorCode::kInvalidArgument, "'" + std::string(name) +
                                               "' is not an ArUco dictionary OpenCV knows; use "
                                               "one of " +
                                               allNames());
}

int markerCount(const CharucoBoardSpec& spec) { return spec.squares_x * spec.squares_y / 2; }

int cornerCount(const CharucoBoardSpec& spec) {
  return (spec.squares_x - 1) * (spec.squares_y - 1);
}

geometry::Vec3 boardCenter_T(const CharucoBoardSpec& spec) {
  return {0.5 * spec.squares_x * spec.square_m, 0.5 * spec.squares_y * spec.square_m, 0.0};
}

Expected<void> validateBoardSpec(const CharucoBoardSpec& spec) {
  auto bad = [](const std::string& what) {
    return fail(ErrorCode::kInvalidArgument, "charuco board: " + what);
  };
  if (spec.squares_x < 3 || spec.squares_y < 3) {
    return bad("squares_x and squares_y must each be at least 3 (got " +
               std::to_string(spec.squares_x) + " x " + std::to_string(spec.squares_y) +
               "); count the squares of the printed board");
  }
  if (!(std::isfinite(spec.square_m) && spec.square_m > 0.0 && spec.square_m < 1.0)) {
    return bad("square_m must be a square's side in metres, above 0 and below 1 (got " +
               std::to_string(spec.square_m) + "); measure a square of the print");
  }
  if (!(std::isfinite(spec.marker_m) && spec.marker_m > 0.0)) {
    return bad("marker_m must be a marker's side in metres, above 0 (got " +
               std::to_string(spec.marker_m) + ")");
  }
  if (spec.marker_m >= spec.square_m) {
    return bad("marker_m (" + std::to_string(spec.marker_m) + ") must be smaller than square_m (" +
               std::to_string(spec.square_m) +
               "): each marker sits inside a white square with a white margin around it");
  }
  auto dict = parseDictionary(spec.dictionary);
  if (!dict) return std::unexpected(dict.error().withContext("charuco board: dictionary"));
  if (markerCount(spec) > dict->marker_count) {
    return bad("a " + std::to_string(spec.squares_x) + " x " + std::to_string(spec.squares_y) +
               " board needs " + std::to_string(markerCount(spec)) + " markers but " +
               std::string(dict->name) + " has " + std::to_string(dict->marker_count) +
               "; use a larger dictionary such as DICT_5X5_1000");
  }
  return {};
}

Expected<BoardImage> drawBoard(const CharucoBoardSpec& spec, int px_per_square) {
  if (auto ok = validateBoardSpec(spec); !ok) return std::unexpected(ok.error());
  if (px_per_square < 10 || px_per_square > 1000) {
    return fail(ErrorCode::kInvalidArgument, "px_per_square must be between 10 and 1000 (got " +
                                                 std::to_string(px_per_square) + ")");
  }
  auto board = detail::makeCvBoard(spec);
  cv::Mat img;
  // No margin and no extra border bits: the image is the board edge to edge, so that its pixel
  // grid maps onto board metres exactly.
  board->draw(cv::Size(spec.squares_x * px_per_square, spec.squares_y * px_per_square), img, 0, 1);
  BoardImage out;
  out.width_px = img.cols;
  out.height_px = img.rows;
  out.metres_per_px = spec.square_m / px_per_square;
  out.gray.resize(static_cast<std::size_t>(img.cols) * static_cast<std::size_t>(img.rows));
  for (int r = 0; r < img.rows; ++r) {
    std::memcpy(&out.gray[static_cast<std::size_t>(r) * static_cast<std::size_t>(img.cols)],
                img.ptr<std::uint8_t>(r), static_cast<std::size_t>(img.cols));
  }
  return out;
}

namespace {

// Black rectangles [c0, c1) x [r0, r1) in pixels.
struct PixelRect {
  int c0, c1, r0, r1;
};

// Runs of black pixels per row, merged downwards while a run of the same columns continues:
// a few hundred rectangles for a board instead of one box per pixel.
std::vector<PixelRect> blackRectangles(const BoardImage& img) {
  std::vector<PixelRect> done;
  std::map<std::pair<int, int>, int> open;  // (c0, c1) -> first row
  for (int r = 0; r <= img.height_px; ++r) {
    std::map<std::pair<int, int>, int> next;
    if (r < img.height_px) {
      const std::uint8_t* row = &img.gray[static_cast<std::size_t>(r) * img.width_px];
      for (int c = 0; c < img.width_px;) {
        if (row[c] >= 128) {
          ++c;
          continue;
        }
        const int c0 = c;
        while (c < img.width_px && row[c] < 128) ++c;
        const auto key = std::make_pair(c0, c);
        const auto it = open.find(key);
        next[key] = it == open.end() ? r : it->second;
      }
    }
    for (const auto& [key, r0] : open) {
      if (!next.contains(key)) done.push_back({key.first, key.second, r0, r});
    }
    open = std::move(next);
  }
  return done;
}

}  // namespace

Expected<std::vector<BoardInk>> boardInk(const CharucoBoardSpec& spec) {
  auto dict = parseDictionary(spec.dictionary);
  if (!dict) return std::unexpected(dict.error());
  const int px_per_square =
      static_cast<int>(std::lround(20.0 * (dict->marker_bits + 2) * spec.square_m / spec.marker_m));
  auto img = drawBoard(spec, px_per_square);
  if (!img) return std::unexpected(img.error());
  const double mpp = img->metres_per_px;
  std::vector<BoardInk> inks;
  for (const PixelRect& r : blackRectangles(*img)) {
    inks.push_back({r.c0 * mpp, r.c1 * mpp, r.r0 * mpp, r.r1 * mpp});
  }
  return inks;
}

namespace detail {

cv::Ptr<cv::aruco::CharucoBoard> makeCvBoard(const CharucoBoardSpec& spec) {
  const std::size_t i = findDictionary(spec.dictionary);
  RFGRASP_CHECK(i < kDictionaries.size(), "makeCvBoard needs a validated spec");
  const DictionaryInfo& info = kDictionaries[i];
  cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(i));
  RFGRASP_CHECK(dict->markerSize == info.marker_bits && dict->bytesList.rows == info.marker_count,
                "the dictionary table disagrees with OpenCV's dictionaries");
  return cv::aruco::CharucoBoard::create(spec.squares_x, spec.squares_y,
                                         static_cast<float>(spec.square_m),
                                         static_cast<float>(spec.marker_m), dict);
}

}  // namespace detail
}  // namespace rfgrasp::calibration
