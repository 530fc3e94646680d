#pragma once
// An 8-bit RGB image, its PNG files (libpng), and contact sheets: many frames shrunk into one
// grid for a quick look at a whole run.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace largesteps::engine::render {

// Pixels are sRGB-encoded bytes, row by row from the top row, three bytes (red, green, blue)
// per pixel: pixel (x, y) starts at byte 3 (y width + x).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // (3 width height)

  Image() = default;
  // Filled with one colour.
  Image(int width, int height, std::array<std::uint8_t, 3> fill = {0, 0, 0});

  std::uint8_t* at(int x, int y) { return pixels.data() + 3 * (std::size_t(y) * width + x); }
  const std::uint8_t* at(int x, int y) const {
    return pixels.data() + 3 * (std::size_t(y) * width + x);
  }
  friend bool operator==(const Image&, const Image&) = default;
};

// 8-bit RGB PNG. Throws std::runtime_error naming the path when it cannot be written.
void writePng(const std::filesystem::path& path, const Image& image);
// Reads any 8- or 16-bit PNG (grey, palette, alpha are converted; alpha is dropped) into RGB8.
// Throws std::runtime_error naming the path when it cannot be read or is not a PNG.
Image readPng(const std::filesystem::path& path);

// Pixels between tiles of a contact sheet, and round its edge (in the sheet's background).
inline constexpr int kContactSheetGap = 2;

// A grid of the frames, `columns` across and as many rows as needed, in order, each shrunk by
// the integer factor `downscale` (the mean of each downscale x downscale block; a frame's last
// partial rows and columns are dropped). With tiles of tw = width / downscale by
// th = height / downscale, the sheet is columns (tw + gap) + gap wide and rows (th + gap) + gap
// high. Every frame must have the same size; throws std::invalid_argument when they do not,
// when there are none, or when columns or downscale is below 1 or a tile would be empty.
Image contactSheet(const std::vector<Image>& frames, int columns, int downscale);
// The same from PNG files, read one at a time (a long run need not fit in memory).
Image contactSheet(const std::vector<std::filesystem::path>& pngs, int columns, int downscale);
// Every k-th frame file of a folder: the files named frame_*.png sorted by name, taking the
// first, the (k+1)-th, ... (k >= 1). Empty when there are none; throws
// std::filesystem::filesystem_error when the folder cannot be listed.
std::vector<std::filesystem::path> everyKthFrame(const std::filesystem::path& directory, int k);

}  // namespace largesteps::engine::render
