// A user's program: loads the installed model and checks one forward-map value.
#include <baleka/base/conventions.hpp>
#include <baleka/control/kinematics.hpp>
#include <baleka/sim/plant.hpp>
#include <cmath>
#include <cstdio>

int main(int argc, char** argv) {
  baleka::PlantParams p;
  if (argc > 1) p.model_path = argv[1];
  baleka::Plant plant(p);
  const auto fk = baleka::forward({}, {baleka::kPi, baleka::kPi});
  std::printf("mass %.4f kg, straight-leg r %.4f m\n", plant.total_mass_kg(), fk.value.r);
  return std::fabs(fk.value.r - 0.45) < 1e-9 && std::fabs(plant.total_mass_kg() - 2.2) < 0.01 ? 0
                                                                                              : 1;
}
