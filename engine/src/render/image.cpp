#include "largesteps/engine/render/image.h"

#include <png.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace largesteps::engine::render {

namespace {

// libpng's simplified API (png_image) reports errors through image.message rather than
// longjmp, so no C++ object is ever skipped by a jump out of libpng.
std::string pngMessage(const png_image& image) {
  return image.message[0] != '\0' ? std::string(": ") + image.message : std::string();
}

// Background of a contact sheet: a dark grey, so light and dark frames both stand out.
constexpr std::uint8_t kSheetBackground = 40;

struct SheetLayout {
  int columns = 1;
  int rows = 1;
  int downscale = 1;
  int tileWidth = 0;
  int tileHeight = 0;
};

SheetLayout layoutFor(int frameWidth, int frameHeight, std::size_t count, int columns,
                      int downscale) {
  if (count == 0)
    throw std::invalid_argument("contact sheet: no frames");
  if (columns < 1)
    throw std::invalid_argument("contact sheet: columns must be at least 1");
  if (downscale < 1)
    throw std::invalid_argument("contact sheet: downscale must be at least 1");
  SheetLayout layout;
  layout.columns = columns;
  layout.rows = static_cast<int>((count + columns - 1) / columns);
  layout.downscale = downscale;
  layout.tileWidth = frameWidth / downscale;
  layout.tileHeight = frameHeight / downscale;
  if (layout.tileWidth < 1 || layout.tileHeight < 1) {
    throw std::invalid_argument("contact sheet: a " + std::to_string(frameWidth) + "x" +
                                std::to_string(frameHeight) + " frame shrunk " +
                                std::to_string(downscale) + " times is empty");
  }
  return layout;
}

Image emptySheet(const SheetLayout& layout) {
  return Image(layout.columns * (layout.tileWidth + kContactSheetGap) + kContactSheetGap,
               layout.rows * (layout.tileHeight + kContactSheetGap) + kContactSheetGap,
               {kSheetBackground, kSheetBackground, kSheetBackground});
}

// Box filter: each tile pixel is the rounded mean of a downscale x downscale block of bytes
// (sRGB-encoded means, which is fine for a preview).
void placeTile(Image& sheet, const SheetLayout& layout, const Image& frame, std::size_t index) {
  const int column = static_cast<int>(index % layout.columns);
  const int row = static_cast<int>(index / layout.columns);
  const int left = kContactSheetGap + column * (layout.tileWidth + kContactSheetGap);
  const int top = kContactSheetGap + row * (layout.tileHeight + kContactSheetGap);
  const int d = layout.downscale;
  const int blockSize = d * d;
  for (int y = 0; y < layout.tileHeight; ++y) {
    for (int x = 0; x < layout.tileWidth; ++x) {
      int sums[3] = {0, 0, 0};
      for (int dy = 0; dy < d; ++dy) {
        for (int dx = 0; dx < d; ++dx) {
          const std::uint8_t* source = frame.at(x * d + dx, y * d + dy);
          for (int c = 0; c < 3; ++c)
            sums[c] += source[c];
        }
      }
      std::uint8_t* target = sheet.at(left + x, top + y);
      for (int c = 0; c < 3; ++c) {
        target[c] = static_cast<std::uint8_t>((sums[c] + blockSize / 2) / blockSize);
      }
    }
  }
}

void requireSize(const Image& frame, const Image& first, std::size_t index) {
  if (frame.width != first.width || frame.height != first.height) {
    throw std::invalid_argument("contact sheet: frame " + std::to_string(index) + " is " +
                                std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                ", the first is " + std::to_string(first.width) + "x" +
                                std::to_string(first.height));
  }
}

}  // namespace

Image::Image(int width_, int height_, std::array<std::uint8_t, 3> fill)
    : width(width_), height(height_), pixels(3 * std::size_t(width_) * height_) {
  for (std::size_t i = 0; i < pixels.size(); i += 3) {
    std::copy(fill.begin(), fill.end(), pixels.begin() + static_cast<std::ptrdiff_t>(i));
  }
}

void writePng(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != 3 * std::size_t(image.width) * image.height) {
    throw std::runtime_error("cannot write " + path.string() + ": the image is empty or its " +
                             "pixel count does not match its size");
  }
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const int ok = png_image_write_to_file(&png, path.string().c_str(), 0, image.pixels.data(),
                                         3 * image.width, nullptr);
  const std::string message = pngMessage(png);
  png_image_free(&png);
  if (ok == 0)
    throw std::runtime_error("cannot write " + path.string() + message);
}

Image readPng(const std::filesystem::path& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, path.string().c_str()) == 0) {
    const std::string message = pngMessage(png);
    png_image_free(&png);
    throw std::runtime_error("cannot read " + path.string() + message);
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  // A null background composites any alpha onto black (libpng's documented behaviour).
  const int ok =
      png_image_finish_read(&png, nullptr, image.pixels.data(), 3 * image.width, nullptr);
  const std::string message = pngMessage(png);
  png_image_free(&png);
  if (ok == 0)
    throw std::runtime_error("cannot read " + path.string() + message);
  return image;
}

Image contactSheet(const std::vector<Image>& frames, int columns, int downscale) {
  if (frames.empty())
    throw std::invalid_argument("contact sheet: no frames");
  const SheetLayout layout =
      layoutFor(frames.front().width, frames.front().height, frames.size(), columns, downscale);
  Image sheet = emptySheet(layout);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    requireSize(frames[i], frames.front(), i);
    placeTile(sheet, layout, frames[i], i);
  }
  return sheet;
}

Image contactSheet(const std::vector<std::filesystem::path>& pngs, int columns, int downscale) {
  if (pngs.empty())
    throw std::invalid_argument("contact sheet: no frames");
  const Image first = readPng(pngs.front());
  const SheetLayout layout = layoutFor(first.width, first.height, pngs.size(), columns, downscale);
  Image sheet = emptySheet(layout);
  placeTile(sheet, layout, first, 0);
  for (std::size_t i = 1; i < pngs.size(); ++i) {
    const Image frame = readPng(pngs[i]);
    requireSize(frame, first, i);
    placeTile(sheet, layout, frame, i);
  }
  return sheet;
}

std::vector<std::filesystem::path> everyKthFrame(const std::filesystem::path& directory, int k) {
  if (k < 1)
    throw std::invalid_argument("every k-th frame: k must be at least 1");
  std::vector<std::filesystem::path> all;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.starts_with("frame_") && name.ends_with(".png")) {
      all.push_back(entry.path());
    }
  }
  std::sort(all.begin(), all.end());
  std::vector<std::filesystem::path> picked;
  for (std::size_t i = 0; i < all.size(); i += static_cast<std::size_t>(k))
    picked.push_back(all[i]);
  return picked;
}

}  // namespace largesteps::engine::render
