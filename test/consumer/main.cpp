// Links armscye::controllers from an install prefix and runs one arm-model call.
#include <cstdio>

#include "controllers/arm_model.hpp"

int main() {
  armscye::ArmPosture p;
  p.p_e = {0.25, 0.0, 0.0};
  p.p_h = {0.25, 0.26, 0.0};
  const double psi = armscye::elbowAngle(p);
  std::printf("armscye consumer: elbow angle %.1f deg\n", psi * 180.0 / 3.14159265358979);
  return psi > 1.5 && psi < 1.65 ? 0 : 1;
}
