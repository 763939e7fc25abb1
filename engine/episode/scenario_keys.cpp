#include "engine/episode/scenario_keys.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/cartesian_impedance.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/io/yaml_reader.hpp"
#include "engine/sim/anthropometry.hpp"
#include "engine/sim/cloth_world.hpp"
#include "engine/sim/dressing_scene.hpp"
#include "engine/sim/garment_frame.hpp"
#include "engine/sim/garment_material.hpp"
#include "engine/sim/garment_mesh.hpp"
#include "engine/sim/human_arm.hpp"

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// --- What a key description is made of.

/// A number's accepted range, in the file's unit (degrees for an angle).
struct Range {
  double lo = -HUGE_VAL;
  double hi = HUGE_VAL;
};

/// One value of a choice: its name in the file and what it sets.
template <class T>
struct Option {
  std::string name;
  T value;
};
template <class T>
using Options = std::vector<Option<T>>;

/// What each entry of a list must be: above `lo` (`open`) or at least `lo`; else `error`.
struct Elements {
  double lo = 0.0;
  bool open = false;
  const char* error = "";
};

/// A section that is there only sometimes (policy.knots): inactive, it may be given but holds no
/// keys; active and `required`, its absence is an error with that text.
struct SectionUse {
  bool active = true;
  const char* required = nullptr;
};

// Names parsed by the type's own parser, or values named by its own printer: a choice's
// spelling stays where the type is defined.
template <class T, class Parse>
Options<T> parsedOptions(Parse parse, std::initializer_list<const char*> names) {
  Options<T> out;
  for (const char* n : names)
    out.push_back({n, T(parse(n))});
  return out;
}
template <class T, class Name>
Options<T> namedOptions(Name name, std::initializer_list<T> values) {
  Options<T> out;
  for (const T& v : values)
    out.push_back({name(v), v});
  return out;
}
Options<std::string> sameNames(std::initializer_list<const char*> names) {
  Options<std::string> out;
  for (const char* n : names)
    out.push_back({n, n});
  return out;
}

// The Table III arms as whole bodies: a preset replaces every part of the arm.
Options<ArmBodyConfig> armPresets() {
  Options<ArmBodyConfig> out;
  for (const char* n : {"mannequin", "human1", "human2"})
    out.push_back({n, armPreset(armPresetFromName(n))});
  return out;
}

// --- The keys. Each visit function describes one section to a visitor V; the reader and the
// lister below are the two visitors (the methods they share are listed above KeyReader). The
// code between the keys runs for both: it derives fields from keys (the robot bases, the
// dressing impedance). onRead steps run only while reading: rules across keys and their errors.

template <class V>
void visitArm(V& v, DressingSceneConfig& c) {
  v.choice("preset", c.arm_body, armPresets(),
           "the Table III arm; given, it resets every key below (lengths, mass, girth)");
  ArmBodyConfig& b = c.arm_body;
  v.number("upper_arm_m", b.l_upper, {0.1, 0.6}, "m", "shoulder-elbow length (Table III)");
  v.number("forearm_m", b.l_fore, {0.1, 0.6}, "m", "elbow-hand (grasp point) length (Table III)");
  v.number("body_mass_kg", b.body_mass, {20.0, 250.0}, "kg",
           "whole-body mass the de Leva segment fractions apply to");
  // The girth: 1-15 cm covers every adult arm (ANSUR II's wrists to its largest arms) with room.
  ArmRadii& r = b.radii;
  v.number("shoulder_radius_m", r.shoulder, {0.01, 0.15}, "m",
           "sphere at the shoulder: the girth at the armpit (deltoid cap)");
  v.number("upper_arm_radius_m", r.upper_arm, {0.01, 0.15}, "m",
           "upper-arm capsule: a slim adult's mid-upper arm (31.4 cm around)");
  v.number("elbow_radius_m", r.elbow, {0.01, 0.15}, "m",
           "sphere at the elbow: the girth across the elbow");
  v.number("forearm_radius_m", r.forearm, {0.01, 0.15}, "m",
           "forearm capsule, between the forearm's largest girth and the wrist's");
  v.number("hand_radius_m", r.hand, {0.01, 0.15}, "m",
           "sphere of the hand: the hand's circumference round the knuckles");
  v.number("hand_offset_m", r.hand_offset, {0.0, 0.15}, "m",
           "the hand sphere's centre beyond the wrist point along the forearm: the palm");
}

template <class V>
void visitPosture(V& v, DressingSceneConfig& c) {
  v.angle("elbow_angle_deg", c.elbow_angle, {30.0, 179.0},
          "psi_0, the elbow's angle between upper arm and forearm (180: straight)");
  v.angle("upper_arm_yaw_deg", c.upper_arm_yaw, {-180.0, 180.0},
          "the upper arm's heading about world z");
  v.angle("upper_arm_pitch_deg", c.upper_arm_pitch, {-80.0, 80.0}, "the upper arm's elevation");
  v.vec3("shoulder_m", c.W_p_shoulder, "m", "the shoulder joint, world frame");
}

// A person who moves (beyond the paper; engine/sim/human_motion.hpp). The defaults: no motion.
// Vectors as one key per world axis (x forward from the person, y to the left, z up), so that a
// sweep, whose values are scalars, can set them.
template <class V>
void visitShoulderMotion(V& v, ShoulderMotionConfig& m) {
  const Range d{-0.3, 0.3};
  v.number("ramp_x_m", m.W_ramp.x(), d, "m",
           "the shoulder's displacement at the ramp's end, world x: a person who leans "
           "(minimum-jerk ramp); the trunk moves with it");
  v.number("ramp_y_m", m.W_ramp.y(), d, "m", "the same, world y");
  v.number("ramp_z_m", m.W_ramp.z(), d, "m", "the same, world z");
  v.number("ramp_start_s", m.ramp_start_s, {0.0, 600.0}, "s", "when the ramp starts");
  v.number("ramp_duration_s", m.ramp_duration_s, {0.01, 600.0}, "s", "how long the ramp takes");
  v.number("sway_x_m", m.W_sway_amplitude.x(), d, "m",
           "amplitude of a sinusoidal sway of the shoulder (added to the ramp), world x");
  v.number("sway_y_m", m.W_sway_amplitude.y(), d, "m", "the same, world y");
  v.number("sway_z_m", m.W_sway_amplitude.z(), d, "m", "the same, world z");
  v.number("sway_period_s", m.sway_period_s, {0.1, 600.0}, "s", "the sway's period");
  v.number("sway_start_s", m.sway_start_s, {0.0, 600.0}, "s",
           "when the sway starts (at its peak speed)");
}

template <class V>
void visitElbowTorque(V& v, ElbowTorqueConfig& e) {
  v.number("torque_Nm", e.torque_Nm, {-50.0, 50.0}, "N m",
           "the person's own torque about the elbow's flexion joint: + flexes (resists robot I's "
           "stretch), - extends (not in the static mode)");
  v.number("start_s", e.start_s, {0.0, 600.0}, "s", "when it starts to rise");
  v.number("ramp_s", e.ramp_s, {0.01, 60.0}, "s", "rise time from 0 (and fall time back to 0)");
  std::optional<double> hold;
  if (std::isfinite(e.hold_s))
    hold = e.hold_s;
  v.number("hold_s", hold, {0.0, 600.0}, "s", "how long it is held; none: to the end");
  e.hold_s = hold.value_or(std::numeric_limits<double>::infinity());
}

template <class V>
void visitHuman(V& v, HumanBehaviourConfig& h) {
  v.choice("mode", h.mode,
           parsedOptions<HumanMode>(humanModeFromName, {"compliant", "non_compliant", "static"}),
           "`compliant` follows a pull, `non_compliant` also pushes the hand (below), `static` "
           "holds the arm still (the ablation)");
  v.number("support_fraction", h.support_fraction, {0.0, 1.0}, "",
           "share of the arm's gravity torque the person carries");
  v.list("stiffness_Nm_per_rad", h.stiffness, {0.0, false, "expected non-negative stiffnesses"},
         "N m/rad", "passive joint stiffness towards the rest posture, one per joint");
  v.vec3("push_force_N", h.W_push_force, "N",
         "constant push at the hand, world frame (non_compliant only)");
  v.vec3("push_target_m", h.W_target_p_h, h.push_to_target, "m",
         "the hand pushes towards this world point instead (non_compliant only)");
  v.number("max_push_force_N", h.max_push_force, {0.0, 100.0}, "N",
           "the person's push is clipped to this norm");
  v.onRead([&](YamlSection& s) {
    if (h.mode != HumanMode::non_compliant &&
        (h.push_to_target || h.W_push_force.squaredNorm() > 0.0))
      s.fail("mode", "push_force_N / push_target_m need mode: non_compliant");
  });
  v.section("shoulder_motion",
            "A shoulder that drifts or sways (beyond the paper): prescribed, the arm's joints "
            "keep their angles relative to it and feel its acceleration.",
            [&](auto& s) { visitShoulderMotion(s, h.shoulder_motion); });
  v.section("elbow_torque",
            "A person who flexes or resists at the elbow (beyond the paper): a torque profile "
            "added to the arm's muscle torque.",
            [&](auto& s) { visitElbowTorque(s, h.elbow_torque); });
}

// A robot base: position and yaw about world z (its default: the base's current placement).
template <class V>
void visitBase(V& v, Eigen::Isometry3d& base, const char* position_doc, const char* yaw_doc) {
  Eigen::Vector3d p = base.translation();
  const Eigen::Vector3d x = base.linear().col(0);
  double yaw = std::atan2(x.y(), x.x());
  v.vec3("base_m", p, "m", position_doc);
  v.angle("base_yaw_deg", yaw, {-360.0, 360.0}, yaw_doc);
  base = basePlacement(p, yaw);
}

template <class V>
void visitInteractive(V& v, Scenario& sc) {
  BimanualConfig& b = sc.controller;
  v.flag("stretch", b.stretch_enabled, "false: robot I only holds its pose (the ablation)");
  v.number("k_x", b.stretch.k_x, {0.0, 5000.0}, "N/m", "stiffness along the stretch direction");
  v.number("stretch_distance_m", b.stretch.stretch_distance, {0.0, 0.5}, "m",
           "stretch target beyond the hand");
  visitBase(v, sc.scene.W_T_B_I, "robot I's base, world frame", "robot I's base yaw about world z");
}

template <class V>
void visitDressing(V& v, Scenario& sc) {
  visitBase(v, sc.scene.W_T_B_D,
            "robot D's base, world frame: the shoulder must lie within a Panda's reach (0.855 m "
            "from its shoulder joint)",
            "robot D's base yaw about world z");
  // A diagonal stiffness, critically damped; its defaults are the configured diagonal's.
  CartesianImpedanceConfig& d = sc.controller.dressing;
  double k_trans = d.stiffness(0, 0);
  double k_rot = d.stiffness(3, 3);
  v.number("translational_stiffness", k_trans, {1.0, 3000.0}, "N/m",
           "D's Cartesian impedance, each axis");
  v.number("rotational_stiffness", k_rot, {0.1, 300.0}, "N m/rad",
           "D's Cartesian impedance, each axis");
  d.stiffness = diagonalStiffness(k_trans, k_rot);
  d.damping = criticalDamping(d.stiffness);
  v.number("force_limit_N", sc.force_limit_N, {0.0, 200.0}, "N",
           "D stops advancing (and gives way along the pull) while its external-force estimate "
           "is above this; 0: no limit");
}

template <class V>
void visitGarment(V& v, DressingSceneConfig& c) {
  if (v.choice("preset", c.garment,
               parsedOptions<GarmentPreset>(
                   garmentPresetFromName,
                   {"short_rigid_sleeve", "long_rigid_sleeve", "long_soft_sleeve"}),
               "the shirt of the paper's study; given, it resets `material` to its fabric"))
    c.material = materialPreset(c.garment);
  v.path("file", c.garment_file,
         "a mesh instead of the preset's generated shirt, in the garment frame (tube along +x, "
         "armscye ring at x = 0)");
  // How the file is written: checked before its keys are read.
  v.onRead([&](YamlSection& s) {
    if (s.has("unit") && s.has("scale"))
      s.fail("scale", "give garment.unit or garment.scale, not both");
    for (const char* k : {"unit", "scale", "axis"}) {
      if (s.has(k) && c.garment_file.empty())
        s.fail(k, "only for a garment.file (the presets are in metres along +x)");
    }
  });
  // `unit` is another way to write `scale`: the tree gives the scale, and only with a file.
  const bool file = !c.garment_file.empty();
  v.onlyIf(false, [&](auto& u) {
    u.choice("unit", c.garment_frame.scale,
             parsedOptions<double>(garmentUnitScale, {"m", "cm", "mm"}),
             "the file's length unit (`file` only; not with `scale`)");
  });
  v.onlyIf(file, [&](auto& f) {
    f.number("scale", c.garment_frame.scale, {1e-6, 1e3}, "m per file unit",
             "the file's unit in metres (`file` only; not with `unit`)");
    f.choice("axis", c.garment_frame.axis, sameNames({"x", "y", "z", "-x", "-y", "-z"}),
             "the sleeve's direction in the file, armscye to cuff, turned to +x (`file` only)");
  });
  v.integer("nodes", c.target_nodes, 100, 20000,
            "node count of a generated garment (sleeve and shirt body)");
  v.number("ring_offset_m", c.ring_offset, {-0.2, 0.2}, "m",
           "the armscye ring's centre beyond the hand along the forearm");
  v.vec3("armscye_point_m", c.armscye_point, "m",
         "garment frame: for a mesh without an `armscye` tag (such as STL) the boundary loop "
         "nearest this point is the held edge and the seam");
}

template <class V>
void visitMaterial(V& v, GarmentMaterial& m) {
  v.number("stretch", m.stretch, {1e-3, 1.0}, "", "kLST of the mesh edges");
  v.number("bend", m.bend, {0.0, 1.0}, "", "kLST of the bending links; 0 = none");
  v.number("bending_rigidity_Nm", m.bending_rigidity, {0.0, 0.01}, "N m",
           "plate bending per unit width ([Plate bending](twin.md#plate-bending)); 0 = none");
  v.number("tether_strain", m.tether_strain, {0.0, 1.0}, "",
           "long-range attachments' strain cap ([Tethers](twin.md#tethers)); 0 = none");
  v.number("damping", m.damping, {0.0, 0.99}, "",
           "share of each node's velocity removed per 1/400 s");
  // Read by the material files' reader, which also rejects the retired `friction` and a kinetic
  // coefficient above the static one.
  v.readBy([&](YamlSection& s) { readCoulombFriction(s, m); },
           [&](auto& d) {
             d.number("mu_static", m.mu_static, {0.0, kCoulombMuMax}, "",
                      "Coulomb friction of the cloth on skin, static");
             d.number("mu_kinetic", m.mu_kinetic, {0.0, kCoulombMuMax}, "",
                      "Coulomb friction of the cloth on skin, kinetic: at most `mu_static`");
             d.retired("friction",
                       "Bullet's per-step factor kDF: an error naming mu_static and mu_kinetic");
           });
  v.number("mass_kg", m.mass, {1e-3, 5.0}, "kg", "total garment mass, spread by triangle area");
  v.number("margin_m", m.margin, {1e-4, 0.05}, "m", "collision margin, half the thickness");
}

template <class V>
void visitTorso(V& v, TorsoConfig& t) {
  v.flag("enabled", t.enabled, "the trunk box and shoulder girdle in the cloth world");
  v.number("stature_m", t.stature_m, {0.0, 2.5}, "m",
           "stature the proxies are sized from; 0 = upper arm / 0.186 (Drillis & Contini)");
}

template <class V>
void visitGrasp(V& v, DressingSceneConfig& c) {
  v.number("mu", c.grasp.mu, {0.0, 5.0}, "", "friction of the fabric on a hard fingertip");
  v.number("grip_force_N", c.grasp.grip_force, {0.0, 500.0}, "N",
           "normal force of each finger (the Franka Hand's continuous force)");
  v.number("radius_m", c.grasp_radius, {1e-3, 0.3}, "m",
           "held-edge nodes this close to D's fingers are grasped (the top of the held edge)");
  v.choice("site", c.grasp_site,
           Options<GraspSite>{{"body_edge", GraspSite::body_edge}, {"seam", GraspSite::seam}},
           "`body_edge`: the top of the shirt body's edge; `seam`: the top of the armscye seam");
}

template <class V>
void visitCloth(V& v, ClothWorldConfig& cl) {
  v.number("dt_s", cl.dt, {1e-4, 0.01}, "s", "the cloth step (the robots run at 1 kHz)");
  v.integer("iterations", cl.piterations, 1, 100, "position iterations per step");
  v.choice(
      "arm_contact", cl.arm_contact,
      Options<ArmContact>{{"exact", ArmContact::exact}, {"sparse_sdf", ArmContact::sparse_sdf}},
      "`exact`: closed-form distance to the body's capsules, spheres and boxes; "
      "`sparse_sdf`: Bullet's voxel SDF; the same friction solve");
  v.number("sdf_voxel_m", cl.sdf_voxel, {1e-3, 0.05}, "m", "the SDF's voxel (sparse_sdf only)");
}

template <class V>
void visitEstimator(V& v, Scenario& sc) {
  v.choice("source", sc.posture_source,
           namedOptions(postureSourceName, {PostureSource::estimated, PostureSource::ground_truth}),
           "the posture the policy sees: estimated from robot I's measurements, or the true one");
  v.choiceOrList("q_weights", sc.q_weights,
                 Options<QWeights>{{"paper", QWeights::paper},
                                   {"identity", QWeights::identity},
                                   {"fitted", QWeights::fitted}},
                 QWeights::given, sc.controller.estimator.Q_diag,
                 {0.0, true, "expected 4 positive weights"},
                 "the diagonal of Q (larger: that joint moves less): the paper's fit (19), "
                 "identity, fitted, or 4 numbers");
  v.flag("feedback", sc.controller.estimator.feedback,
         "the estimate's hand stays on the measured hand; false: the paper's recursion (10)");
  EstimatorConfig& e = sc.controller.estimator;
  v.flag("free_shoulder", sc.free_shoulder,
         "the shoulder's displacement as 3 more unknowns of the estimate, tied to its start by a "
         "prior (beyond the paper, posture_estimator.hpp); false: the paper's fixed shoulder");
  v.number("shoulder_weight_per_m2", sc.shoulder_weight_per_m2, {1.0, 1e9}, "1/m^2",
           "the free shoulder's step weight, the same on each axis (larger: it moves less)");
  v.number("shoulder_return_s", e.shoulder_return_s, {0.01, 1e4}, "s",
           "the free shoulder's prior: an offset the joints can explain returns over this time");
}

template <class V>
void visitKnots(V& v, KnotPath& k) {
  v.series("s", k.s, nullptr, 1.0, "", "knot progress values, strictly increasing");
  v.series("delta_l_m", k.delta_l, &k.s, 1.0, "m", "offset of l from its start, one per knot");
  v.series("delta_theta_deg", k.delta_theta, &k.s, kDeg, "deg",
           "offset of theta from its start, one per knot");
  v.onRead([&](YamlSection& s) {
    try {
      validateKnotPath(k);
    } catch (const std::invalid_argument& e) {
      s.fail("s", e.what());
    }
  });
}

template <class V>
void visitPolicy(V& v, PolicySpec& p) {
  v.choice("type", p.type,
           namedOptions(policyTypeName, {PolicyType::dressing_coordinate, PolicyType::tpgmm,
                                         PolicyType::knot_path}),
           "the dressing robot's policy: learned (dressing-coordinate, tpgmm) or a knot path");
  v.path("file", p.file,
         "policy JSON; none: the shipped `assets/policies/` policy of the type (not knot-path)");
  v.number("progress_rate", p.progress_rate, {1e-3, 10.0}, "1/s",
           "override of the progress rate; none: the policy file's");
  v.number("s_target", p.s_target, {0.0, 1.5}, "",
           "override of the progress goal (1: the shoulder); none: the policy file's");
  v.number("l_max_m", p.knot_params.l_max, {0.0, 1.0}, "m",
           "knot-path: upper bound on l, keeps the gripper near the arm");
  v.onRead([&](YamlSection&) {
    // The overrides drive a knot path too; a learned policy without a file is the shipped one.
    p.knot_params.progress_rate = p.progress_rate.value_or(p.knot_params.progress_rate);
    p.knot_params.s_target = p.s_target.value_or(p.knot_params.s_target);
    if (p.type != PolicyType::knot_path && p.file.empty())
      p.file = defaultPolicyFile(p.type);
  });
  v.section("knots",
            "The knot path (knot-path only, and required there): knots in progress s, the lists of "
            "one length.",
            [&](auto& k) { visitKnots(k, p.knots); },
            {p.type == PolicyType::knot_path,
             "knot-path needs knots: {s: [...], delta_l_m: [...], delta_theta_deg: [...]}"});
}

template <class V>
void visitNoise(V& v, Scenario& sc) {
  DressingSceneConfig& c = sc.scene;
  v.number("calibration_translation_m", c.calibration_noise_translation, {0.0, 0.2}, "m",
           "std dev per axis of the calibration D_T_I handed to the estimator (drawn from seed)");
  v.angle("calibration_rotation_deg", c.calibration_noise_rotation, {0.0, 20.0},
          "std dev per axis of the calibration's rotation");
  v.number("hand_position_m", sc.hand_position_noise, {0.0, 0.05}, "m",
           "std dev added to robot I's measured TCP position");
}

template <class V>
void visitLimits(V& v, EpisodeLimits& l) {
  v.number("duration_s", l.duration_s, {0.01, 600.0}, "s", "simulated time limit");
  v.number("start_delay_s", l.start_delay_s, {0.0, 60.0}, "s",
           "the robots settle (and I stretches) before D moves");
  v.retired("settle_s",
            "replaced by settle_max_s: the episode now waits for the cloth to rest (outcome: "
            "rest_speed_mps, rest_hold_s) at most settle_max_s after the policy converged");
  v.number("settle_max_s", l.settle_max_s, {0.0, 600.0}, "s",
           "the longest wait for the cloth to rest after the policy converged; a label read at "
           "the cap is flagged not_at_rest");
}

template <class V>
void visitOutcome(V& v, OutcomeConfig& o) {
  v.retired("success_progress",
            "replaced by success_seam_gap_m: success is read from the opening's place on the "
            "arm at rest");
  v.number("success_seam_gap_m", o.success_seam_gap_m, {0.0, 0.6}, "m",
           "success: the opening crosses the upper arm at most this far below the shoulder");
  v.number("elbow_region_m", o.elbow_region_m, {0.0, 0.3}, "m",
           "stuck_at_elbow: the opening rests at most this far from the elbow");
  v.number("rest_speed_mps", o.rest_speed_mps, {1e-5, 1.0}, "m/s",
           "the cloth is at rest when the ring centroid moves slower than this ...");
  v.number("rest_hold_s", o.rest_hold_s, {0.0, 60.0}, "s", "... continuously for this long");
  v.number("ring_speed_window_s", o.ring_speed_window_s, {0.0, 10.0}, "s",
           "the ring's speed is its centroid's displacement over this window");
  v.number("stall_time_s", o.stall_time_s, {0.1, 60.0}, "s",
           "no ring progress this long while pulling: an elbow_stall event");
  v.number("stall_progress", o.stall_progress, {0.0, 0.5}, "",
           "ring progress below this gain counts as none");
  v.number("lookahead_s", o.lookahead_s, {0.0, 5.0}, "s", "FCL vets this much of the policy ahead");
  v.number("lookahead_margin_m", o.lookahead_margin_m, {0.0, 0.1}, "m",
           "clearance the planned path must keep");
  v.number("collision_depth_m", o.collision_depth_m, {0.0, 0.1}, "m",
           "executed gripper penetration that counts as a hit");
  v.number("slip_fraction", o.slip_fraction, {0.01, 1.0}, "",
           "the grasp counts as lost when this share of the held nodes has gone");
}

template <class V>
void visitCoordination(V& v, CoordinationGate& g) {
  v.number("psi_open_deg", g.psi_open_deg, {0.0, 180.0}, "deg",
           "D waits before the elbow until the estimated elbow angle reaches this (psi*); 0: no "
           "gate, the paper's implicit coordination");
  v.number("margin_m", g.margin_m, {0.0, 1.0}, "m",
           "the gate stands this far before the elbow arc, along the progress curve");
  v.number("settle_rate_deg_s", g.settle_rate_deg_s, {1e-3, 100.0}, "deg/s",
           "the stretch counts as settled while the estimated psi changes slower than this");
  v.number("settle_s", g.settle_s, {0.0, 60.0}, "s", "for this long (then D goes on)");
  v.number("timeout_s", g.timeout_s, {0.0, 60.0}, "s",
           "longest wait at the gate; then D goes on as without it");
}

template <class V>
void visitSafety(V& v, SafetyThresholds& t) {
  v.number("pull_N", t.pull_N, {0.01, 1000.0}, "N",
           "the pull on D's gripper: a dressing test rig's stop (Kapusta et al. 2016)");
  v.number("wrist_force_N", t.wrist_force_N, {0.01, 1000.0}, "N",
           "the soft hand's force on the hand: ISO/TS 15066 hands and fingers, quasi-static");
  v.number("shoulder_torque_Nm", t.shoulder_torque_Nm, {0.01, 500.0}, "N m",
           "the load's torque about the shoulder: 15 % of a small adult's flexion strength");
  v.number("elbow_torque_Nm", t.elbow_torque_Nm, {0.01, 500.0}, "N m",
           "the load's torque about the elbow: 15 % of a small adult's flexion strength");
}

template <class V>
void visitScenario(V& v, Scenario& sc) {
  DressingSceneConfig& c = sc.scene;
  v.version("format_version", kScenarioFormatVersion, "the file's format");
  v.number("seed", c.seed, {0.0, 9.007199254740992e15}, "",
           "calibration / proprioception noise and perturbations");
  v.section("arm",
            "The person's arm: the Table III preset, its lengths and mass, and its girth, one arm "
            "for the cloth, the judge and the collision check ([The arm's "
            "girth](twin.md#the-arms-girth)).",
            [&](auto& s) { visitArm(s, c); });
  v.section("posture", "The arm's starting posture.", [&](auto& s) { visitPosture(s, c); });
  v.section("human", "How the person behaves.", [&](auto& s) { visitHuman(s, c.behaviour); });
  v.section("interactive", "Robot I: it holds the person's hand and stretches the arm.",
            [&](auto& s) { visitInteractive(s, sc); });
  v.section("dressing", "Robot D: it holds the shirt and follows the policy.",
            [&](auto& s) { visitDressing(s, sc); });
  v.section("garment",
            "The shirt: a preset, or a mesh file any format assimp reads (relative paths are "
            "relative to the scenario file). A loaded sleeve longer than 2 m or shorter than 10 "
            "cm along its axis, with its armscye seam not facing +x, or with the seam more than "
            "5 cm from the origin is warned about (`warning: ...` on stderr, in `--check`'s "
            "output and the sweep's) with the key that fixes it (`engine/sim/garment_frame.hpp`).",
            [&](auto& s) { visitGarment(s, c); });
  v.section("material", "Overrides of the preset's fabric.",
            [&](auto& s) { visitMaterial(s, c.material); });
  v.section("torso",
            "The trunk and shoulder girdle that stop the shirt at the shoulder: proxies in the "
            "cloth world only.",
            [&](auto& s) { visitTorso(s, c.torso); });
  v.section("grasp",
            "Robot D's grip on the shirt: the slip limit is 2 × `mu` × `grip_force_N` (two finger "
            "faces).",
            [&](auto& s) { visitGrasp(s, c); });
  v.section("cloth", "The cloth solver.", [&](auto& s) { visitCloth(s, c.cloth); });
  v.section("estimator", "The arm-posture estimator.", [&](auto& s) { visitEstimator(s, sc); });
  v.section("policy", "The dressing robot's policy.", [&](auto& s) { visitPolicy(s, sc.policy); });
  v.section("noise", "Measurement noise; 0 = exact.", [&](auto& s) { visitNoise(s, sc); });
  v.section("limits", "When an episode ends.", [&](auto& s) { visitLimits(s, sc.limits); });
  v.section("outcome",
            "Thresholds of the [outcome labels](episodes.md#outcome-labels) (OutcomeConfig).",
            [&](auto& s) { visitOutcome(s, sc.outcome); });
  v.section("coordination",
            "D's explicit coordination with I at the elbow (beyond the paper: "
            "[Coordination](findings.md#coordination-at-the-elbow)).",
            [&](auto& s) { visitCoordination(s, sc.gate); });
  v.section("safety",
            "Thresholds of the [safety metrics](episodes.md#safety-metrics): each force and "
            "torque's time above its threshold is reported; they only observe.",
            [&](auto& s) { visitSafety(s, sc.safety); });
}

// --- The reader. Every visitor has these methods (the lister the same, with the same meaning):
//   number(key, double& | std::uint64_t& | std::optional<double>&, Range, unit, doc)
//   angle(key, double& radians, Range in degrees, doc)
//   integer(key, int&, lo, hi, doc)        version(key, int, doc)
//   flag(key, bool&, doc)                  path(key, std::string&, doc)
//   choice(key, T&, Options<T>, doc) -> true when the file gives the key
//   vec3(key, Vector3d& [, bool& given], unit, doc)
//   list(key, Vector4d&, Elements, unit, doc)
//   choiceOrList(key, T&, Options<T>, T listed, Vector4d&, Elements, doc)
//   series(key, std::vector<double>&, const std::vector<double>* same_length_as, scale, unit, doc)
//   retired(key, message)                  onRead(step(YamlSection&))
//   readBy(read(YamlSection&), describe(visitor&))
//   onlyIf(applies, visit(visitor&))      keys that mean something only with other settings:
//                                          read as always, left out of the key tree unless
//                                          `applies`
//   section(key, doc, visit(visitor&), SectionUse)

// An undefined node: what yaml-cpp hands out for a key a map lacks (a default Node is null).
YAML::Node absentNode() {
  YAML::Node map(YAML::NodeType::Map);
  return map["absent"];
}

// Reads a section's keys from YAML, errors as "file:line:column: key: what was expected".
class KeyReader {
 public:
  KeyReader(YamlSection& s, const std::string& base_dir) : s_(s), base_dir_(base_dir) {}

  void number(const char* key, double& field, Range r, const char*, const char*) {
    field = s_.number(key, field, r.lo, r.hi);
  }
  // A count such as the seed: read as a number and truncated, as it always was.
  void number(const char* key, std::uint64_t& field, Range r, const char*, const char*) {
    field = static_cast<std::uint64_t>(s_.number(key, static_cast<double>(field), r.lo, r.hi));
  }
  void number(const char* key, std::optional<double>& field, Range r, const char*, const char*) {
    if (s_.has(key))
      field = s_.number(key, 0.0, r.lo, r.hi);
  }
  // Degrees in the file, radians in the config (converted back and forth even when absent).
  void angle(const char* key, double& radians, Range degrees, const char*) {
    radians = s_.number(key, radians / kDeg, degrees.lo, degrees.hi) * kDeg;
  }
  void integer(const char* key, int& field, int lo, int hi, const char*) {
    field = s_.integer(key, field, lo, hi);
  }
  void version(const char* key, int version, const char*) {
    if (s_.integer(key, version, 1, 1000) != version)
      s_.fail(key, "this program reads format_version " + std::to_string(version));
  }
  void flag(const char* key, bool& field, const char*) { field = s_.boolean(key, field); }
  void path(const char* key, std::string& field, const char*) {
    if (s_.has(key))
      field = s_.path(key, base_dir_);
  }
  template <class T>
  bool choice(const char* key, T& field, const Options<T>& options, const char*) {
    if (!s_.has(key))
      return false;
    std::vector<std::string> names;
    for (const Option<T>& o : options)
      names.push_back(o.name);
    field = options[s_.choiceIndex(key, names)].value;
    return true;
  }
  void vec3(const char* key, Eigen::Vector3d& field, const char*, const char*) {
    field = s_.vec3(key, field);
  }
  // A point whose presence switches something on (the push target).
  void vec3(const char* key, Eigen::Vector3d& field, bool& given, const char*, const char*) {
    if (!s_.has(key))
      return;
    given = true;
    field = s_.vec3(key, field);
  }
  void list(const char* key, Eigen::Vector4d& field, Elements e, const char*, const char*) {
    if (!s_.has(key))
      return;
    const std::vector<double> values = s_.list(key, 4);
    for (int i = 0; i < 4; ++i) {
      const double x = values[static_cast<std::size_t>(i)];
      if (e.open ? !(x > e.lo) : x < e.lo)
        s_.fail(key, e.error);
      field[i] = x;
    }
  }
  template <class T>
  void choiceOrList(const char* key, T& field, const Options<T>& options, T listed,
                    Eigen::Vector4d& values, Elements e, const char* doc) {
    if (!s_.has(key))
      return;
    if (!s_.node()[key].IsSequence()) {
      choice(key, field, options, doc);
      return;
    }
    list(key, values, e, "", doc);
    field = listed;
  }
  // A list every knot path has (no default), of any length or of another list's.
  void series(const char* key, std::vector<double>& field, const std::vector<double>* length_of,
              double scale, const char*, const char*) {
    field = s_.list(key, length_of ? length_of->size() : 0);
    if (scale != 1.0) {
      for (double& x : field)
        x *= scale;
    }
  }
  void retired(const char* key, const char* message) {
    if (s_.has(key))
      s_.fail(key, message);
  }
  template <class F>
  void onRead(F&& step) {
    step(s_);
  }
  template <class F>
  void onlyIf(bool, F&& visit) {
    visit(*this);
  }
  template <class F, class D>
  void readBy(F&& read, D&&) {
    read(s_);
  }
  template <class F>
  void section(const char* key, const char*, F&& visit, SectionUse use = {}) {
    // Below an absent section the section is absent too (s_.sub would hand it a null map).
    YamlSection sub =
        s_.node() ? s_.sub(key) : YamlSection(absentNode(), s_.source(), s_.full(key));
    if (use.active) {
      if (use.required && !sub.node())
        s_.fail(key, use.required);
      KeyReader reader(sub, base_dir_);
      visit(reader);
    }
    sub.finish();
  }

 private:
  YamlSection& s_;
  const std::string& base_dir_;
};

// --- The lister: one ScenarioKeyInfo per key, its default the field's value.

// The text of x that reads back as exactly x (results.json's `keys` must load to the same
// episode, bit for bit): 15 significant digits where they do, which keeps the reference's
// defaults tidy, else 16 or 17.
std::string numberText(double x) {
  if (x == 0.0)
    return "0";  // and not "-0"
  char buf[40];
  if (x == std::floor(x) && std::fabs(x) < 1e16) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
  } else {
    for (int digits = 15; digits <= 17; ++digits) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, x);
      if (std::strtod(buf, nullptr) == x)
        break;
    }
  }
  std::string s = buf;
  const std::size_t e = s.find("e-0");  // 1e-06 -> 1e-6
  if (e != std::string::npos)
    s.erase(e + 2, 1);
  return s;
}

// The text of a value stored as text x scale (an angle in degrees of a field in radians): one
// whose number times `scale` is exactly x where one lies within a few ulps of x / scale, the
// tidy 15-digit form first; else x / scale's own.
std::string scaledText(double x, double scale) {
  if (scale == 1.0)
    return numberText(x);
  const double v = x / scale;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  std::vector<double> candidates = {std::strtod(buf, nullptr), v};
  double up = v, down = v;
  for (int k = 0; k < 8; ++k) {
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
    candidates.push_back(up);
    candidates.push_back(down);
  }
  for (double c : candidates)
    if (c * scale == x)
      return numberText(c);
  return numberText(v);
}

template <class It>
std::string listText(It begin, It end, double scale = 1.0) {
  std::string s = "[";
  for (It i = begin; i != end; ++i)
    s += (i == begin ? "" : ", ") + scaledText(*i, scale);
  return s + "]";
}

std::string rangeText(Range r) {
  const bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
  if (lo && hi)
    return r.lo == r.hi ? numberText(r.lo) : numberText(r.lo) + " – " + numberText(r.hi);
  if (lo)
    return "≥ " + numberText(r.lo);
  return hi ? "≤ " + numberText(r.hi) : "";
}

std::string elementsText(Elements e) {
  return std::string("each ") + (e.open ? "> " : "≥ ") + numberText(e.lo);
}

template <class T>
bool sameValue(const T& a, const T& b) {
  return a == b;
}
bool sameValue(const ArmBodyConfig& a, const ArmBodyConfig& b) {
  const ArmRadii &p = a.radii, &q = b.radii;
  return a.l_upper == b.l_upper && a.l_fore == b.l_fore && a.l_hand == b.l_hand &&
         a.body_mass == b.body_mass && a.sex == b.sex && p.shoulder == q.shoulder &&
         p.upper_arm == q.upper_arm && p.elbow == q.elbow && p.forearm == q.forearm &&
         p.hand == q.hand && p.hand_offset == q.hand_offset;
}

// The name of a choice's current value ("none" when it is none of them), and all names.
template <class T>
std::string choiceDefault(const T& field, const Options<T>& options) {
  for (const Option<T>& o : options) {
    if (sameValue(field, o.value))
      return "`" + o.name + "`";
  }
  return "none";
}
template <class T>
std::vector<std::string> choiceNames(const Options<T>& options) {
  std::vector<std::string> names;
  for (const Option<T>& o : options)
    names.push_back(o.name);
  return names;
}
std::string choicesText(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names)
    s += (s.empty() ? "`" : ", `") + n + "`";
  return s;
}

class KeyLister {
 public:
  KeyLister(std::string prefix, std::vector<ScenarioKeyInfo>& rows)
      : prefix_(std::move(prefix)), rows_(rows) {}

  void number(const char* key, double& field, Range r, const char* unit, const char* doc) {
    ranged(add(key, "number", unit, numberText(field), doc), r);
  }
  void number(const char* key, std::uint64_t& field, Range r, const char* unit, const char* doc) {
    ranged(add(key, "integer", unit, std::to_string(field), doc), r);
  }
  void number(const char* key, std::optional<double>& field, Range r, const char* unit,
              const char* doc) {
    ranged(add(key, "number", unit, field ? numberText(*field) : "none", doc), r);
  }
  void angle(const char* key, double& radians, Range degrees, const char* doc) {
    ranged(add(key, "number", "deg", scaledText(radians, kDeg), doc), degrees);
  }
  void integer(const char* key, int& field, int lo, int hi, const char* doc) {
    ranged(add(key, "integer", "", std::to_string(field), doc), {double(lo), double(hi)});
  }
  void version(const char* key, int version, const char* doc) {
    ranged(add(key, "integer", "", std::to_string(version), doc),
           {double(version), double(version)});
  }
  void flag(const char* key, bool& field, const char* doc) {
    add(key, "true/false", "", field ? "true" : "false", doc);
  }
  void path(const char* key, std::string& field, const char* doc) {
    add(key, "file", "", field.empty() ? "none" : field, doc);
  }
  template <class T>
  bool choice(const char* key, T& field, const Options<T>& options, const char* doc) {
    ScenarioKeyInfo& k = add(key, "choice", "", choiceDefault(field, options), doc);
    k.choices = choiceNames(options);
    k.range_text = choicesText(k.choices);
    return false;
  }
  void vec3(const char* key, Eigen::Vector3d& field, const char* unit, const char* doc) {
    add(key, "[x, y, z]", unit, listText(field.begin(), field.end()), doc);
  }
  void vec3(const char* key, Eigen::Vector3d& field, bool& given, const char* unit,
            const char* doc) {
    add(key, "[x, y, z]", unit, given ? listText(field.begin(), field.end()) : "none", doc);
  }
  void list(const char* key, Eigen::Vector4d& field, Elements e, const char* unit,
            const char* doc) {
    add(key, "4 numbers", unit, listText(field.begin(), field.end()), doc).range_text =
        elementsText(e);
  }
  template <class T>
  void choiceOrList(const char* key, T& field, const Options<T>& options, T listed,
                    Eigen::Vector4d& values, Elements e, const char* doc) {
    ScenarioKeyInfo& k = add(
        key, "choice or 4 numbers", "",
        field == listed ? listText(values.begin(), values.end()) : choiceDefault(field, options),
        doc);
    k.choices = choiceNames(options);
    k.range_text = choicesText(k.choices) + ", or 4 numbers " + elementsText(e);
  }
  void series(const char* key, std::vector<double>& field, const std::vector<double>*, double scale,
              const char* unit, const char* doc) {
    add(key, "list", unit, field.empty() ? "none" : listText(field.begin(), field.end(), scale),
        doc);
  }
  void retired(const char* key, const char* message) { add(key, "retired", "", "", message); }
  template <class F>
  void onRead(F&&) {}
  template <class F>
  void onlyIf(bool applies, F&& visit) {
    const std::size_t first = rows_.size();
    visit(*this);
    for (std::size_t i = first; i < rows_.size(); ++i)
      rows_[i].applies = rows_[i].applies && applies;
  }
  template <class F, class D>
  void readBy(F&&, D&& describe) {
    describe(*this);
  }
  template <class F>
  void section(const char* key, const char* doc, F&& visit, SectionUse = {}) {
    add(key, "section", "", "", doc);
    KeyLister sub(prefix_ + key + ".", rows_);
    visit(sub);
  }

 private:
  ScenarioKeyInfo& add(const char* key, const char* type, const char* unit, std::string dflt,
                       const char* doc) {
    ScenarioKeyInfo k;
    k.key = prefix_ + key;
    k.type = type;
    k.unit = unit;
    k.default_text = std::move(dflt);
    k.doc = doc;
    rows_.push_back(std::move(k));
    return rows_.back();
  }
  static void ranged(ScenarioKeyInfo& k, Range r) {
    k.has_range = true;
    k.lo = r.lo;
    k.hi = r.hi;
    k.range_text = rangeText(r);
  }

  std::string prefix_;
  std::vector<ScenarioKeyInfo>& rows_;
};

std::string cell(const std::string& text) {
  return text.empty() ? "—" : text;
}

std::string tableHead() {
  return "| key | type | default | range or choices | meaning |\n|---|---|---|---|---|\n";
}

}  // namespace

std::vector<ScenarioKeyInfo> scenarioKeys() {
  const Scenario defaults;
  return scenarioKeys(defaults);
}

std::vector<ScenarioKeyInfo> scenarioKeys(const Scenario& values) {
  std::vector<ScenarioKeyInfo> rows;
  Scenario walked = values;  // the walk derives fields (robot bases, impedance) as it goes
  KeyLister lister("", rows);
  visitScenario(lister, walked);
  return rows;
}

namespace {

// A key's value text (as the reference writes it) as JSON: YAML scalars become numbers,
// true/false or text; a choice's Markdown quotes are dropped.
nlohmann::json valueJson(const YAML::Node& n) {
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (const YAML::Node& e : n)
      a.push_back(valueJson(e));
    return a;
  }
  const std::string text = n.Scalar();
  if (text == "true" || text == "false")
    return text == "true";
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (!text.empty() && end == text.c_str() + text.size())
    return x == std::floor(x) && std::fabs(x) < 1e15 ? nlohmann::json(static_cast<long long>(x))
                                                     : nlohmann::json(x);
  return text;
}

// Empty: the key is unset (its text "none"), left out so the tree stays a valid scenario.
std::optional<nlohmann::json> keyValueJson(const ScenarioKeyInfo& k) {
  const std::string& text = k.default_text;
  if (text == "none")
    return std::nullopt;
  if (text.size() >= 2 && text.front() == '`' && text.back() == '`')
    return text.substr(1, text.size() - 2);  // a choice's name
  if (k.type == "file")
    return text;
  return valueJson(YAML::Load(text));
}

}  // namespace

nlohmann::json scenarioKeysJson(const Scenario& values) {
  nlohmann::json root = nlohmann::json::object();
  for (const ScenarioKeyInfo& k : scenarioKeys(values)) {
    if (k.type == "retired" || !k.applies)
      continue;
    nlohmann::json* node = &root;
    std::size_t start = 0;
    for (std::size_t dot = k.key.find('.'); dot != std::string::npos;
         start = dot + 1, dot = k.key.find('.', start))
      node = &(*node)[k.key.substr(start, dot - start)];
    const std::string leaf = k.key.substr(start);
    if (k.type == "section") {
      (*node)[leaf] = nlohmann::json::object();
    } else if (std::optional<nlohmann::json> v = keyValueJson(k)) {
      (*node)[leaf] = std::move(*v);
    }
  }
  return root;
}

std::string scenarioKeyMarkdown() {
  std::string md = std::string(kScenarioKeysBegin) + "\n\n### Top level\n\n" + tableHead();
  for (const ScenarioKeyInfo& k : scenarioKeys()) {
    if (k.type == "section") {
      md += "\n### `" + k.key + "`\n\n" + k.doc + "\n\n" + tableHead();
      continue;
    }
    const std::string type = k.unit.empty() ? k.type : k.type + " (" + k.unit + ")";
    md += "| `" + k.key + "` | " + type + " | " + cell(k.default_text) + " | " +
          cell(k.range_text) + " | " + k.doc + " |\n";
  }
  return md + "\n" + kScenarioKeysEnd + "\n";
}

void readScenarioKeys(YamlSection& root, const std::string& base_dir, Scenario& sc) {
  KeyReader reader(root, base_dir);
  visitScenario(reader, sc);
  root.finish();
}

}  // namespace armscye
