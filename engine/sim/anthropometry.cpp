#include "engine/sim/anthropometry.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armscye {
namespace {

void requirePositive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("ArmBodyConfig: ") + field +
                                " must be positive and finite, got " + std::to_string(value));
  }
}

void requireNonNegative(double value, const char* field) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string("ArmBodyConfig: ") + field +
                                " must be non-negative and finite, got " + std::to_string(value));
  }
}

}  // namespace

// de Leva (1996) Table 4, endpoints SJC-EJC (upper arm), EJC-WJC (forearm), WJC-MET3 (hand).
DeLevaSegment deLevaUpperArm(Sex sex) {
  return sex == Sex::male ? DeLevaSegment{0.0271, 0.5772, 0.285, 0.269, 0.158}
                          : DeLevaSegment{0.0255, 0.5754, 0.278, 0.260, 0.148};
}

DeLevaSegment deLevaForearm(Sex sex) {
  return sex == Sex::male ? DeLevaSegment{0.0162, 0.4574, 0.276, 0.265, 0.121}
                          : DeLevaSegment{0.0138, 0.4559, 0.261, 0.257, 0.094};
}

DeLevaSegment deLevaHand(Sex sex) {
  return sex == Sex::male ? DeLevaSegment{0.0061, 0.7900, 0.628, 0.513, 0.401}
                          : DeLevaSegment{0.0056, 0.7474, 0.531, 0.454, 0.335};
}

ArmBodyConfig armPreset(ArmPreset preset) {
  ArmBodyConfig c;
  switch (preset) {
    case ArmPreset::mannequin:
      c.l_upper = 0.253;
      c.l_fore = 0.264;
      break;
    case ArmPreset::human1:
      c.l_upper = 0.296;
      c.l_fore = 0.305;
      break;
    case ArmPreset::human2:
      c.l_upper = 0.263;
      c.l_fore = 0.275;
      break;
  }
  return c;
}

ArmPreset armPresetFromName(std::string_view name) {
  if (name == "mannequin")
    return ArmPreset::mannequin;
  if (name == "human1")
    return ArmPreset::human1;
  if (name == "human2")
    return ArmPreset::human2;
  throw std::invalid_argument("unknown arm preset '" + std::string(name) +
                              "' (expected mannequin, human1 or human2)");
}

SegmentInertial segmentInertial(const DeLevaSegment& row, double body_mass, double length) {
  SegmentInertial s;
  s.mass = row.mass_fraction * body_mass;
  s.length = length;
  s.com = Eigen::Vector3d(row.com_fraction * length, 0.0, 0.0);
  // principal axes = segment axes: x longitudinal, y sagittal, z transverse
  const auto I = [&](double r) { return s.mass * (r * length) * (r * length); };
  s.I_com =
      Eigen::Vector3d(I(row.r_longitudinal), I(row.r_sagittal), I(row.r_transverse)).asDiagonal();
  return s;
}

ArmBody computeArmBody(const ArmBodyConfig& c) {
  requirePositive(c.l_upper, "l_upper");
  requirePositive(c.l_fore, "l_fore");
  requirePositive(c.l_hand, "l_hand");
  requirePositive(c.body_mass, "body_mass");
  requirePositive(c.radii.upper_arm, "radii.upper_arm");
  requirePositive(c.radii.forearm, "radii.forearm");
  requirePositive(c.radii.shoulder, "radii.shoulder");
  requirePositive(c.radii.elbow, "radii.elbow");
  requirePositive(c.radii.hand, "radii.hand");
  requireNonNegative(c.radii.hand_offset, "radii.hand_offset");
  ArmBody b;
  b.upper_arm = segmentInertial(deLevaUpperArm(c.sex), c.body_mass, c.l_upper);
  b.forearm = segmentInertial(deLevaForearm(c.sex), c.body_mass, c.l_fore);
  b.hand = segmentInertial(deLevaHand(c.sex), c.body_mass, c.l_hand);
  b.radii = c.radii;
  return b;
}

double armMass(const ArmBody& b) {
  return b.upper_arm.mass + b.forearm.mass + b.hand.mass;
}

}  // namespace armscye
