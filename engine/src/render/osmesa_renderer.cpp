#include "largesteps/engine/render/osmesa_renderer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "gl_functions.h"
#include "largesteps/engine/render/shape_meshes.h"
#include "scene_shaders.h"

namespace largesteps::engine::render {

namespace {

using Matrix4f = Eigen::Matrix4f;

constexpr int kWantedSamples = 4;
constexpr int kShadowMapSize = 2048;  // texels a side
// Lighting, linear RGB: a slightly warm sun and a bluish sky, chosen so that a white surface
// facing the light reaches about 1.2 and lighter colours clip only there (there is no tone
// mapping; the scene's colours are the surfaces' albedos).
const Vector3 kLightColour(0.95, 0.92, 0.86);
const Vector3 kSkyAmbient(0.30, 0.33, 0.38);
const Vector3 kGroundAmbient(0.12, 0.11, 0.10);

double srgbEncode(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

// OpenGL's orthographic projection of the eye-space box [-halfWidth, halfWidth]^2 x
// [-far, -near] onto [-1, 1]^3.
Matrix4 orthographic(double halfWidth, double near, double far) {
  Matrix4 m = Matrix4::Identity();
  m(0, 0) = 1.0 / halfWidth;
  m(1, 1) = 1.0 / halfWidth;
  m(2, 2) = -2.0 / (far - near);
  m(2, 3) = -(far + near) / (far - near);
  return m;
}

// Vertices of the frame, kFloatsPerVertex floats each (see scene_shaders.h), and the box the
// light's shadow map has to cover (every cloth and every body but planes).
struct FrameGeometry {
  std::vector<float> vertices;
  Eigen::AlignedBox3d casters;

  void add(const Vector3& position, const Vector3& normal, const Vector3& front,
           const Vector3& back, const cloth::Vector2& uv, double checkerSize) {
    const double values[shaders::kFloatsPerVertex] = {
        position.x(), position.y(), position.z(), normal.x(), normal.y(),
        normal.z(),   front.x(),    front.y(),    front.z(),  back.x(),
        back.y(),     back.z(),     uv.x(),       uv.y(),     checkerSize};
    for (const double value : values)
      vertices.push_back(static_cast<float>(value));
  }
  int vertexCount() const { return static_cast<int>(vertices.size()) / shaders::kFloatsPerVertex; }
};

void addCloth(FrameGeometry& geometry, const ClothView& view, std::size_t which) {
  const std::string label = "cloth view " + std::to_string(which);
  if (view.positions == nullptr)
    throw std::invalid_argument(label + ": no positions");
  const cloth::Vector& x = *view.positions;
  if (x.size() % 3 != 0)
    throw std::invalid_argument(label + ": positions are not 3 per particle");
  const auto particles = static_cast<cloth::Index>(x.size() / 3);
  for (const auto& triangle : view.triangles) {
    for (const cloth::Index p : triangle) {
      if (p < 0 || p >= particles) {
        throw std::invalid_argument(label + ": particle " + std::to_string(p) + " out of range (" +
                                    std::to_string(particles) + ")");
      }
    }
  }
  const bool hasCoordinates = !view.cornerCoordinates.empty();
  if (hasCoordinates && view.cornerCoordinates.size() != view.triangles.size()) {
    throw std::invalid_argument(label + ": corner coordinates for " +
                                std::to_string(view.cornerCoordinates.size()) + " triangles, " +
                                std::to_string(view.triangles.size()) + " triangles");
  }
  const double checker = view.checker && hasCoordinates ? view.checkerSize : 0.0;
  const std::vector<Vector3> normals = smoothNormals(x, view.triangles);
  for (std::size_t t = 0; t < view.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      const cloth::Index p = view.triangles[t][c];
      const Vector3 position = cloth::particle(x, p);
      geometry.casters.extend(position);
      geometry.add(position, normals[p], view.frontColour, view.backColour,
                   hasCoordinates ? view.cornerCoordinates[t][c] : cloth::Vector2::Zero(), checker);
    }
  }
}

void addBody(FrameGeometry& geometry, const BodyView& view) {
  const ShapeMesh mesh = shapeMesh(view.shape);
  const bool plane = view.shape.kind == ShapeKind::Plane;
  for (const auto& triangle : mesh.triangles) {
    for (const cloth::Index v : triangle) {
      const Vector3 position = view.pose.toWorld(mesh.positions[v]);
      if (!plane)
        geometry.casters.extend(position);
      geometry.add(position, view.pose.orientation * mesh.normals[v], view.colour, view.colour,
                   cloth::Vector2::Zero(), 0.0);
    }
  }
}

}  // namespace

struct OsmesaRenderer::Implementation {
  int width = 0;
  int height = 0;
  int samples = 1;
  std::string description;
  OSMesaContext context = nullptr;
  std::vector<unsigned char> defaultBuffer;  // OSMesa needs one to make the context current
  GlFunctions gl;
  GLuint sceneProgram = 0, shadowProgram = 0;
  GLuint multisampleFramebuffer = 0, colourBuffer = 0, depthBuffer = 0;
  GLuint resolveFramebuffer = 0, resolveBuffer = 0;
  GLuint shadowFramebuffer = 0, shadowTexture = 0;
  GLuint vertexArray = 0, vertexBuffer = 0;

  void makeCurrent() {
    if (OSMesaMakeCurrent(context, defaultBuffer.data(), GL_UNSIGNED_BYTE, 1, 1) == GL_FALSE) {
      throw std::runtime_error("OSMesa: cannot make the rendering context current");
    }
  }

  void createContext() {
    const int core[] = {OSMESA_FORMAT,
                        OSMESA_RGBA,
                        OSMESA_DEPTH_BITS,
                        0,
                        OSMESA_PROFILE,
                        OSMESA_CORE_PROFILE,
                        OSMESA_CONTEXT_MAJOR_VERSION,
                        3,
                        OSMESA_CONTEXT_MINOR_VERSION,
                        3,
                        0};
    context = OSMesaCreateContextAttribs(core, nullptr);
    if (context == nullptr)
      context = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
    if (context == nullptr) {
      throw std::runtime_error(
          "OSMesa cannot create an OpenGL context (neither core 3.3 nor compatibility); is "
          "Mesa's libosmesa6 installed?");
    }
    defaultBuffer.assign(4, 0);
    makeCurrent();
    gl.load();
    GLint major = 0, minor = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    const auto text = [&](GLenum name) {
      const GLubyte* value = gl.GetString(name);
      return value != nullptr ? std::string(reinterpret_cast<const char*>(value)) : "?";
    };
    description = "OpenGL " + text(GL_VERSION) + ", " + text(GL_RENDERER);
    if (major * 10 + minor < 33) {
      throw std::runtime_error("OSMesa gave " + description + "; the renderer needs 3.3");
    }
  }

  GLuint compile(GLenum kind, const char* source, const char* name) {
    const GLuint shader = gl.CreateShader(kind);
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok == GL_FALSE) {
      char log[2048] = {};
      gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
      gl.DeleteShader(shader);
      throw std::runtime_error(std::string("renderer: the ") + name + " does not compile: " + log);
    }
    return shader;
  }

  GLuint link(const char* vertex, const char* fragment, const char* name) {
    const GLuint program = gl.CreateProgram();
    const GLuint shadersOf[] = {compile(GL_VERTEX_SHADER, vertex, name),
                                compile(GL_FRAGMENT_SHADER, fragment, name)};
    for (const GLuint shader : shadersOf)
      gl.AttachShader(program, shader);
    gl.LinkProgram(program);
    for (const GLuint shader : shadersOf)
      gl.DeleteShader(shader);
    GLint ok = GL_FALSE;
    gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok == GL_FALSE) {
      char log[2048] = {};
      gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("renderer: the ") + name + " does not link: " + log);
    }
    return program;
  }

  void requireComplete(const char* name) {
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error(std::string("renderer: the ") + name +
                               " framebuffer is incomplete (status " + std::to_string(status) +
                               ")");
    }
  }

  void createBuffers() {
    GLint maxSamples = 1, maxSize = 0;
    gl.GetIntegerv(GL_MAX_SAMPLES, &maxSamples);
    gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
    if (width > maxSize || height > maxSize) {
      throw std::invalid_argument("renderer: " + std::to_string(width) + "x" +
                                  std::to_string(height) + " is beyond the driver's " +
                                  std::to_string(maxSize) + " pixels a side");
    }
    samples = std::clamp(static_cast<int>(maxSamples), 1, kWantedSamples);

    gl.GenFramebuffers(1, &multisampleFramebuffer);
    gl.BindFramebuffer(GL_FRAMEBUFFER, multisampleFramebuffer);
    gl.GenRenderbuffers(1, &colourBuffer);
    gl.BindRenderbuffer(GL_RENDERBUFFER, colourBuffer);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colourBuffer);
    gl.GenRenderbuffers(1, &depthBuffer);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depthBuffer);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width,
                                      height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthBuffer);
    requireComplete("multisample");

    gl.GenFramebuffers(1, &resolveFramebuffer);
    gl.BindFramebuffer(GL_FRAMEBUFFER, resolveFramebuffer);
    gl.GenRenderbuffers(1, &resolveBuffer);
    gl.BindRenderbuffer(GL_RENDERBUFFER, resolveBuffer);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               resolveBuffer);
    requireComplete("resolve");

    // Depth compared in the lookup (sampler2DShadow), linear filtering for a bilinear blend of
    // four comparisons; outside the map everything is lit (border depth 1).
    gl.GenTextures(1, &shadowTexture);
    gl.BindTexture(GL_TEXTURE_2D, shadowTexture);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowMapSize, kShadowMapSize, 0,
                  GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    const GLfloat border[] = {1.0f, 1.0f, 1.0f, 1.0f};
    gl.TexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    gl.GenFramebuffers(1, &shadowFramebuffer);
    gl.BindFramebuffer(GL_FRAMEBUFFER, shadowFramebuffer);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadowTexture, 0);
    gl.DrawBuffer(GL_NONE);
    gl.ReadBuffer(GL_NONE);
    requireComplete("shadow");

    gl.GenVertexArrays(1, &vertexArray);
    gl.BindVertexArray(vertexArray);
    gl.GenBuffers(1, &vertexBuffer);
    gl.BindBuffer(GL_ARRAY_BUFFER, vertexBuffer);
    const struct {
      int location, size, offset;
    } attributes[] = {{shaders::kPosition, 3, 0},     {shaders::kNormal, 3, 3},
                      {shaders::kFrontColour, 3, 6},  {shaders::kBackColour, 3, 9},
                      {shaders::kCoordinates, 2, 12}, {shaders::kCheckerSize, 1, 14}};
    for (const auto& attribute : attributes) {
      gl.EnableVertexAttribArray(static_cast<GLuint>(attribute.location));
      gl.VertexAttribPointer(static_cast<GLuint>(attribute.location), attribute.size, GL_FLOAT,
                             GL_FALSE, shaders::kFloatsPerVertex * sizeof(float),
                             reinterpret_cast<const void*>(attribute.offset * sizeof(float)));
    }
  }

  // The context owns every object made in it (none is shared with another context), so
  // destroying it frees the buffers, textures and programs too.
  void release() {
    if (context == nullptr)
      return;
    OSMesaDestroyContext(context);
    context = nullptr;
  }

  GLint uniform(GLuint program, const char* name) { return gl.GetUniformLocation(program, name); }
  void setVector(GLuint program, const char* name, const Vector3& value) {
    gl.Uniform3f(uniform(program, name), static_cast<float>(value.x()),
                 static_cast<float>(value.y()), static_cast<float>(value.z()));
  }
  void setMatrix(GLuint program, const char* name, const Matrix4& value) {
    const Matrix4f single = value.cast<float>();  // column-major, as OpenGL expects
    gl.UniformMatrix4fv(uniform(program, name), 1, GL_FALSE, single.data());
  }

  Image render(const RenderScene& scene);
};

Image OsmesaRenderer::Implementation::render(const RenderScene& scene) {
  const Camera& camera = scene.camera;
  if (!(camera.near > 0.0 && camera.far > camera.near) || camera.position == camera.target ||
      scene.directionToLight.isZero()) {
    throw std::invalid_argument(
        "renderer: the camera needs 0 < near < far and a target apart from its position, and "
        "the light a non-zero direction");
  }
  FrameGeometry geometry;
  for (std::size_t i = 0; i < scene.cloths.size(); ++i)
    addCloth(geometry, scene.cloths[i], i);
  for (const BodyView& body : scene.bodies)
    addBody(geometry, body);
  const int objectVertices = geometry.vertexCount();
  // The ground: a square round the eye, large enough that the fog hides its edge.
  const double groundHalfSize = std::clamp(0.8 * camera.far, 5.0, 200.0);
  if (scene.ground) {
    const Vector3 centre(camera.position.x(), 0.0, camera.position.z());
    const Vector3 corners[4] = {centre + Vector3(-groundHalfSize, 0, -groundHalfSize),
                                centre + Vector3(-groundHalfSize, 0, groundHalfSize),
                                centre + Vector3(groundHalfSize, 0, groundHalfSize),
                                centre + Vector3(groundHalfSize, 0, -groundHalfSize)};
    for (const int corner : {0, 1, 2, 0, 2, 3}) {
      geometry.add(corners[corner], Vector3::UnitY(), scene.groundColour, scene.groundColour,
                   cloth::Vector2::Zero(), 0.0);
    }
  }

  makeCurrent();
  gl.BindVertexArray(vertexArray);
  gl.BindBuffer(GL_ARRAY_BUFFER, vertexBuffer);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(geometry.vertices.size() * sizeof(float)),
                geometry.vertices.data(), GL_STREAM_DRAW);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);

  // The light's orthographic view of the casters' bounding sphere, from far enough along the
  // light to see all of it; the depth range reaches down to the ground below the casters.
  const Vector3 toLight = scene.directionToLight.normalized();
  const bool shadows = scene.shadows && !geometry.casters.isEmpty() && objectVertices > 0;
  Matrix4 lightViewProjection = Matrix4::Identity();
  double shadowWorldTexel = 0.0;
  if (shadows) {
    const Vector3 centre = geometry.casters.center();
    const double radius = std::max(0.5 * geometry.casters.diagonal().norm(), 0.25);
    const double down = std::max(centre.y(), 0.0) / std::max(toLight.y(), 0.2);
    Camera light;
    light.target = centre;
    light.position = centre + 2.0 * radius * toLight;
    light.up = std::abs(toLight.y()) > 0.99 ? Vector3::UnitZ() : Vector3::UnitY();
    lightViewProjection = orthographic(radius, radius, 3.0 * radius + down) * light.viewMatrix();
    shadowWorldTexel = 2.0 * radius / kShadowMapSize;

    gl.BindFramebuffer(GL_FRAMEBUFFER, shadowFramebuffer);
    gl.Viewport(0, 0, kShadowMapSize, kShadowMapSize);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    gl.UseProgram(shadowProgram);
    setMatrix(shadowProgram, "lightViewProjection", lightViewProjection);
    // Casters in front of the light's near plane still cast (clamped to depth 0), and depths
    // are pushed back a little so lit surfaces do not shadow themselves.
    gl.Enable(GL_DEPTH_CLAMP);
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.PolygonOffset(1.5f, 2.0f);
    gl.DrawArrays(GL_TRIANGLES, 0, objectVertices);
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.Disable(GL_DEPTH_CLAMP);
  }

  gl.BindFramebuffer(GL_FRAMEBUFFER, multisampleFramebuffer);
  gl.Viewport(0, 0, width, height);
  const Vector3& sky = scene.backgroundColour;
  gl.ClearColor(static_cast<float>(srgbEncode(sky.x())), static_cast<float>(srgbEncode(sky.y())),
                static_cast<float>(srgbEncode(sky.z())), 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.UseProgram(sceneProgram);
  const GLuint p = sceneProgram;
  setMatrix(p, "viewProjection",
            camera.projectionMatrix(static_cast<double>(width) / height) * camera.viewMatrix());
  setMatrix(p, "lightViewProjection", lightViewProjection);
  setVector(p, "eye", camera.position);
  setVector(p, "toLight", toLight);
  setVector(p, "lightColour", kLightColour);
  setVector(p, "skyAmbient", kSkyAmbient);
  setVector(p, "groundAmbient", kGroundAmbient);
  setVector(p, "background", scene.backgroundColour);
  setVector(p, "groundColour", scene.groundColour);
  gl.Uniform1f(uniform(p, "fogStart"), static_cast<float>(0.35 * groundHalfSize));
  gl.Uniform1f(uniform(p, "fogEnd"), static_cast<float>(groundHalfSize));
  gl.Uniform1i(uniform(p, "useShadows"), shadows ? 1 : 0);
  gl.Uniform1f(uniform(p, "shadowTexel"), 1.0f / kShadowMapSize);
  gl.Uniform1f(uniform(p, "normalOffset"), static_cast<float>(1.5 * shadowWorldTexel));
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, shadowTexture);
  gl.Uniform1i(uniform(p, "shadowMap"), 0);
  gl.Uniform1i(uniform(p, "isGround"), 0);
  if (objectVertices > 0)
    gl.DrawArrays(GL_TRIANGLES, 0, objectVertices);
  if (scene.ground) {
    gl.Uniform1i(uniform(p, "isGround"), 1);
    gl.DrawArrays(GL_TRIANGLES, objectVertices, 6);
  }

  // Resolve the samples into one colour per pixel, then read it back (bottom row first).
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, multisampleFramebuffer);
  gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFramebuffer);
  gl.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolveFramebuffer);
  std::vector<unsigned char> rgba(4 * std::size_t(width) * height);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR) {
    throw std::runtime_error("renderer: OpenGL error " + std::to_string(error));
  }
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    const unsigned char* row = rgba.data() + 4 * std::size_t(height - 1 - y) * width;
    for (int x = 0; x < width; ++x)
      std::copy(row + 4 * x, row + 4 * x + 3, image.at(x, y));
  }
  return image;
}

OsmesaRenderer::OsmesaRenderer(int width, int height)
    : implementation_(std::make_unique<Implementation>()) {
  if (width < 1 || height < 1) {
    throw std::invalid_argument("renderer: the image size must be at least 1x1, not " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  Implementation& self = *implementation_;
  self.width = width;
  self.height = height;
  try {
    self.createContext();
    self.createBuffers();
    self.sceneProgram = self.link(shaders::kSceneVertex, shaders::kSceneFragment, "scene shader");
    self.shadowProgram =
        self.link(shaders::kShadowVertex, shaders::kShadowFragment, "shadow shader");
  } catch (...) {
    self.release();
    throw;
  }
}

OsmesaRenderer::~OsmesaRenderer() {
  implementation_->release();
}

Image OsmesaRenderer::render(const RenderScene& scene) {
  return implementation_->render(scene);
}
int OsmesaRenderer::width() const {
  return implementation_->width;
}
int OsmesaRenderer::height() const {
  return implementation_->height;
}
int OsmesaRenderer::samples() const {
  return implementation_->samples;
}
const std::string& OsmesaRenderer::description() const {
  return implementation_->description;
}

}  // namespace largesteps::engine::render
