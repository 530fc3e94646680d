#pragma once
// GLSL 3.30 sources of the renderer's two programs: the shadow pass (depth from the light) and
// the scene pass. Lighting is computed in linear RGB and encoded to sRGB at the end.

namespace largesteps::engine::render::shaders {

// Vertex attributes, one vertex per triangle corner (positions and normals in world
// coordinates; the renderer moves bodies to their poses on the CPU).
inline constexpr int kPosition = 0;     // vec3, m
inline constexpr int kNormal = 1;       // vec3, unit, the front side's normal
inline constexpr int kFrontColour = 2;  // vec3, linear RGB
inline constexpr int kBackColour = 3;   // vec3, linear RGB
inline constexpr int kCoordinates = 4;  // vec2, the cloth's (u, v), m
inline constexpr int kCheckerSize = 5;  // float, m; 0 for no checkerboard
inline constexpr int kFloatsPerVertex = 15;

inline constexpr const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 lightViewProjection;
void main() { gl_Position = lightViewProjection * vec4(position, 1.0); }
)";

inline constexpr const char* kShadowFragment = R"(#version 330 core
void main() {}
)";

inline constexpr const char* kSceneVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 frontColour;
layout(location = 3) in vec3 backColour;
layout(location = 4) in vec2 coordinates;
layout(location = 5) in float checkerSize;
uniform mat4 viewProjection;
out vec3 worldPosition;
out vec3 worldNormal;
out vec3 front;
out vec3 back;
out vec2 uv;
out float checker;
void main() {
  worldPosition = position;
  worldNormal = normal;
  front = frontColour;
  back = backColour;
  uv = coordinates;
  checker = checkerSize;
  gl_Position = viewProjection * vec4(position, 1.0);
}
)";

inline constexpr const char* kSceneFragment = R"(#version 330 core
in vec3 worldPosition;
in vec3 worldNormal;
in vec3 front;
in vec3 back;
in vec2 uv;
in float checker;
out vec4 colour;

uniform vec3 eye;
uniform vec3 toLight;            // unit
uniform vec3 lightColour;        // linear RGB of the direct light
uniform vec3 skyAmbient;         // ambient from straight above
uniform vec3 groundAmbient;      // ambient from straight below (light bounced off the ground)
uniform vec3 background;         // linear RGB, what the fog fades to
uniform float fogStart;          // m from the eye
uniform float fogEnd;
uniform int isGround;
uniform vec3 groundColour;
uniform int useShadows;
uniform sampler2DShadow shadowMap;
uniform mat4 lightViewProjection;
uniform float shadowTexel;       // one shadow-map texel, in texture coordinates
uniform float normalOffset;      // m: receivers are looked up this far out along their normal

// The fraction of the light that reaches the point: a 5 x 5 grid of bilinear depth
// comparisons (percentage-closer filtering), spread over about four texels each way, softens
// the shadow's edge. Looking the point up slightly out along its normal keeps a surface from
// shadowing itself at grazing light.
float lit(vec3 n) {
  if (useShadows == 0) return 1.0;
  vec4 light = lightViewProjection * vec4(worldPosition + normalOffset * n, 1.0);
  vec3 p = light.xyz / light.w * 0.5 + 0.5;
  if (p.z > 1.0 || any(lessThan(p.xy, vec2(0.0))) || any(greaterThan(p.xy, vec2(1.0))))
    return 1.0;  // outside the map: lit, without the 25 lookups
  float sum = 0.0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      sum += texture(shadowMap, vec3(p.xy + 1.6 * shadowTexel * vec2(i, j), p.z));
  return sum / 25.0;
}

// Dark lines on the ground along x and z every metre, about 1.2 pixels wide whatever the
// distance (the line's distance is measured in pixels with fwidth), faded out where a metre
// shrinks to a few pixels, before the lines would alias into moire.
float gridLine(vec2 xz) {
  vec2 perPixel = fwidth(xz);
  vec2 distanceInPixels = abs(fract(xz - 0.5) - 0.5) / max(perPixel, vec2(1e-6));
  float line = 1.0 - clamp(min(distanceInPixels.x, distanceInPixels.y) / 1.2, 0.0, 1.0);
  float fade = 1.0 - smoothstep(0.08, 0.25, max(perPixel.x, perPixel.y));
  return line * fade;
}

vec3 encodeSrgb(vec3 linear) {
  linear = clamp(linear, 0.0, 1.0);
  return mix(12.92 * linear, 1.055 * pow(linear, vec3(1.0 / 2.4)) - 0.055,
             step(vec3(0.0031308), linear));
}

void main() {
  vec3 n = normalize(worldNormal);
  vec3 albedo;
  float shininess = 0.12;
  if (isGround == 1) {
    n = vec3(0.0, 1.0, 0.0);
    albedo = mix(groundColour, 0.55 * groundColour, gridLine(worldPosition.xz));
    shininess = 0.03;
  } else {
    // Two-sided lighting: the back side has its own colour and the opposite normal.
    albedo = gl_FrontFacing ? front : back;
    if (!gl_FrontFacing) n = -n;
    if (checker > 0.0) {
      vec2 cell = floor(uv / checker);
      albedo *= mod(cell.x + cell.y, 2.0) < 0.5 ? 1.0 : 0.6;
    }
  }
  vec3 toEye = normalize(eye - worldPosition);
  float diffuse = max(dot(n, toLight), 0.0);
  float shadow = diffuse > 0.0 ? lit(n) : 0.0;
  vec3 halfway = normalize(toLight + toEye);
  float specular = diffuse > 0.0 ? shininess * pow(max(dot(n, halfway), 0.0), 40.0) : 0.0;
  vec3 ambient = mix(groundAmbient, skyAmbient, 0.5 + 0.5 * n.y);
  vec3 linear = albedo * (ambient + lightColour * diffuse * shadow) +
                lightColour * specular * shadow;
  float fog = smoothstep(fogStart, fogEnd, length(eye - worldPosition));
  colour = vec4(encodeSrgb(mix(linear, background, fog)), 1.0);
}
)";

}  // namespace largesteps::engine::render::shaders
