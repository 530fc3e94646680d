// The headless renderer (engine/render/): a flat cloth facing the camera lands where the camera
// maths projects it, its front and back show their own colours, bodies appear where they
// should, PNG files round-trip, contact sheets are laid out as documented, frames are
// deterministic, and video encoding runs ffmpeg only when there is one.
//
// Images are small (96 x 72) so every case takes well under a second. Pixel positions are
// checked against Camera::pixelOf, which is plain double arithmetic: an independent path from
// the GPU's transform of the same matrices.

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "largesteps/cloth/cloth.h"
#include "largesteps/cloth/triangle_mesh.h"
#include "largesteps/engine/physics_world.h"
#include "largesteps/engine/render/image.h"
#include "largesteps/engine/render/osmesa_renderer.h"
#include "largesteps/engine/render/render_scene.h"
#include "largesteps/engine/render/shape_meshes.h"
#include "largesteps/engine/render/video.h"

using namespace largesteps;
using namespace largesteps::engine::render;
using cloth::Vector3;

namespace {

constexpr int kWidth = 96;
constexpr int kHeight = 72;

// One renderer for the whole executable: creating an OSMesa context and compiling the shaders
// costs more than a small frame.
OsmesaRenderer& renderer() {
  static OsmesaRenderer shared(kWidth, kHeight);
  return shared;
}

// A 1 m x 1 m sheet in the plane z = 0 centred on the origin, its front facing +z.
struct FlatSheet {
  cloth::Vector positions;
  ClothView view;
  FlatSheet() {
    const cloth::TriangleMesh mesh =
        cloth::makeGridSheet(9, 1.0, 1.0, Vector3(-0.5, -0.5, 0.0), Vector3::UnitY());
    positions.resize(3 * static_cast<Eigen::Index>(mesh.positions.size()));
    for (std::size_t p = 0; p < mesh.positions.size(); ++p) {
      positions.segment<3>(3 * static_cast<Eigen::Index>(p)) = mesh.positions[p];
    }
    view.positions = &positions;
    view.triangles = mesh.triangles;
    view.cornerCoordinates = mesh.restCoordinates;
    view.frontColour = Vector3(0.8, 0.1, 0.1);
    view.backColour = Vector3(0.1, 0.2, 0.8);
  }
};

RenderScene sheetScene(const FlatSheet& sheet, const Vector3& eye) {
  RenderScene scene;
  scene.camera.position = eye;
  scene.camera.target = Vector3::Zero();
  scene.ground = false;
  scene.cloths.push_back(sheet.view);
  return scene;
}

bool reddish(const std::uint8_t* p) {
  return p[0] > 2 * p[1] && p[0] > 2 * p[2] && p[0] > 30;
}
bool bluish(const std::uint8_t* p) {
  return p[2] > 2 * p[0] && p[2] > p[1] && p[2] > 30;
}
bool greenish(const std::uint8_t* p) {
  return p[1] > 2 * p[0] && p[1] > 2 * p[2] && p[1] > 30;
}

// The pixel box holding the projections of the points.
Eigen::AlignedBox2d projectedBox(const Camera& camera, const std::vector<Vector3>& points) {
  Eigen::AlignedBox2d box;
  for (const Vector3& point : points) {
    const auto pixel = camera.pixelOf(point, kWidth, kHeight);
    REQUIRE(pixel.has_value());
    box.extend(*pixel);
  }
  return box;
}

std::vector<Vector3> boxCorners(const Vector3& centre, const Vector3& half) {
  std::vector<Vector3> corners;
  for (int i = 0; i < 8; ++i) {
    corners.push_back(centre + Vector3(i & 1 ? half.x() : -half.x(), i & 2 ? half.y() : -half.y(),
                                       i & 4 ? half.z() : -half.z()));
  }
  return corners;
}

bool pixelCentreIn(const Eigen::AlignedBox2d& box, int x, int y) {
  return box.contains(Eigen::Vector2d(x + 0.5, y + 0.5));
}

int pixelsDifferentFrom(const Image& image, const std::uint8_t* colour) {
  int count = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (!std::equal(colour, colour + 3, image.at(x, y)))
        ++count;
    }
  }
  return count;
}

std::filesystem::path freshDirectory(const std::string& name) {
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() /
      ("largesteps_render_test_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  return directory;
}

}  // namespace

TEST_CASE("A flat cloth facing the camera covers the region its corners project to", "[render]") {
  const FlatSheet sheet;
  const RenderScene scene = sheetScene(sheet, Vector3(0.0, 0.0, 3.0));
  const Image image = renderer().render(scene);
  REQUIRE(image.width == kWidth);
  REQUIRE(image.height == kHeight);

  // Not blank: the corner pixel is the background, and the sheet's eighth or so differs.
  const std::uint8_t* background = image.at(0, 0);
  CHECK(pixelsDifferentFrom(image, background) > kWidth * kHeight / 8);

  const Eigen::AlignedBox2d region =
      projectedBox(scene.camera, boxCorners(Vector3::Zero(), Vector3(0.5, 0.5, 0.0)));
  // One pixel of slack each way for anti-aliased edges.
  const Eigen::AlignedBox2d outer(region.min() - Eigen::Vector2d::Ones(),
                                  region.max() + Eigen::Vector2d::Ones());
  const Eigen::AlignedBox2d inner(region.min() + Eigen::Vector2d::Ones(),
                                  region.max() - Eigen::Vector2d::Ones());
  int red = 0, redOutside = 0, innerPixels = 0, innerRed = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const bool isRed = reddish(image.at(x, y));
      red += isRed;
      if (isRed && !pixelCentreIn(outer, x, y))
        ++redOutside;
      if (pixelCentreIn(inner, x, y)) {
        ++innerPixels;
        innerRed += isRed;
      }
    }
  }
  INFO("projected region " << region.min().transpose() << " to " << region.max().transpose());
  CHECK(redOutside == 0);
  REQUIRE(innerPixels > 100);
  CHECK(innerRed == innerPixels);
  CHECK(red >= innerPixels);
}

TEST_CASE("The front and the back of a cloth show their own colours", "[render]") {
  const FlatSheet sheet;
  const Image front = renderer().render(sheetScene(sheet, Vector3(0.0, 0.3, 3.0)));
  const Image back = renderer().render(sheetScene(sheet, Vector3(0.0, 0.3, -3.0)));
  for (int y = kHeight / 2 - 5; y < kHeight / 2 + 5; ++y) {
    for (int x = kWidth / 2 - 5; x < kWidth / 2 + 5; ++x) {
      INFO("pixel " << x << ", " << y);
      CHECK(reddish(front.at(x, y)));
      CHECK(bluish(back.at(x, y)));
    }
  }

  // The checkerboard alternates a lighter and a darker shade of the same colour.
  FlatSheet checkered;
  checkered.view.checker = true;
  checkered.view.checkerSize = 0.25;
  const Image squares = renderer().render(sheetScene(checkered, Vector3(0.0, 0.0, 3.0)));
  const auto pixel = [&](double u, double v) {
    Camera camera;
    camera.position = Vector3(0.0, 0.0, 3.0);
    camera.target = Vector3::Zero();
    const Eigen::Vector2d p = *camera.pixelOf(Vector3(u - 0.5, v - 0.5, 0.0), kWidth, kHeight);
    return squares.at(static_cast<int>(p.x()), static_cast<int>(p.y()));
  };
  const std::uint8_t* light = pixel(0.125, 0.125);  // square (0, 0): the colour itself
  const std::uint8_t* dark = pixel(0.375, 0.125);   // square (1, 0): the darker shade
  CHECK(reddish(light));
  CHECK(reddish(dark));
  CHECK(light[0] > dark[0] + 20);
}

TEST_CASE("Bodies of a world appear where they project, and the ground plane is not a body",
          "[render]") {
  engine::PhysicsWorld world;
  world.addBody(engine::BodyDescription::staticGround("ground"));
  const Vector3 boxCentre(-0.6, 0.25, 0.0), boxHalf(0.25, 0.25, 0.25);
  const Vector3 sphereCentre(0.6, 0.3, 0.0);
  const double radius = 0.3;
  world.addBody(engine::BodyDescription::staticBox("box", boxHalf, engine::Pose::at(boxCentre)));
  world.addBody(engine::BodyDescription::staticBody(
      "ball", engine::ShapeDescription::sphere(radius), engine::Pose::at(sphereCentre)));

  RenderScene scene;
  scene.camera.position = Vector3(0.0, 1.2, 3.0);
  scene.camera.target = Vector3(0.0, 0.3, 0.0);
  scene.bodies = bodyViewsOf(world);
  REQUIRE(scene.bodies.size() == 2);  // the box and the ball
  CHECK(scene.bodies[0].shape.kind == engine::ShapeKind::Box);
  CHECK(scene.bodies[1].shape.kind == engine::ShapeKind::Sphere);
  scene.bodies[0].colour = Vector3(0.1, 0.7, 0.1);
  scene.bodies[1].colour = Vector3(0.8, 0.1, 0.1);
  const Image image = renderer().render(scene);

  const Eigen::AlignedBox2d boxRegion = projectedBox(scene.camera, boxCorners(boxCentre, boxHalf));
  const Eigen::AlignedBox2d ballRegion =
      projectedBox(scene.camera, boxCorners(sphereCentre, Vector3::Constant(radius)));
  int green = 0, red = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (greenish(image.at(x, y))) {
        ++green;
        CHECK(pixelCentreIn(boxRegion, x, y));
      }
      if (reddish(image.at(x, y))) {
        ++red;
        CHECK(pixelCentreIn(ballRegion, x, y));
      }
    }
  }
  const Eigen::Vector2d boxPixel = *scene.camera.pixelOf(boxCentre, kWidth, kHeight);
  const Eigen::Vector2d ballPixel = *scene.camera.pixelOf(sphereCentre, kWidth, kHeight);
  CHECK(greenish(image.at(static_cast<int>(boxPixel.x()), static_cast<int>(boxPixel.y()))));
  CHECK(reddish(image.at(static_cast<int>(ballPixel.x()), static_cast<int>(ballPixel.y()))));
  CHECK(green > 100);
  CHECK(red > 100);

  // A tilted plane is a body to draw (a large quad), unlike the ground.
  world.addBody(engine::BodyDescription::staticBody(
      "slope", engine::ShapeDescription::plane(Vector3(0.3, 1.0, 0.0)), engine::Pose{}));
  CHECK(bodyViewsOf(world).size() == 3);
}

TEST_CASE("Shape meshes face outwards", "[render]") {
  const engine::ShapeDescription shapes[] = {engine::ShapeDescription::box(Vector3(0.1, 0.2, 0.3)),
                                             engine::ShapeDescription::sphere(0.4),
                                             engine::ShapeDescription::capsule(0.2, 0.5)};
  for (const auto& shape : shapes) {
    const ShapeMesh mesh = shapeMesh(shape, 16);
    REQUIRE(!mesh.triangles.empty());
    for (const auto& triangle : mesh.triangles) {
      const Vector3 a = mesh.positions[triangle[0]], b = mesh.positions[triangle[1]],
                    c = mesh.positions[triangle[2]];
      // Every shape is convex about its origin: the winding normal points away from it.
      CHECK((b - a).cross(c - a).dot(a + b + c) > 0.0);
    }
  }
}

TEST_CASE("The same scene renders to the same bytes", "[render]") {
  const FlatSheet sheet;
  RenderScene scene = sheetScene(sheet, Vector3(1.0, 1.5, 2.5));
  scene.ground = true;
  CHECK(renderer().render(scene) == renderer().render(scene));
  CHECK_THAT(renderer().description(), Catch::Matchers::Contains("OpenGL"));
}

TEST_CASE("writePng then readPng gives the same pixels", "[render]") {
  Image image(37, 23);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      std::uint8_t* p = image.at(x, y);
      p[0] = static_cast<std::uint8_t>(7 * x + y);
      p[1] = static_cast<std::uint8_t>(x * y);
      p[2] = static_cast<std::uint8_t>(255 - 11 * y);
    }
  }
  const std::filesystem::path directory = freshDirectory("png");
  writePng(directory / "image.png", image);
  CHECK(readPng(directory / "image.png") == image);
  CHECK_THROWS_WITH(writePng(directory / "missing" / "image.png", image),
                    Catch::Matchers::Contains("missing/image.png"));
  CHECK_THROWS_WITH(readPng(directory / "none.png"), Catch::Matchers::Contains("none.png"));
  std::filesystem::remove_all(directory);
}

TEST_CASE("A contact sheet is a grid of shrunk frames", "[render]") {
  const FlatSheet sheet;
  std::vector<Image> frames;
  // Round the sheet, away from edge-on: three views of the front, two of the back.
  for (const double angle : {0.0, 0.3, 0.6, std::numbers::pi - 0.6, std::numbers::pi - 0.3}) {
    frames.push_back(renderer().render(
        sheetScene(sheet, Vector3(3.0 * std::sin(angle), 0.5, 3.0 * std::cos(angle)))));
  }
  const int columns = 3, downscale = 2;
  const Image sheetImage = contactSheet(frames, columns, downscale);
  const int tileWidth = kWidth / downscale, tileHeight = kHeight / downscale;
  CHECK(sheetImage.width == columns * (tileWidth + kContactSheetGap) + kContactSheetGap);
  CHECK(sheetImage.height == 2 * (tileHeight + kContactSheetGap) + kContactSheetGap);
  const std::uint8_t* gap = sheetImage.at(0, 0);
  for (int tile = 0; tile < 6; ++tile) {
    const int left = kContactSheetGap + (tile % columns) * (tileWidth + kContactSheetGap);
    const int top = kContactSheetGap + (tile / columns) * (tileHeight + kContactSheetGap);
    int differing = 0, clothPixels = 0;
    for (int y = top; y < top + tileHeight; ++y) {
      for (int x = left; x < left + tileWidth; ++x) {
        differing += !std::equal(gap, gap + 3, sheetImage.at(x, y));
        clothPixels += reddish(sheetImage.at(x, y)) || bluish(sheetImage.at(x, y));
      }
    }
    INFO("tile " << tile);
    if (tile < 5) {
      CHECK(differing == tileWidth * tileHeight);  // the frame's background fills the tile
      CHECK(clothPixels > 50);
    } else {
      CHECK(differing == 0);  // no sixth frame
    }
  }

  // From files: every other frame of a folder.
  const std::filesystem::path directory = freshDirectory("sheet");
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i + 1);
    writePng(directory / name, frames[i]);
  }
  const std::vector<std::filesystem::path> picked = everyKthFrame(directory, 2);
  REQUIRE(picked.size() == 3);
  CHECK(picked[1].filename() == "frame_0003.png");
  CHECK(contactSheet(picked, columns, downscale) ==
        contactSheet(std::vector<Image>{frames[0], frames[2], frames[4]}, columns, downscale));
  std::filesystem::remove_all(directory);
  CHECK_THROWS_AS(contactSheet(std::vector<Image>{}, 3, 2), std::invalid_argument);
}

TEST_CASE("Video encoding runs ffmpeg from PATH, and says so when there is none", "[render]") {
  const char* saved = std::getenv("PATH");
  const std::string originalPath = saved != nullptr ? saved : "";
  const std::filesystem::path directory = freshDirectory("video");
  const std::filesystem::path output = directory / "scene.mp4";

  setenv("PATH", directory.c_str(), 1);  // an empty folder: no ffmpeg
  CHECK_FALSE(ffmpegAvailable());
  const VideoResult missing = encodeVideo(directory, "frame_%04d.png", 30.0, output);
  CHECK_FALSE(missing.encoded);
  CHECK_THAT(missing.message, Catch::Matchers::Contains("ffmpeg is not installed"));
  CHECK_FALSE(std::filesystem::exists(output));

  // A stand-in ffmpeg that records its arguments and writes the output file (the last one).
  const std::filesystem::path fake = directory / "ffmpeg";
  // Shell built-ins only: PATH holds nothing else.
  std::ofstream(fake) << "#!/bin/sh\necho \"$@\" > \"" << (directory / "arguments").string()
                      << "\"\nfor last; do :; done\n: > \"$last\"\n";
  chmod(fake.c_str(), 0755);
  CHECK(ffmpegAvailable());
  const VideoResult encoded = encodeVideo(directory, "frame_%04d.png", 30.0, output);
  setenv("PATH", originalPath.c_str(), 1);
  INFO(encoded.message);
  CHECK(encoded.encoded);
  CHECK_THAT(encoded.message, Catch::Matchers::Contains("libx264"));
  CHECK(std::filesystem::exists(output));
  std::stringstream arguments;
  arguments << std::ifstream(directory / "arguments").rdbuf();
  CHECK_THAT(arguments.str(), Catch::Matchers::Contains("-framerate 30 "));
  CHECK_THAT(arguments.str(), Catch::Matchers::Contains((directory / "frame_%04d.png").string()));
  CHECK_THAT(arguments.str(), Catch::Matchers::Contains("-pix_fmt yuv420p"));
  std::filesystem::remove_all(directory);
}
