#include "largesteps/engine/obj_mesh.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string_view>
#include <utility>

namespace largesteps::engine {
namespace {

using cloth::Index;
using cloth::Vector2;
using cloth::Vector3;

// The lines of the `v` and `f` records, in order, so that a problem tinyobjloader's arrays show
// can be reported at its line.
struct LineTables {
  std::vector<int> vertexLines;
  std::vector<int> faceLines;
};

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The words of a line after its keyword.
int countWords(std::string_view rest) {
  int words = 0;
  bool inWord = false;
  for (const char c : rest) {
    if (isBlank(c)) {
      inWord = false;
    } else if (!inWord) {
      inWord = true;
      ++words;
    }
  }
  return words;
}

LineTables scanLines(const std::string& text, const std::filesystem::path& file) {
  LineTables tables;
  int line = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line;
    std::string_view content(text.data() + start, end - start);
    start = end + 1;
    while (!content.empty() && isBlank(content.front())) content.remove_prefix(1);
    if (content.size() < 2 || !isBlank(content[1])) continue;
    if (content[0] == 'v') {
      tables.vertexLines.push_back(line);
    } else if (content[0] == 'f') {
      const int corners = countWords(content.substr(1));
      if (corners < 3) {
        throw ObjFileError(file, line, "a face of three or more corners",
                           std::to_string(corners) + (corners == 1 ? " corner" : " corners"));
      }
      tables.faceLines.push_back(line);
    }
  }
  return tables;
}

// tinyobjloader's messages name the line as "line N" or "line: N".
int lineOf(const std::string& message) {
  static const std::regex pattern(R"(line[: ]+([0-9]+))");
  std::smatch match;
  if (std::regex_search(message, match, pattern)) return std::stoi(match[1].str());
  return 0;
}

std::string firstLine(std::string text) {
  const std::size_t end = text.find_first_of("\r\n");
  if (end != std::string::npos) text.resize(end);
  return text.empty() ? "an error without a message" : text;
}

int lineAt(const std::vector<int>& lines, std::size_t index) {
  return index < lines.size() ? lines[index] : 0;
}

// Zero area to round-off: |a x b| small against the sides' lengths.
bool degenerate(double doubleArea, double sidesSquared) {
  return !std::isfinite(doubleArea) || !(doubleArea > 1e-12 * sidesSquared);
}

double doubleArea3(const Vector3& a, const Vector3& b, const Vector3& c) {
  return (b - a).cross(c - a).norm();
}

double doubleArea2(const Vector2& a, const Vector2& b, const Vector2& c) {
  const Vector2 s = b - a, t = c - a;
  return std::abs(s.x() * t.y() - s.y() * t.x());
}

std::vector<Vector3> scaled(const ObjMesh& obj, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0)) {
    throw std::invalid_argument("OBJ scale must be positive and finite, got " +
                                std::to_string(scale));
  }
  std::vector<Vector3> positions = obj.positions;
  for (Vector3& x : positions) x *= scale;
  return positions;
}

void checkAreas3(const ObjMesh& obj, const std::vector<Vector3>& x) {
  for (std::size_t t = 0; t < obj.triangles.size(); ++t) {
    const auto& [a, b, c] = obj.triangles[t];
    const double sides = (x[b] - x[a]).squaredNorm() + (x[c] - x[a]).squaredNorm();
    if (degenerate(doubleArea3(x[a], x[b], x[c]), sides)) {
      throw ObjFileError(obj.file, lineAt(obj.triangleLines, t), "faces of non-zero area",
                         "a face of zero area (its corners are on one line)");
    }
  }
}

std::string linesText(const ObjMesh& obj, const std::vector<std::size_t>& triangles) {
  std::string text;
  for (const std::size_t t : triangles) {
    text += (text.empty() ? "" : ", ") + std::to_string(lineAt(obj.triangleLines, t));
  }
  return text;
}

// Non-manifold edges and neighbours wound against each other.
void checkEdges(const ObjMesh& obj) {
  struct Use {
    std::size_t triangle;
    bool forward;  // runs from the smaller index to the larger
  };
  std::map<std::pair<Index, Index>, std::vector<Use>> edges;
  for (std::size_t t = 0; t < obj.triangles.size(); ++t) {
    for (int corner = 0; corner < 3; ++corner) {
      const Index a = obj.triangles[t][corner], b = obj.triangles[t][(corner + 1) % 3];
      std::vector<Use>& uses = edges[std::minmax(a, b)];
      uses.push_back({t, a < b});
      const std::string edge = "the edge from vertex " + std::to_string(std::min(a, b) + 1) +
                               " to " + std::to_string(std::max(a, b) + 1);
      if (uses.size() > 2) {
        throw ObjFileError(obj.file, lineAt(obj.triangleLines, t),
                           "every edge in at most two faces (a manifold mesh)",
                           edge + " in the faces at lines " +
                               linesText(obj, {uses[0].triangle, uses[1].triangle, t}));
      }
      if (uses.size() == 2 && uses[0].forward == uses[1].forward) {
        throw ObjFileError(obj.file, lineAt(obj.triangleLines, t),
                           "neighbouring faces wound the same way",
                           edge + " run the same way by the faces at lines " +
                               linesText(obj, {uses[0].triangle, t}) + " (flip one)");
      }
    }
  }
}

}  // namespace

ObjFileError::ObjFileError(std::filesystem::path file, int line, std::string expected,
                           std::string got)
    : std::runtime_error((line > 0 ? file.string() + ":" + std::to_string(line) : file.string()) +
                         ": expected " + expected + ", got " + got),
      file_(std::move(file)),
      line_(line),
      expected_(std::move(expected)),
      got_(std::move(got)) {}

std::string ObjFileError::location() const {
  return line_ > 0 ? file_.string() + ":" + std::to_string(line_) : file_.string();
}

ObjMesh readObj(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw ObjFileError(file, 0, "a readable OBJ file", "a file that cannot be opened");
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  const std::string text = buffer.str();
  LineTables lines = scanLines(text, file);

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // split here, so every triangle knows its face's line
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  // From a string: `mtllib` is ignored, so no material file is looked for.
  if (!reader.ParseFromString(text, "", config)) {
    throw ObjFileError(file, lineOf(reader.Error()), "a valid OBJ file",
                       "\"" + firstLine(reader.Error()) + "\"");
  }
  const tinyobj::attrib_t& attrib = reader.GetAttrib();

  ObjMesh mesh;
  mesh.file = file;
  const auto vertexCount = static_cast<Index>(attrib.vertices.size() / 3);
  const auto uvCount = static_cast<Index>(attrib.texcoords.size() / 2);
  if (lines.vertexLines.size() != static_cast<std::size_t>(vertexCount))
    lines.vertexLines.assign(vertexCount, 0);
  mesh.vertexLines = lines.vertexLines;
  for (Index k = 0; k < vertexCount; ++k) {
    const Vector3 x(attrib.vertices[3 * k], attrib.vertices[3 * k + 1], attrib.vertices[3 * k + 2]);
    if (!x.allFinite())
      throw ObjFileError(file, mesh.vertexLines[k], "finite coordinates", "a non-finite one");
    mesh.positions.push_back(x);
  }

  std::size_t faceCount = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) faceCount += shape.mesh.num_face_vertices.size();
  if (faceCount != lines.faceLines.size()) lines.faceLines.assign(faceCount, 0);

  bool everyCornerHasUv = true;
  std::size_t face = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    std::size_t offset = 0;
    for (const unsigned char corners : shape.mesh.num_face_vertices) {
      const int line = lines.faceLines[face++];
      std::vector<Index> vertices;
      std::vector<Vector2> uv;
      for (std::size_t c = 0; c < corners; ++c) {
        const tinyobj::index_t& index = shape.mesh.indices[offset + c];
        if (index.vertex_index < 0 || index.vertex_index >= vertexCount) {
          throw ObjFileError(file, line,
                             "vertex numbers in 1.." + std::to_string(vertexCount),
                             std::to_string(index.vertex_index + 1));
        }
        vertices.push_back(index.vertex_index);
        if (index.texcoord_index < 0) {
          if (everyCornerHasUv) mesh.firstLineWithoutUv = line;
          everyCornerHasUv = false;
          continue;
        }
        if (index.texcoord_index >= uvCount) {
          throw ObjFileError(file, line,
                             "texture coordinate numbers in 1.." + std::to_string(uvCount),
                             std::to_string(index.texcoord_index + 1));
        }
        const Vector2 t(attrib.texcoords[2 * index.texcoord_index],
                        attrib.texcoords[2 * index.texcoord_index + 1]);
        if (!t.allFinite()) throw ObjFileError(file, line, "finite (u, v)", "a non-finite one");
        uv.push_back(t);
      }
      offset += corners;
      for (std::size_t c = 1; c + 1 < vertices.size(); ++c) {  // a fan from the first corner
        mesh.triangles.push_back({vertices[0], vertices[c], vertices[c + 1]});
        mesh.triangleLines.push_back(line);
        if (uv.size() == vertices.size()) mesh.uv.push_back({uv[0], uv[c], uv[c + 1]});
      }
    }
  }
  if (mesh.triangles.empty()) throw ObjFileError(file, 0, "at least one face (an f line)", "none");
  if (!everyCornerHasUv) mesh.uv.clear();
  return mesh;
}

cloth::TriangleMesh clothMeshFromObj(const ObjMesh& obj, double scale, double uvScale) {
  if (!(std::isfinite(uvScale) && uvScale >= 0.0)) {
    throw std::invalid_argument("OBJ uvScale must be finite and not negative, got " +
                                std::to_string(uvScale));
  }
  if (obj.uv.size() != obj.triangles.size()) {
    throw ObjFileError(obj.file, obj.firstLineWithoutUv,
                       "(u, v) on every face corner (f v/vt ...), the cloth's rest shape",
                       "a face without them");
  }
  cloth::TriangleMesh mesh;
  mesh.positions = scaled(obj, scale);
  mesh.triangles = obj.triangles;
  checkAreas3(obj, mesh.positions);
  double area3 = 0.0, areaUv = 0.0;
  for (std::size_t t = 0; t < obj.triangles.size(); ++t) {
    const auto& [a, b, c] = obj.triangles[t];
    const auto& [ua, ub, uc] = obj.uv[t];
    const double uvArea = doubleArea2(ua, ub, uc);
    if (degenerate(uvArea, (ub - ua).squaredNorm() + (uc - ua).squaredNorm())) {
      throw ObjFileError(obj.file, lineAt(obj.triangleLines, t),
                         "faces of non-zero area in (u, v)",
                         "a face of zero area in (u, v) (its texture corners are on one line)");
    }
    areaUv += uvArea;
    area3 += doubleArea3(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
  }
  checkEdges(obj);
  std::vector<bool> used(obj.positions.size(), false);
  for (const auto& triangle : obj.triangles) {
    for (const Index corner : triangle) used[corner] = true;
  }
  for (std::size_t k = 0; k < used.size(); ++k) {
    if (!used[k]) {
      throw ObjFileError(obj.file, lineAt(obj.vertexLines, k), "every vertex in some face",
                         "vertex " + std::to_string(k + 1) + " in none (a cloth particle "
                         "needs a triangle to have mass)");
    }
  }
  const double metresPerUv = uvScale > 0.0 ? uvScale : std::sqrt(area3 / areaUv);
  for (const auto& corners : obj.uv) {
    mesh.restCoordinates.push_back({metresPerUv * corners[0], metresPerUv * corners[1],
                                    metresPerUv * corners[2]});
  }
  // Everything validateMesh looks at has been checked above with its line; this is a guard.
  if (const std::string problem = cloth::validateMesh(mesh); !problem.empty())
    throw ObjFileError(obj.file, 0, "a mesh a cloth can be made of", problem);
  return mesh;
}

ShapeDescription bodyShapeFromObj(const ObjMesh& obj, double scale) {
  std::vector<Vector3> positions = scaled(obj, scale);
  checkAreas3(obj, positions);
  return ShapeDescription::triangleMesh(std::move(positions), obj.triangles);
}

}  // namespace largesteps::engine
