#include "largesteps/cloth/integrator.h"

#include "largesteps/cloth/implicit_euler.h"
#include "largesteps/cloth/symplectic_euler.h"

namespace largesteps::cloth {

std::unique_ptr<Integrator> makeIntegrator(IntegratorKind kind, const ClothAsset& asset) {
  switch (kind) {
    case IntegratorKind::SymplecticEuler:
      return std::make_unique<SymplecticEuler>(asset);
    case IntegratorKind::ImplicitEuler:
      break;
  }
  return std::make_unique<ImplicitEuler>(asset);
}

bool parseIntegratorKind(const std::string& name, IntegratorKind& kind) {
  if (name == "implicit") {
    kind = IntegratorKind::ImplicitEuler;
    return true;
  }
  if (name == "explicit") {
    kind = IntegratorKind::SymplecticEuler;
    return true;
  }
  return false;
}

}  // namespace largesteps::cloth
