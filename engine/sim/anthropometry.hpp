// Anthropometry of the simulated human arm: segment lengths (Table III of the paper, or any
// lengths a scenario gives), segment masses, centres of mass and inertias from de Leva (1996),
// "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters", J. Biomech. 29(9),
// and the collision radii of the capsule arm.
//
// Segment frame: origin at the proximal joint (shoulder for the upper arm, elbow for the
// forearm, wrist for the hand), x along the segment towards the distal end; y and z are the
// two transverse axes (y takes de Leva's sagittal, z the transverse radius of gyration).
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "controllers/arm_model.hpp"

namespace armscye {

enum class Sex { male, female };

/// The arms of Table III.
enum class ArmPreset { mannequin, human1, human2 };

/// Everything needed to build the arm's bodies; a plain struct, defaults = the mannequin.
struct ArmBodyConfig {
  double l_upper = 0.253;   ///< shoulder-elbow [m] (mannequin, Table III)
  double l_fore = 0.264;    ///< elbow-hand (grasp point) [m] (mannequin, Table III)
  double l_hand = 0.0862;   ///< wrist-3rd metacarpale, sets the hand COM [m] (de Leva male)
  double body_mass = 75.0;  ///< whole-body mass the de Leva fractions apply to [kg]
  Sex sex = Sex::male;
  ArmRadii radii;
};

/// Mass properties of one rigid segment in its segment frame.
struct SegmentInertial {
  double mass = 0.0;                              ///< [kg]
  double length = 0.0;                            ///< proximal-distal joint distance [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< COM, segment frame [m]
  Eigen::Matrix3d I_com =
      Eigen::Matrix3d::Zero();  ///< inertia about the COM, segment axes [kg m^2]
};

/// The three bodies of the arm plus its collision radii.
struct ArmBody {
  SegmentInertial upper_arm;
  SegmentInertial forearm;
  SegmentInertial hand;  ///< rigid with the forearm (no wrist joint in the 4-DOF model)
  ArmRadii radii;
};

/// de Leva (1996) table row for one segment: fractions of body mass and of segment length.
struct DeLevaSegment {
  double mass_fraction;   ///< of body mass
  double com_fraction;    ///< COM distance from the proximal joint / segment length
  double r_sagittal;      ///< radius of gyration about the sagittal axis / length
  double r_transverse;    ///< about the transverse axis / length
  double r_longitudinal;  ///< about the long axis / length
};

DeLevaSegment deLevaUpperArm(Sex sex);
DeLevaSegment deLevaForearm(Sex sex);
DeLevaSegment deLevaHand(Sex sex);

/// Table III arm lengths with the default mass and radii.
ArmBodyConfig armPreset(ArmPreset preset);
/// Parses "mannequin", "human1", "human2"; throws std::invalid_argument naming the bad value.
ArmPreset armPresetFromName(std::string_view name);

/// Rigid-body properties of one segment of `length` with a de Leva row and body mass.
SegmentInertial segmentInertial(const DeLevaSegment& row, double body_mass, double length);

/// Builds the three bodies. Throws std::invalid_argument on a non-positive or non-finite
/// length, mass or radius, naming the field.
ArmBody computeArmBody(const ArmBodyConfig& config);

/// Total arm mass [kg].
double armMass(const ArmBody& body);

}  // namespace armscye
