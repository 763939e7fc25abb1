// Cloth material of a garment, in the terms of Bullet's classic position-based soft body.
//
// Bullet's classic solver has no physical moduli: stiffnesses are per-iteration projection
// fractions in [0, 1]. `stretch` is the structural links' kLST, `bend` the kLST of the extra
// links Bullet generates between nodes `bending_distance` edges apart (generateBendingConstraints),
// so a rigid fabric has bend near 1 and a soft knit near 0. `bending_rigidity` is the other way
// to bend: a plate's rigidity in N m, applied as a force (cloth_bending.hpp); it is fitted on
// the garment's grid like the links (it comes out above the measured B on coarse grids). Friction
// is physical: Coulomb coefficients applied by the cloth world's own contact solve
// (cloth_world.hpp). There is no pressure (kPR = 0) and no volume conservation: a sleeve is an open
// surface.
#pragma once

#include <map>
#include <string>

#include "engine/sim/garment_mesh.hpp"

namespace armscye {

class YamlSection;

/// Material of one garment; the defaults are the long rigid sleeve (woven cotton shirting,
/// calibrated on the scene's 1250-node sleeve, mean edge 18 mm, at 1/1600 s, 5 iterations;
/// assets/garments/materials.yaml).
struct GarmentMaterial {
  double stretch = 0.8293;   ///< kLST of the mesh edges, (0, 1]
  double bend = 0.0156;      ///< kLST of the bending links, [0, 1]; 0 = no bending links
  int bending_distance = 2;  ///< 2: links across each interior edge; 3..4: all pairs that far
  /// Bending rigidity B per unit width [N m], [0, 0.01]: the fabric's measured KES-FB2 or
  /// cantilever value, applied as a grid-free plate bending force (cloth_bending.hpp) on top of
  /// any bending links. 0 = none.
  double bending_rigidity = 0.0;
  /// Long-range attachments [-], [0, 1]: no node may end a step farther from a grasped point
  /// than (1 + tether_strain) times their distance over the rest cloth (cloth_world.hpp). The
  /// fabric's EMT, its extension at 500 gf/cm (several times any dressing pull per width), is
  /// the bound a real fabric sets. 0 = none.
  double tether_strain = 0.0;
  /// Velocity damping [-], [0, 1): the fraction of each node's velocity removed per 1/400 s
  /// (kDampingReferenceStep_s). Bullet's kDP acts per cloth step, so at another step the cloth
  /// gets dampingPerStep(): the same decay per second (a per-step fraction would double the
  /// damping each time the step is halved).
  double damping = 0.02;
  /// Coulomb coefficients of the cloth on skin, [0, 5], mu_kinetic <= mu_static. Default: cotton
  /// fabric on dorsal forearm skin, static 0.31 +- 0.07, kinetic 0.25 +- 0.05 (Temel, Johnson,
  /// Lloyd, Tribology Letters 70, 2022). Moist skin raises them to about 1 and more (Derler &
  /// Gerhardt, Tribology Letters 45, 2012).
  double mu_static = 0.31;
  double mu_kinetic = 0.25;
  double mass = 0.0530;   ///< total garment mass [kg], spread by triangle area, > 0
  double margin = 0.004;  ///< collision margin / half thickness [m], (0, 0.05]
};

/// What the garment's fabric measures in standard tests, in physical units: the targets its
/// Bullet parameters are calibrated to (measureFabricResponse in material_response.hpp).
/// A value of 0 means not given.
struct FabricTargets {
  std::string fabric;             ///< what the fabric is ("woven cotton shirting")
  double areal_density = 0.0;     ///< weight per area [kg/m^2]
  double emt = 0.0;               ///< KES-FB1 extension at 500 gf/cm (490.3 N/m), fraction
  double bending_rigidity = 0.0;  ///< B per unit width [N m] (KES-FB2, cantilever)
};

/// The step at which GarmentMaterial::damping is the fraction removed per step [s].
inline constexpr double kDampingReferenceStep_s = 1.0 / 400.0;

/// Bullet's per-step kDP for `damping` at a cloth step of `dt_s` [s] > 0: 1 - (1 - damping)^(dt /
/// kDampingReferenceStep_s), the same velocity decay per second at every step (exactly
/// `damping` at the reference step).
double dampingPerStep(double damping, double dt_s);

/// Material of a preset garment (the three of the paper's interactive dressing study).
GarmentMaterial materialPreset(GarmentPreset preset);

/// Checks the ranges documented on GarmentMaterial; throws std::runtime_error naming
/// `context` and the field.
void validateMaterial(const GarmentMaterial& material, const std::string& context);

/// The largest Coulomb coefficient a material may give (rubber on glass stays below 5).
inline constexpr double kCoulombMuMax = 5.0;

/// Reads `mu_static` and `mu_kinetic` from a material section into `m` (range [0,
/// kCoulombMuMax], kinetic at most static); the retired `friction` key is an error naming them.
/// Shared by the material file and the scenario's `material:` overrides.
void readCoulombFriction(YamlSection& section, GarmentMaterial& m);

/// Reads a YAML map `name: {stretch: .., bend: .., ...}`. Keys left out keep the defaults of
/// GarmentMaterial. Errors (std::runtime_error) give "file:line:column: key 'k': ..." for an
/// unknown key, a value of the wrong type, a non-finite or out-of-range value, or a malformed
/// file; a missing file names the file.
std::map<std::string, GarmentMaterial> loadMaterialMap(const std::string& path);

/// The same from YAML text; `source` names it in error messages.
std::map<std::string, GarmentMaterial> parseMaterialMap(const std::string& yaml_text,
                                                        const std::string& source);

/// The fabric of each material of the same file: the optional keys `fabric` (text) and
/// `measured: {areal_density_kg_m2, emt, bending_rigidity_Nm}`, each > 0; a material without
/// them maps to empty targets. Errors as loadMaterialMap.
std::map<std::string, FabricTargets> loadFabricTargets(const std::string& path);
std::map<std::string, FabricTargets> parseFabricTargets(const std::string& yaml_text,
                                                        const std::string& source);

}  // namespace armscye
