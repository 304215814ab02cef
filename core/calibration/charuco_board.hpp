#pragma once
// The ChArUco calibration board: its layout, the ArUco dictionaries it can use, and its image for
// printing. OpenCV stays inside the .cpp files of this folder.
//
// Board frame T, as Debian 12's OpenCV 4.6 defines it (checked by the detection tests): origin
// at the board's outer corner at the top left of the printed image, x to the right along the
// image's rows, y down the image, z into the board (away from whoever looks at the print). The
// printed face is the plane z = 0; a camera looking straight at the board has R_C_T = identity.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/geometry/pose.hpp"

namespace rfgrasp::calibration {

/// A ChArUco board: squares_x by squares_y chessboard squares with an ArUco marker in each white
/// square. The defaults are a 5 x 7 board of 4 cm squares that fits an A4 sheet.
struct CharucoBoardSpec {
  int squares_x = 5;
  int squares_y = 7;
  double square_m = 0.04;  ///< side of one chessboard square as printed (measure it)
  double marker_m = 0.03;  ///< side of one marker, black border included
  std::string dictionary = "DICT_5X5_100";
};

/// One of OpenCV's predefined ArUco dictionaries.
struct DictionaryInfo {
  std::string_view name;  ///< e.g. "DICT_5X5_100"
  int marker_bits = 0;    ///< data bits across a marker (its black border adds 2)
  int marker_count = 0;   ///< markers in the dictionary
};

/// Every dictionary parseDictionary accepts, in OpenCV's order.
std::span<const DictionaryInfo> dictionaries();

/// Looks a dictionary up by its OpenCV name; kInvalidArgument names the bad value and lists
/// valid ones.
Expected<DictionaryInfo> parseDictionary(std::string_view name);

/// Checks that a spec describes a board that can be drawn and detected: at least 3 squares each
/// way, positive sizes, the marker smaller than its square, a known dictionary with enough
/// markers for the board.
Expected<void> validateBoardSpec(const CharucoBoardSpec& spec);

/// Markers on the board (one per white square).
int markerCount(const CharucoBoardSpec& spec);
/// Inner chessboard corners, the points a detection measures.
int cornerCount(const CharucoBoardSpec& spec);
/// The board's centre in its own frame T.
geometry::Vec3 boardCenter_T(const CharucoBoardSpec& spec);

/// A grey-level image of the board, without margins: pixel (col, row) covers board x in
/// [col, col + 1] * metres_per_px and y in [row, row + 1] * metres_per_px.
struct BoardImage {
  int width_px = 0;
  int height_px = 0;
  double metres_per_px = 0.0;
  std::vector<std::uint8_t> gray;  ///< row-major, 0 black, 255 white
};

/// Draws the board (OpenCV's CharucoBoard::draw) at `px_per_square` pixels per square, for
/// printing or rendering. kInvalidArgument for an invalid spec or fewer than 10 px per square.
Expected<BoardImage> drawBoard(const CharucoBoardSpec& spec, int px_per_square);

/// A black rectangle of the board, in the board frame (on its z = 0 plane).
struct BoardInk {
  double x0_m = 0, x1_m = 0, y0_m = 0, y1_m = 0;
};

/// The board's black areas as a few hundred rectangles (runs of black pixels of the drawn board
/// merged along rows and down columns), for rendering it as geometry; drawn at about 20 px per
/// marker bit so that the marker cells are whole pixels.
Expected<std::vector<BoardInk>> boardInk(const CharucoBoardSpec& spec);

}  // namespace rfgrasp::calibration
