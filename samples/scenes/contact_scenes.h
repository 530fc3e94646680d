#pragma once
// The built-in scenes with rigid bodies and cloth-cloth contact (issue 4): drapes over a
// sphere, a box and a capsule, a pleated sheet folding onto itself, two sheets falling onto
// each other, a box swept through a hanging sheet, a sheet on a slope, and a box in a hammock.
// All use a 1 m sheet of options.resolution^2 particles unless said otherwise, a ground plane
// at y = 0 and 30 frames per second.

#include "scenes/built_in_scenes.h"

namespace largesteps::samples {

// A sheet dropped from 0.9 m onto a sphere of radius 0.3 m centred 0.5 m up.
engine::Scene buildDrapeSphere(const SceneOptions& options);
// A sheet dropped from 0.6 m onto a 0.5 m cube standing on the ground (sharp edges).
engine::Scene buildDrapeBox(const SceneOptions& options);
// A sheet dropped from 0.65 m onto a capsule (radius 0.15 m, 0.6 m long) lying along x.
engine::Scene buildDrapeCapsule(const SceneOptions& options);
// A sheet dropped from 1.5 m onto a lying rod of SceneOptions::rodRadius (5 mm) with a 2 mm
// margin, thinner than its particle spacing.
engine::Scene buildDrapeRod(const SceneOptions& options);
// A sheet dropped from 1.5 m onto a plate 2 mm thick (2 mm margin) lying face up, narrower than
// the sheet.
engine::Scene buildDrapePlate(const SceneOptions& options);
// The plate stood on its long edge, its top rim at 0.4 m; the sheet dropped from 1.5 m.
engine::Scene buildDrapeBlade(const SceneOptions& options);
// A sheet dropped from 0.9 m onto the top corner of a cube standing on a corner.
engine::Scene buildDrapeCorner(const SceneOptions& options);
// A bar 5 mm in radius (2 mm margin) moved at SceneOptions::barSpeed through a sheet hanging from
// two clips, turning at barSpin about the direction it moves in.
engine::Scene buildBar(const SceneOptions& options);
// A sheet pleated into three layers 6 cm apart, dropped from 0.3 m: the layers fall onto each
// other (self-contact on unless options.selfContact says off).
engine::Scene buildFold(const SceneOptions& options);
// Two sheets, one above the other and turned 45 degrees, falling onto the ground and each
// other: one cloth of two pieces, so its self-contact covers the pair.
engine::Scene buildTwoSheets(const SceneOptions& options);
// A sheet hanging from clips at its two top corners; a 20 cm kinematic box crosses it at
// 5 m/s and stops 25 cm behind it.
engine::Scene buildSweep(const SceneOptions& options);
// A 0.3 m sheet lying on a box tilted by options.slopeDegrees, friction options.friction
// (default 0.5: a friction angle of 26.6 degrees).
engine::Scene buildSlope(const SceneOptions& options);
// A sheet pinned at its four corners with a 1 kg dynamic box (20 x 10 x 20 cm) dropped onto its middle;
// options.coupled false leaves the box unpushed by the cloth.
engine::Scene buildHammock(const SceneOptions& options);

}  // namespace largesteps::samples
