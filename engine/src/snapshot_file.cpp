// The snapshot file (scene_snapshot.h): a header, the payload in a fixed order, a checksum.
// Reading checks every length against what is left before it allocates or copies, so a
// truncated or corrupted file is refused with a message, never read past its end.

#include <bit>
#include <cstring>
#include <type_traits>

#include "largesteps/engine/scene_snapshot.h"

namespace largesteps::engine {
namespace {

static_assert(std::endian::native == std::endian::little,
              "snapshot files hold little-endian values, written as they are in memory");

constexpr char kMagic[6] = {'L', 'S', 'S', 'N', 'A', 'P'};
// 2: the contact memory holds the obstacle-edge springs' loads.
constexpr std::uint16_t kVersion = 2;
constexpr std::size_t kHeaderSize = sizeof kMagic + sizeof(std::uint16_t) + sizeof(std::uint64_t);
constexpr std::size_t kChecksumSize = sizeof(std::uint64_t);

// FNV-1a, 64 bits: enough to catch a flipped byte or a wrong block, not an adversary.
std::uint64_t checksum(const char* data, std::size_t size) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= static_cast<unsigned char>(data[k]);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

class Writer {
 public:
  std::vector<char> bytes;

  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    raw(&v, sizeof v);
  }
  void raw(const void* data, std::size_t size) {
    const char* begin = static_cast<const char*>(data);
    bytes.insert(bytes.end(), begin, begin + size);
  }
  void text(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  template <class T>
  void list(const T* data, std::size_t count) {
    value(static_cast<std::uint64_t>(count));
    raw(data, count * sizeof(T));
  }
  template <class T>
  void list(const std::vector<T>& v) {
    list(v.data(), v.size());
  }
  void list(const cloth::Vector& v) { list(v.data(), static_cast<std::size_t>(v.size())); }
  void vector3(const cloth::Vector3& v) { raw(v.data(), 3 * sizeof(double)); }
};

class Reader {
 public:
  Reader(const char* data, std::size_t size, const std::string& source)
      : data_(data), size_(size), source_(source) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw SnapshotError("snapshot " + source_ + ": " + message);
  }
  void need(std::size_t size, const char* what) const {
    if (size > size_ - position_)
      fail(std::string("truncated or corrupted: ") + what + " needs " + std::to_string(size) +
           " bytes at byte " + std::to_string(kHeaderSize + position_) + ", " +
           std::to_string(size_ - position_) + " are left");
  }
  template <class T>
  T value(const char* what) {
    T v;
    need(sizeof v, what);
    std::memcpy(&v, data_ + position_, sizeof v);
    position_ += sizeof v;
    return v;
  }
  // A length whose elements of `elementSize` bytes fit in what is left.
  std::size_t count(std::size_t elementSize, const char* what) {
    const auto n = value<std::uint64_t>(what);
    if (n > (size_ - position_) / elementSize)
      fail(std::string("truncated or corrupted: ") + what + " has " + std::to_string(n) +
           " entries, more than the " + std::to_string(size_ - position_) + " bytes left hold");
    return static_cast<std::size_t>(n);
  }
  std::string text(const char* what) {
    const std::size_t n = count(1, what);
    std::string s(data_ + position_, n);
    position_ += n;
    return s;
  }
  template <class T>
  void list(std::vector<T>& v, const char* what) {
    v.resize(count(sizeof(T), what));
    if (!v.empty())
      std::memcpy(v.data(), data_ + position_, v.size() * sizeof(T));
    position_ += v.size() * sizeof(T);
  }
  void list(cloth::Vector& v, const char* what) {
    v.resize(static_cast<Eigen::Index>(count(sizeof(double), what)));
    if (v.size() > 0)
      std::memcpy(v.data(), data_ + position_, v.size() * sizeof(double));
    position_ += static_cast<std::size_t>(v.size()) * sizeof(double);
  }
  cloth::Vector3 vector3(const char* what) {
    need(3 * sizeof(double), what);
    cloth::Vector3 v;
    std::memcpy(v.data(), data_ + position_, 3 * sizeof(double));
    position_ += 3 * sizeof(double);
    return v;
  }
  bool done() const { return position_ == size_; }

 private:
  const char* data_;
  std::size_t size_;
  std::size_t position_ = 0;
  const std::string& source_;
};

template <class T>
T checkedEnum(Reader& in, int last, const char* what) {
  const auto v = in.value<std::int32_t>(what);
  if (v < 0 || v > last)
    in.fail(std::string(what) + " " + std::to_string(v) + " is not known");
  return static_cast<T>(v);
}

void writeCloth(Writer& out, const cloth::ClothSnapshot& snapshot) {
  const cloth::ClothState& state = snapshot.state;
  out.list(state.positions);
  out.list(state.velocities);
  out.list(state.lastVelocityChange);
  out.value(state.time);
  out.value(state.nextStepSize);
  out.value(static_cast<std::int32_t>(state.goodStepsInARow));
  out.value(static_cast<std::uint64_t>(snapshot.constraints.size()));
  for (const cloth::ParticleConstraint& constraint : snapshot.constraints) {
    out.value(static_cast<std::int32_t>(constraint.particle));
    out.value(static_cast<std::int32_t>(constraint.kind));
    out.vector3(constraint.axis);
    out.vector3(constraint.anchor);
    out.vector3(constraint.anchorVelocity);
  }
  const cloth::ContactMemory& contact = snapshot.contact;
  out.list(contact.released);
  out.list(contact.wasContact);
  out.list(contact.sliding);
  out.list(contact.lastNormalForce);
  out.list(contact.edgeLoad);
  out.list(contact.frictionDirection);
  out.list(contact.sideReference);
  out.list(contact.releasedList);
  out.list(contact.lastContacts);
}

void readCloth(Reader& in, cloth::ClothSnapshot& snapshot) {
  cloth::ClothState& state = snapshot.state;
  in.list(state.positions, "the positions");
  in.list(state.velocities, "the velocities");
  in.list(state.lastVelocityChange, "the last velocity change");
  state.time = in.value<double>("the cloth's time");
  state.nextStepSize = in.value<double>("the step size");
  state.goodStepsInARow = in.value<std::int32_t>("the count of good steps");
  // A constraint is 80 bytes: two 32-bit integers and three 3-vectors.
  snapshot.constraints.resize(in.count(8 + 9 * sizeof(double), "the constraints"));
  for (cloth::ParticleConstraint& constraint : snapshot.constraints) {
    constraint.particle = in.value<std::int32_t>("a constraint's particle");
    constraint.kind = checkedEnum<cloth::ConstraintKind>(in, 2, "constraint kind");
    constraint.axis = in.vector3("a constraint's axis");
    constraint.anchor = in.vector3("a constraint's anchor");
    constraint.anchorVelocity = in.vector3("a constraint's anchor velocity");
  }
  cloth::ContactMemory& contact = snapshot.contact;
  in.list(contact.released, "the released flags");
  in.list(contact.wasContact, "the contact flags");
  in.list(contact.sliding, "the sliding flags");
  in.list(contact.lastNormalForce, "the normal forces");
  in.list(contact.edgeLoad, "the edge loads");
  in.list(contact.frictionDirection, "the friction directions");
  in.list(contact.sideReference, "the side reference");
  in.list(contact.releasedList, "the released list");
  in.list(contact.lastContacts, "the last contacts");
}

}  // namespace

std::vector<char> encodeSnapshot(const SceneSnapshot& snapshot) {
  Writer out;
  out.text(snapshot.sceneName);
  out.value(static_cast<std::int32_t>(snapshot.frame));
  out.value(snapshot.framePeriod);
  out.value(static_cast<std::uint8_t>(snapshot.hasWorld));
  out.value(snapshot.worldTime);
  out.value(static_cast<std::uint64_t>(snapshot.bodies.size()));
  for (const BodySnapshot& body : snapshot.bodies) {
    out.text(body.name);
    out.value(static_cast<std::int32_t>(body.motion));
    out.value(body.transform);
    out.value(body.interpolationTransform);
    out.value(body.linearVelocity);
    out.value(body.angularVelocity);
    out.value(body.interpolationLinearVelocity);
    out.value(body.interpolationAngularVelocity);
    out.value(static_cast<std::int32_t>(body.activationState));
    out.value(body.deactivationTime);
    out.value(body.hitFraction);
  }
  out.value(static_cast<std::uint64_t>(snapshot.manifolds.size()));
  for (const ManifoldSnapshot& manifold : snapshot.manifolds) {
    out.value(static_cast<std::int32_t>(manifold.body0));
    out.value(static_cast<std::int32_t>(manifold.body1));
    out.list(manifold.points);
  }
  out.value(static_cast<std::uint64_t>(snapshot.components.size()));
  for (const ClothComponentSnapshot& component : snapshot.components) {
    out.text(component.name);
    out.value(component.particleCount);
    out.value(component.triangleCount);
    out.value(static_cast<std::int32_t>(component.framesOverBudget));
    out.value(static_cast<std::uint8_t>(component.lastFrameOverBudget));
    writeCloth(out, component.cloth);
  }

  Writer file;
  file.raw(kMagic, sizeof kMagic);
  file.value(kVersion);
  file.value(static_cast<std::uint64_t>(out.bytes.size()));
  file.raw(out.bytes.data(), out.bytes.size());
  file.value(checksum(out.bytes.data(), out.bytes.size()));
  return std::move(file.bytes);
}

SceneSnapshot decodeSnapshot(const std::vector<char>& bytes, const std::string& source) {
  const std::string prefix = "snapshot " + source + ": ";
  if (bytes.size() < kHeaderSize + kChecksumSize || std::memcmp(bytes.data(), kMagic, 6) != 0)
    throw SnapshotError(prefix + "not a largesteps snapshot (it does not start with LSSNAP and " +
                        "a header)");
  std::uint16_t version = 0;
  std::uint64_t length = 0;
  std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
  std::memcpy(&length, bytes.data() + sizeof kMagic + sizeof version, sizeof length);
  if (version != kVersion)
    throw SnapshotError(prefix + "version " + std::to_string(version) +
                        ", this program reads version " + std::to_string(kVersion));
  const std::size_t held = bytes.size() - kHeaderSize - kChecksumSize;
  if (length != held)
    throw SnapshotError(prefix + "truncated or corrupted: its header announces " +
                        std::to_string(length) + " bytes of data, it holds " +
                        std::to_string(held));
  const char* payload = bytes.data() + kHeaderSize;
  std::uint64_t stored = 0;
  std::memcpy(&stored, payload + held, sizeof stored);
  if (stored != checksum(payload, held))
    throw SnapshotError(prefix + "corrupted: its checksum does not match its contents");

  Reader in(payload, held, source);
  SceneSnapshot snapshot;
  snapshot.sceneName = in.text("the scene name");
  snapshot.frame = in.value<std::int32_t>("the frame");
  snapshot.framePeriod = in.value<double>("the frame period");
  snapshot.hasWorld = in.value<std::uint8_t>("the world flag") != 0;
  snapshot.worldTime = in.value<double>("the world time");
  // A body is at least 320 bytes: its name's length, 38 reals and two 32-bit integers.
  snapshot.bodies.resize(in.count(8 + 38 * sizeof(double) + 8, "the bodies"));
  for (BodySnapshot& body : snapshot.bodies) {
    body.name = in.text("a body's name");
    body.motion = checkedEnum<Motion>(in, 2, "body motion");
    body.transform = in.value<std::array<double, 12>>("a body's transform");
    body.interpolationTransform = in.value<std::array<double, 12>>("a body's transform");
    body.linearVelocity = in.value<std::array<double, 3>>("a body's velocity");
    body.angularVelocity = in.value<std::array<double, 3>>("a body's velocity");
    body.interpolationLinearVelocity = in.value<std::array<double, 3>>("a body's velocity");
    body.interpolationAngularVelocity = in.value<std::array<double, 3>>("a body's velocity");
    body.activationState = in.value<std::int32_t>("a body's activation state");
    body.deactivationTime = in.value<double>("a body's deactivation time");
    body.hitFraction = in.value<double>("a body's hit fraction");
  }
  snapshot.manifolds.resize(in.count(16, "the contact manifolds"));
  for (ManifoldSnapshot& manifold : snapshot.manifolds) {
    manifold.body0 = in.value<std::int32_t>("a contact manifold's body");
    manifold.body1 = in.value<std::int32_t>("a contact manifold's body");
    in.list(manifold.points, "a contact manifold's points");
  }
  snapshot.components.resize(in.count(8, "the cloths"));
  for (ClothComponentSnapshot& component : snapshot.components) {
    component.name = in.text("a cloth's name");
    component.particleCount = in.value<std::int64_t>("a cloth's particle count");
    component.triangleCount = in.value<std::int64_t>("a cloth's triangle count");
    component.framesOverBudget = in.value<std::int32_t>("a cloth's frames over budget");
    component.lastFrameOverBudget = in.value<std::uint8_t>("a cloth's budget flag") != 0;
    readCloth(in, component.cloth);
  }
  if (!in.done())
    in.fail("corrupted: data left over after the last cloth");
  return snapshot;
}

}  // namespace largesteps::engine
