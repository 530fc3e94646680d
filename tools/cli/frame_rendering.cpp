#include "frame_rendering.h"

#include <chrono>
#include <cstdio>

#include "largesteps/engine/render/image.h"
#include "largesteps/engine/render/video.h"

namespace largesteps::tools {
namespace {

engine::render::Camera cameraOf(const engine::CameraDescription& description) {
  engine::render::Camera camera;
  camera.position = description.position;
  camera.target = description.target;
  camera.fieldOfViewDegrees = description.fieldOfViewDegrees;
  return camera;
}

}  // namespace

FrameRenderer::FrameRenderer(const LoadedScene& loaded, int width, int height,
                             std::filesystem::path directory)
    : loaded_(loaded), directory_(std::move(directory)), renderer_(width, height) {
  for (const auto& entry : std::filesystem::directory_iterator(directory_)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("frame_", 0) == 0 && entry.path().extension() == ".png")
      std::filesystem::remove(entry.path());
  }
  view_.camera = cameraOf(loaded.look.camera);
  const auto& components = loaded.scene.loop->components();
  for (std::size_t k = 0; k < components.size(); ++k) {
    engine::render::ClothView cloth = engine::render::clothViewOf(components[k]->cloth());
    if (k < loaded.look.cloths.size()) {
      cloth.frontColour = loaded.look.cloths[k].frontColour;
      cloth.backColour = loaded.look.cloths[k].backColour;
    }
    view_.cloths.push_back(std::move(cloth));
  }
  for (const engine::RigidBodyDescription& body : loaded.look.bodies)
    bodyColours_.push_back(body.colour);
}

double FrameRenderer::render(int frame) {
  const auto start = std::chrono::steady_clock::now();
  const engine::PhysicsWorld* world = loaded_.scene.world.get();
  view_.bodies.clear();
  if (world != nullptr) view_.bodies = engine::render::bodyViewsOf(*world, bodyColours_);
  const engine::CameraDescription& camera = loaded_.look.camera;
  if (!camera.follow.empty() && world != nullptr) {
    const int body = world->findBody(camera.follow);
    if (body >= 0) {
      const cloth::Vector3 target = world->poseOf(body).position;
      view_.camera.target = target;
      view_.camera.position = target + camera.followOffset;
    }
  }
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.png", frame);
  engine::render::writePng(directory_ / name, renderer_.render(view_));
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

void FrameRenderer::finish(const std::string& sceneName, double framesPerSecond, int frames,
                           std::FILE* report) {
  // About 24 tiles, 6 to a row, each a quarter of the frame's size.
  const int every = std::max(1, frames / 24);
  const auto pngs = engine::render::everyKthFrame(directory_, every);
  if (!pngs.empty()) {
    const std::filesystem::path sheet = directory_ / "contact_sheet.png";
    engine::render::writePng(sheet, engine::render::contactSheet(pngs, 6, 4));
    if (report != nullptr)
      std::fprintf(report, "  contact sheet %s (every %d frames)\n", sheet.string().c_str(), every);
  }
  const engine::render::VideoResult video = engine::render::encodeVideo(
      directory_, "frame_%04d.png", framesPerSecond, directory_ / (sceneName + ".mp4"));
  if (report != nullptr) std::fprintf(report, "  video         %s\n", video.message.c_str());
}

}  // namespace largesteps::tools
