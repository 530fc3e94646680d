// Snapshot files (engine/scene_snapshot.h): every truncation and every flipped byte is refused
// with a SnapshotError naming the file, never read past its end; a snapshot of another scene is
// refused with what does not match; and a refused load leaves the scene as it was.

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "largesteps/engine/scene_snapshot.h"
#include "scene_test_support.h"
#include "scenes/contact_scenes.h"
#include "snapshot_scenes.h"

namespace {

using namespace largesteps;
using Catch::Matchers::Contains;

samples::SceneOptions options(int resolution) {
  samples::SceneOptions o;
  o.resolution = resolution;
  o.cloth.threads = 1;
  return o;
}

std::filesystem::path writeFile(const std::string& name, const std::vector<char>& bytes) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("largesteps_snapshot_file_test_" + name);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

// The snapshot of a short run of `build`.
std::vector<char> snapshotBytes(engine::Scene scene, int frames) {
  testing::runFrames(scene, frames);
  return engine::encodeSnapshot(engine::takeSnapshot(scene));
}

// Loading must throw a SnapshotError whose message holds the file's path and `expected`, and
// leave the scene at frame 0 with its positions as built.
void requireRefused(engine::Scene& scene, const std::filesystem::path& file,
                    const std::string& expected) {
  const cloth::Vector positions = testing::firstCloth(scene).state().positions;
  REQUIRE_THROWS_MATCHES(engine::loadSnapshot(scene, file), engine::SnapshotError,
                         Catch::Matchers::Predicate<engine::SnapshotError>(
                             [&](const engine::SnapshotError& error) {
                               const std::string message = error.what();
                               return message.find(file.string()) != std::string::npos &&
                                      message.find(expected) != std::string::npos;
                             },
                             "names " + file.string() + " and says '" + expected + "'"));
  CHECK(scene.loop->frame() == 0);
  CHECK(testing::firstCloth(scene).state().positions == positions);
}

// FNV-1a over the payload, as the file's checksum (scene_snapshot.h).
std::uint64_t checksum(const char* data, std::size_t size) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= static_cast<unsigned char>(data[k]);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace

TEST_CASE("a truncated snapshot file is refused at every length", "[snapshot][file]") {
  const std::vector<char> bytes = snapshotBytes(samples::buildDrapeSphere(options(6)), 6);
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    const std::vector<char> prefix(bytes.begin(), bytes.begin() + static_cast<long>(length));
    INFO("the first " << length << " of " << bytes.size() << " bytes");
    REQUIRE_THROWS_AS(engine::decodeSnapshot(prefix, "prefix.lss"), engine::SnapshotError);
  }
  engine::Scene scene = samples::buildDrapeSphere(options(6));
  const std::vector<char> half(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
  const auto path = writeFile("half.lss", half);
  requireRefused(scene, path, "truncated or corrupted");
  std::filesystem::remove(path);
}

TEST_CASE("a snapshot file with any byte flipped is refused", "[snapshot][file]") {
  // Box on the ground: bodies, a contact manifold and contact memory, so every part of the
  // format is covered. FNV-1a changes with any one changed byte, so each flip is caught: in the
  // header by its checks, in the payload or the checksum by the checksum.
  const std::vector<char> bytes = snapshotBytes(testing::buildBoxOnGround(), 8);
  REQUIRE_NOTHROW(engine::decodeSnapshot(bytes, "intact.lss"));
  for (std::size_t k = 0; k < bytes.size(); ++k) {
    std::vector<char> flipped = bytes;
    flipped[k] = static_cast<char>(flipped[k] ^ 0x10);
    INFO("byte " << k << " of " << bytes.size());
    REQUIRE_THROWS_AS(engine::decodeSnapshot(flipped, "flipped.lss"), engine::SnapshotError);
  }
  std::vector<char> flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x01);
  engine::Scene scene = testing::buildBoxOnGround();
  const auto path = writeFile("flipped.lss", flipped);
  requireRefused(scene, path, "checksum");
  std::filesystem::remove(path);
}

TEST_CASE("a snapshot file whose lengths lie is refused even with a good checksum",
          "[snapshot][file]") {
  // A payload whose first field, the scene name's length, claims 2^60 bytes; the checksum is
  // made to match, so only the reader's length checks stand between it and the end of the data.
  std::vector<char> bytes = {'L', 'S', 'S', 'N', 'A', 'P', 2, 0};
  const auto append = [&bytes](std::uint64_t value) {
    bytes.resize(bytes.size() + sizeof value);
    std::memcpy(bytes.data() + bytes.size() - sizeof value, &value, sizeof value);
  };
  append(8);                       // the payload's length
  append(std::uint64_t{1} << 60);  // the payload: the scene name's claimed length
  append(checksum(bytes.data() + 16, 8));
  REQUIRE_THROWS_WITH(engine::decodeSnapshot(bytes, "liar.lss"),
                      Contains("liar.lss") && Contains("the scene name has 1152921504606846976"));

  engine::Scene scene = samples::buildHangingSheet(options(6));
  const auto text = writeFile("text.lss", {'h', 'e', 'l', 'l', 'o'});
  requireRefused(scene, text, "not a largesteps snapshot");
  std::filesystem::remove(text);
  requireRefused(scene, "/nonexistent/snapshot.lss", "cannot open");
  std::vector<char> newer = snapshotBytes(samples::buildHangingSheet(options(6)), 1);
  newer[6] = 3;
  const auto future = writeFile("newer.lss", newer);
  requireRefused(scene, future, "version 3, this program reads version 2");
  std::filesystem::remove(future);
}

TEST_CASE("a snapshot of another scene is refused with what does not match", "[snapshot][file]") {
  const auto path =
      writeFile("sheet.lss", snapshotBytes(samples::buildHangingSheet(options(6)), 2));
  {
    engine::Scene finer = samples::buildHangingSheet(options(7));
    requireRefused(finer, path, "cloth 'sheet' has 36 particles, the scene's 49");
  }
  {
    engine::Scene other = samples::buildFreeFall(options(6));
    requireRefused(other, path, "it is of scene 'hanging-sheet', this is 'free-fall'");
  }
  {
    samples::SceneOptions faster = options(6);
    faster.framesPerSecond = 60.0;
    engine::Scene scene = samples::buildHangingSheet(faster);
    requireRefused(scene, path, "frame period");
  }
  std::filesystem::remove(path);

  const auto drape =
      writeFile("drape.lss", snapshotBytes(samples::buildDrapeSphere(options(6)), 2));
  engine::Scene box = samples::buildDrapeBox(options(6));
  box.name = "drape-sphere";  // so that the bodies are what differs
  requireRefused(box, drape, "body 1 is the static 'sphere', the scene's the static 'box'");
  std::filesystem::remove(drape);

  // Counts that fit the file but not the cloth: refused by the restore's checks.
  engine::Scene sheet = samples::buildHangingSheet(options(6));
  engine::SceneSnapshot snapshot = engine::takeSnapshot(sheet);
  snapshot.components.front().cloth.state.positions.resize(9);
  REQUIRE_THROWS_WITH(engine::restoreSnapshot(sheet, snapshot),
                      Contains("cloth 'sheet': the positions: 9 entries, expected 108"));
}

TEST_CASE("a snapshot is taken between frames and written where it can be", "[snapshot][file]") {
  engine::Scene scene = samples::buildDrapeSphere(options(6));
  scene.world->beginFrame(0.0, scene.loop->framePeriod());
  REQUIRE_THROWS_AS(engine::takeSnapshot(scene), std::logic_error);
  scene.world->endFrame(0.0, scene.loop->framePeriod());
  REQUIRE_THROWS_WITH(engine::saveSnapshot(scene, "/nonexistent/dir/s.lss"),
                      Contains("/nonexistent/dir/s.lss") && Contains("cannot write"));
}
