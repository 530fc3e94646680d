#include "scene_options.h"

#include <algorithm>
#include <cstdio>
#include <iterator>

namespace largesteps::tools {

const char* const kSceneFlagsHelp =
    "  --res N               particles along each side of the sheet (3..256; largesteps bench\n"
    "                        reports what each size costs with each solver)\n"
    "  --frames N            frames to simulate\n"
    "  --fps F               frames per second (the frame is the largest step)\n"
    "  --integrator NAME     implicit (default) or explicit\n"
    "  --stiffness-scale S   multiply the stretch stiffness\n"
    "  --bend-model M        angle (the paper's, default) or quadratic (material.h)\n"
    "  --tolerance T         relative tolerance of the PCG's stopping rule; what it bounds\n"
    "                        depends on the rule: the estimated error of dv in the mass norm\n"
    "                        (error) or the preconditioned residual against the start's (residual)\n"
    "  --preconditioner P    multigrid (default) or block-jacobi (the paper's filtered PCG)\n"
    "  --stopping R          error (default: dv's estimated error) or residual (the classic rule)\n"
    "  --paper-solver        the paper's solver: block-jacobi, residual rule, tolerance 0.01\n"
    "                        (a later --preconditioner, --stopping or --tolerance overrides one)\n"
    "  --threads N           threads of a step (0..256; 0, the default, takes every core); the\n"
    "                        results are the same for any count\n"
    "  --warm-start          start each solve from the previous dv (off: from z)\n"
    "  --stretch-limit L     largest stretch change a step may make before it is retried\n"
    "  --max-halvings N      the smallest step is one frame / 2^N (default 10)\n"
    "  --fixed-steps         one step per frame, no retries (for comparisons)\n"
    "  --max-iterations N    guard on the PCG (a solve reaching it is a failed step)\n"
    "  --self-contact on|off cloth-cloth contact (default: the scene's choice; on for fold and\n"
    "                        two-sheets)\n"
    "  --thickness T         cloth thickness for cloth-cloth contact, m (default 0.004)\n"
    "  --friction MU         Coulomb friction of the scene's obstacles (default: the scene's)\n"
    "  --slope DEGREES       the tilt of the slope scene's box (default 20)\n"
    "  --uncoupled           the hammock's box is not pushed by the cloth\n"
    "  --rod-radius R        the drape-rod scene's rod radius, m (default 0.005)\n"
    "  --box-mass M          the hammock's box mass, kg (default 1)\n"
    "  --ball                the hammock holds a ball of 0.1 m radius instead of the box\n"
    "  --bar-speed V         the bar scene's speed through the sheet, m/s (default 3)\n"
    "  --bar-spin W          the bar scene's turning rate, rad/s (default 0)\n"
    "  --budget MS           CPU ms per frame each cloth keeps to (0: none; frame_budget.h)\n"
    "  --hitch FRAME:MS      frame FRAME lasts MS ms of simulated time (a game's stall);\n"
    "                        may be given several times\n"
    "  --work-clock A:I      the budget charges A ms per attempt and I ms per CG iteration\n"
    "                        instead of reading the CPU clock: reproducible budgeted runs\n"
    "  --max-stretch S       strain limiting: largest stretch |w| - 1 a step leaves (0.1; 0: off)\n"
    "  --max-compression S   strain limiting: largest compression (0.1; 0: off)\n";

namespace {

// --hitch FRAME:MS, frame 1 to 1e6, 0.001 to 60,000 ms.
std::pair<int, double> parseHitch(const std::string& flag, ArgumentList& arguments) {
  const std::string value = arguments.value(flag);
  int frame = 0;
  double milliseconds = 0.0;
  char end = 0;
  if (std::sscanf(value.c_str(), "%d:%lf%c", &frame, &milliseconds, &end) != 2 || frame < 1 ||
      frame > 1000000 || !(milliseconds >= 0.001) || !(milliseconds <= 60000.0)) {
    arguments.fail(flag + " expects FRAME:MS (a frame of 1 or more and 0.001 to 60000 ms), got '" +
                   value + "'");
  }
  return {frame, 1e-3 * milliseconds};
}

}  // namespace

std::pair<double, double> parseWorkClock(const std::string& flag, ArgumentList& arguments) {
  const std::string value = arguments.value(flag);
  double attempt = 0.0, iteration = 0.0;
  char end = 0;
  if (std::sscanf(value.c_str(), "%lf:%lf%c", &attempt, &iteration, &end) != 2 ||
      !(attempt >= 0.0 && attempt <= 1000.0) || !(iteration >= 0.0 && iteration <= 1000.0) ||
      attempt + iteration <= 0.0) {
    arguments.fail(flag + " expects A:I (ms per attempt and per CG iteration, 0 to 1000, not "
                   "both 0), got '" + value + "'");
  }
  return {attempt, iteration};
}

bool parseSceneFlag(const std::string& flag, ArgumentList& arguments,
                    samples::SceneOptions& options, RunConditions& conditions) {
  if (flag == "--budget") {
    conditions.budgetMs = arguments.number(flag, 0.0, 1e6);
  } else if (flag == "--hitch") {
    conditions.hitches.push_back(parseHitch(flag, arguments));
  } else if (flag == "--work-clock") {
    conditions.workClock = parseWorkClock(flag, arguments);
  } else if (flag == "--max-stretch") {
    conditions.maxStretch = arguments.number(flag, 0.0, 1.0);
  } else if (flag == "--max-compression") {
    conditions.maxCompression = arguments.number(flag, 0.0, 0.99);
  } else if (flag == "--res") {
    options.resolution = arguments.wholeNumber(flag, 3, 256);
  } else if (flag == "--frames") {
    options.frames = arguments.wholeNumber(flag, 1, 9999);  // frame_NNNN.obj
  } else if (flag == "--fps") {
    options.framesPerSecond = arguments.number(flag, 1.0, 10000.0);
  } else if (flag == "--integrator") {
    const std::string name = arguments.value(flag);
    if (!cloth::parseIntegratorKind(name, options.cloth.integrator)) {
      arguments.fail("--integrator expects implicit or explicit, got '" + name + "'");
    }
  } else if (flag == "--bend-model") {
    const std::string name = arguments.value(flag);
    if (name == "angle") {
      options.cloth.material.bendModel = cloth::BendModel::Angle;
    } else if (name == "quadratic") {
      options.cloth.material.bendModel = cloth::BendModel::Quadratic;
    } else {
      arguments.fail("--bend-model expects angle or quadratic, got '" + name + "'");
    }
  } else if (flag == "--stiffness-scale") {
    options.stiffnessScale = arguments.number(flag, 1e-6, 1e9);
  } else if (flag == "--tolerance") {
    options.cloth.solver.tolerance = arguments.number(flag, 1e-14, 1.0);
  } else if (flag == "--preconditioner") {
    const std::string name = arguments.value(flag);
    if (name == "multigrid") {
      options.cloth.solver.preconditioner = cloth::Preconditioner::Multigrid;
    } else if (name == "block-jacobi") {
      options.cloth.solver.preconditioner = cloth::Preconditioner::BlockJacobi;
    } else {
      arguments.fail("--preconditioner expects block-jacobi or multigrid, got '" + name + "'");
    }
  } else if (flag == "--stopping") {
    const std::string name = arguments.value(flag);
    if (name == "error") {
      options.cloth.solver.stoppingRule = cloth::StoppingRule::EnergyError;
    } else if (name == "residual") {
      options.cloth.solver.stoppingRule = cloth::StoppingRule::Residual;
    } else {
      arguments.fail("--stopping expects residual or error, got '" + name + "'");
    }
  } else if (flag == "--paper-solver") {
    // Preconditioner, stopping rule and tolerance; warm start and the iteration guard stay.
    const cloth::PcgSettings paper = cloth::PcgSettings::paper();
    options.cloth.solver.preconditioner = paper.preconditioner;
    options.cloth.solver.stoppingRule = paper.stoppingRule;
    options.cloth.solver.tolerance = paper.tolerance;
  } else if (flag == "--threads") {
    options.cloth.threads = arguments.wholeNumber(flag, 0, 256);
    conditions.threads = options.cloth.threads;
  } else if (flag == "--warm-start") {
    options.cloth.solver.warmStart = true;
  } else if (flag == "--max-iterations") {
    options.cloth.solver.maxIterations = arguments.wholeNumber(flag, 1, 1000000);
  } else if (flag == "--max-halvings") {
    options.cloth.stepper.maxHalvings = arguments.wholeNumber(flag, 0, 40);
  } else if (flag == "--fixed-steps") {
    options.cloth.stepper.adaptive = false;
  } else if (flag == "--self-contact") {
    const std::string value = arguments.value(flag);
    if (value != "on" && value != "off") {
      arguments.fail("--self-contact expects on or off, got '" + value + "'");
    }
    options.selfContact = value == "on" ? 1 : 0;
  } else if (flag == "--thickness") {
    options.cloth.contact.thickness = arguments.number(flag, 1e-5, 0.1);
  } else if (flag == "--friction") {
    options.friction = arguments.number(flag, 0.0, 10.0);
  } else if (flag == "--slope") {
    options.slopeDegrees = arguments.number(flag, 0.0, 89.0);
  } else if (flag == "--rod-radius") {
    options.rodRadius = arguments.number(flag, 1e-4, 0.2);
  } else if (flag == "--ball") {
    options.ball = true;
  } else if (flag == "--box-mass") {
    options.boxMass = arguments.number(flag, 1e-3, 1e4);
  } else if (flag == "--bar-speed") {
    options.barSpeed = arguments.number(flag, 0.01, 100.0);
  } else if (flag == "--bar-spin") {
    options.barSpin = arguments.number(flag, -1000.0, 1000.0);
  } else if (flag == "--uncoupled") {
    options.coupled = false;
  } else if (flag == "--stretch-limit") {
    options.cloth.stepper.stretchChangeLimit = arguments.number(flag, 1e-6, 10.0);
  } else {
    return false;
  }
  // The flags that reach a scene file's cloths; every other one shapes built-in scenes only (a
  // scene file decides it for itself), so a flag added above is refused for files until it is
  // made to reach them and named here.
  static const char* const reachFiles[] = {
      "--budget", "--hitch", "--work-clock", "--max-stretch", "--max-compression",
      "--frames", "--fps",   "--threads"};
  if (std::find(std::begin(reachFiles), std::end(reachFiles), flag) == std::end(reachFiles))
    conditions.builtInOnly.push_back(flag);
  return true;
}

}  // namespace largesteps::tools
