// Cloths in a scene file (docs/scene_format.md, "cloths"): mesh, pose, material, pins and
// attachments, contact, colours and solver settings. Whether pins fit the mesh is checked once
// the whole scene is read (scene_file.cpp).

#include <limits>

#include "scene_file_parts.h"

namespace largesteps::engine::scene_file {
namespace {

using json::Object;
using json::Range;
using json::Value;

ClothMeshDescription readMesh(const Value& value, const Source& source) {
  Object mesh(value);
  ClothMeshDescription d;
  d.kind = mesh.choice("type", 0, {"grid", "obj"}) == 0 ? ClothMeshKind::Grid : ClothMeshKind::Obj;
  if (d.kind == ClothMeshKind::Grid) {
    d.resolution = mesh.integer("resolution", d.resolution, 2, 1024);
    d.width = mesh.number("width", d.width, Range::positive("m"));
    d.height = mesh.number("height", d.height, Range::positive("m"));
  } else {
    d.scale = mesh.number("scale", d.scale, Range::positive("m per OBJ unit"));
    d.uvScale = mesh.number("uvScale", d.uvScale,
                            Range::nonNegative("m per unit of (u, v); 0: by area"));
    d.obj = readObjAt(mesh.required("file", "a string (the path of an OBJ file)"), source);
  }
  mesh.finish();
  return d;
}

cloth::ClothMaterial readMaterial(const Value& value) {
  Object material(value);
  cloth::ClothMaterial d;
  d.density = material.number("density", d.density, Range::positive("kg/m^2"));
  d.stretchStiffness = material.number("stretch", d.stretchStiffness, Range::positive("N/m"));
  d.shearStiffness = material.number("shear", d.shearStiffness, Range::nonNegative("N/m"));
  d.bendStiffness = material.number("bend", d.bendStiffness, Range::nonNegative("N m"));
  if (const auto damping = material.get("damping")) {
    Object ratios(*damping);
    d.stretchDampingRatio = ratios.number("stretch", d.stretchDampingRatio, Range::nonNegative("s"));
    d.shearDampingRatio = ratios.number("shear", d.shearDampingRatio, Range::nonNegative("s"));
    d.bendDampingRatio = ratios.number("bend", d.bendDampingRatio, Range::nonNegative("s"));
    ratios.finish();
  }
  d.bendModel = material.choice("bendModel", d.bendModel == cloth::BendModel::Angle ? 0 : 1,
                                {"angle", "quadratic"}) == 0
                    ? cloth::BendModel::Angle
                    : cloth::BendModel::Quadratic;
  d.stretchU = material.number("stretchU", d.stretchU, Range::positive());
  d.stretchV = material.number("stretchV", d.stretchV, Range::positive());
  d.maxStretch = material.number("maxStretch", d.maxStretch,
                                 Range::between(0.0, 1.0, "dimensionless; 0: off"));
  d.maxCompression = material.number("maxCompression", d.maxCompression,
                                     Range{.min = 0.0, .max = 1.0, .excludeMax = true,
                                           .unit = "dimensionless; 0: off"});
  material.finish();
  return d;
}

SolverDescription readSolver(const Value& value) {
  Object solver(value);
  SolverDescription d;
  d.integrator = solver.choice("integrator", 0, {"implicit", "explicit"}) == 0
                     ? cloth::IntegratorKind::ImplicitEuler
                     : cloth::IntegratorKind::SymplecticEuler;
  cloth::PcgSettings& pcg = d.linearSolver;
  pcg.preconditioner = solver.choice("preconditioner", 0, {"multigrid", "block-jacobi"}) == 0
                           ? cloth::Preconditioner::Multigrid
                           : cloth::Preconditioner::BlockJacobi;
  pcg.stoppingRule = solver.choice("stopping", 0, {"error", "residual"}) == 0
                         ? cloth::StoppingRule::EnergyError
                         : cloth::StoppingRule::Residual;
  pcg.tolerance = solver.number("tolerance", pcg.tolerance,
                                Range{.min = 0.0, .max = 1.0, .excludeMin = true,
                                      .excludeMax = true, .unit = {}});
  pcg.maxIterations = solver.integer("maxIterations", pcg.maxIterations, 1, 1'000'000);
  pcg.warmStart = solver.boolean("warmStart", pcg.warmStart);
  cloth::StepperSettings& stepper = d.stepper;
  stepper.maxStepSize =
      solver.number("maxStep", stepper.maxStepSize, Range::nonNegative("s; 0: one frame"));
  stepper.stretchChangeLimit =
      solver.number("stretchChangeLimit", stepper.stretchChangeLimit, Range::positive());
  stepper.strainLimit = solver.number("strainLimit", stepper.strainLimit, Range::positive());
  stepper.maxHalvings = solver.integer("maxHalvings", stepper.maxHalvings, 0, 30);
  stepper.growAfter = solver.integer("growAfter", stepper.growAfter, 1, 1000);
  stepper.adaptive = solver.boolean("adaptive", stepper.adaptive);
  d.threads = solver.integer("threads", d.threads, 0, 1024);
  d.budgetMs = solver.number("budgetMs", d.budgetMs, Range::nonNegative("ms; 0: none"));
  solver.finish();
  return d;
}

ParticleSelection readSelection(const Value& value) {
  ParticleSelection d;
  if (value.json().is_number()) {
    d.kind = SelectionKind::Index;
    d.index = value.integer(0, std::numeric_limits<cloth::Index>::max());
    return d;
  }
  const std::string expected =
      "a particle index or an object with one of the keys \"grid\", \"edge\", \"corner\" or "
      "\"near\"";
  if (!value.json().is_object()) value.fail(expected);
  Object selection(value);
  int kinds = 0;
  for (const char* key : {"grid", "edge", "corner", "near"}) kinds += selection.has(key) ? 1 : 0;
  if (kinds != 1) value.fail(expected);
  if (const auto grid = selection.get("grid")) {
    d.kind = SelectionKind::GridPoint;
    const std::vector<Value> ij = grid->elements("2 integers [i, j]");
    if (ij.size() != 2) grid->fail("an array of 2 integers [i, j]");
    d.i = ij[0].integer(0, 1023);
    d.j = ij[1].integer(0, 1023);
  } else if (const auto edge = selection.get("edge")) {
    d.kind = SelectionKind::Edge;
    constexpr GridSide sides[] = {GridSide::U0, GridSide::U1, GridSide::V0, GridSide::V1};
    d.side = sides[edge->choice({"u0", "u1", "v0", "v1"})];
  } else if (const auto corner = selection.get("corner")) {
    d.kind = SelectionKind::Corner;
    constexpr GridCorner corners[] = {GridCorner::U0V0, GridCorner::U1V0, GridCorner::U0V1,
                                      GridCorner::U1V1};
    d.corner = corners[corner->choice({"u0v0", "u1v0", "u0v1", "u1v1"})];
    d.radius = selection.number("radius", 0.0, Range::nonNegative("m"));
  } else if (const auto near = selection.get("near")) {
    d.kind = SelectionKind::Near;
    d.point = near->vector3("m");
    d.radius = selection.required("radius", "a number > 0 (m)").number(Range::positive("m"));
  }
  selection.finish();
  return d;
}

std::vector<ParticleSelection> readSelections(const Value& value) {
  std::vector<ParticleSelection> selections;
  for (const Value& element : value.elements("particle indices and selections"))
    selections.push_back(readSelection(element));
  return selections;
}

AttachmentDescription readAttachment(const Value& value) {
  Object attachment(value);
  AttachmentDescription d;
  d.body = attachment.required("body", "a string (a body's name)").string();
  d.particles = readSelections(
      attachment.required("particles", "an array of particle indices and selections"));
  attachment.finish();
  return d;
}

}  // namespace

ClothDescription readCloth(const Value& value, int index, const Source& source) {
  Object cloth(value);
  ClothDescription d;
  d.name = cloth.string("name", index == 0 ? "cloth" : "cloth" + std::to_string(index));
  if (const auto mesh = cloth.get("mesh")) d.mesh = readMesh(*mesh, source);
  if (const auto pose = cloth.get("pose")) d.pose = readPose(*pose, d.pose);
  if (const auto material = cloth.get("material")) d.material = readMaterial(*material);
  if (const auto pins = cloth.get("pins")) d.pins = readSelections(*pins);
  if (const auto attachments = cloth.get("attachments")) {
    for (const Value& element : attachments->elements("attachments ({\"body\": ...})"))
      d.attachments.push_back(readAttachment(element));
  }
  d.contact.selfContact = cloth.boolean("selfContact", d.contact.selfContact);
  d.contact.thickness = cloth.number("thickness", d.contact.thickness, Range::positive("m"));
  d.frontColour = cloth.colour("frontColour", d.frontColour);
  d.backColour = cloth.colour("backColour", d.backColour);
  if (const auto solver = cloth.get("solver")) d.solver = readSolver(*solver);
  cloth.finish();
  return d;
}

}  // namespace largesteps::engine::scene_file
