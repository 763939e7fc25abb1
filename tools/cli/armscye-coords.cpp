// armscye-coords: Cartesian points <-> dressing coordinates (s, l, theta) of one posture.
//   armscye-coords --posture P.csv --points PTS.csv --out OUT.csv            x,y,z -> s,l,theta
//   armscye-coords --posture P.csv --points SLT.csv --out OUT.csv --inverse  s,l,theta -> x,y,z
// The arm-plane normal v is oriented along --body (a direction towards the body); by default it
// is the flexion axis (shoulder->elbow) x (elbow->hand) of the posture.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "controllers/dressing_coordinate.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/posture_csv.hpp"

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace armscye;
  CLI::App app("Dressing coordinate transform (method eqs. 11-14)", "armscye-coords");
  std::string posture_path, points_path, out;
  std::vector<double> body;
  bool inverse = false;
  DressingCurveConfig curve;
  app.add_option("--posture", posture_path, "posture CSV (its first row is used)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--points", points_path, "points CSV: x,y,z (or s,l,theta with --inverse)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out, "output CSV")->required();
  app.add_flag("--inverse", inverse, "map s,l,theta to x,y,z");
  addListOption(app, "--body", body, "direction towards the body (3 values: x,y,z)", 3);
  app.add_option("--arc-radius", curve.arc_radius, "elbow arc radius [m]")->capture_default_str();
  return runCli(app, argc, argv, [&]() -> int {
    const CsvTable ptable = readCsv(posture_path, postureColumns());
    if (ptable.rows.empty()) {
      throw InputError(posture_path + ": no data rows after the header");
    }
    const ArmPosture posture = postureFromRow(ptable, 0);
    Eigen::Vector3d hint = (posture.p_e - posture.p_s).cross(posture.p_h - posture.p_e);
    if (body.size() == 3) {
      hint = Eigen::Vector3d(body[0], body[1], body[2]);
    }
    if (!hint.allFinite() || !(curve.arc_radius > 0.0)) {
      throw InputError("--body must be finite and --arc-radius positive");
    }
    const DressingFrame frame = makeDressingFrame(posture, hint, curve);
    const std::vector<std::string> in_cols = inverse ? std::vector<std::string>{"s", "l", "theta"}
                                                     : std::vector<std::string>{"x", "y", "z"};
    const CsvTable pts = readCsv(points_path, in_cols);
    const int a = pts.requireColumn(in_cols[0]);
    const int b = pts.requireColumn(in_cols[1]);
    const int c = pts.requireColumn(in_cols[2]);
    std::vector<std::vector<double>> rows;
    for (std::size_t i = 0; i < pts.rows.size(); ++i) {
      const auto& r = pts.rows[i];
      if (inverse) {
        if (r[b] < 0.0) {
          throw InputError(points_path + ":" + std::to_string(pts.lines[i]) +
                           ": column 'l': expected a distance >= 0");
        }
        const Eigen::Vector3d x = fromDressingCoordinate(frame, {r[a], r[b], r[c]});
        rows.push_back({x.x(), x.y(), x.z()});
      } else {
        const DressingCoordinate d = toDressingCoordinate(frame, Eigen::Vector3d(r[a], r[b], r[c]));
        rows.push_back({d.s, d.l, d.theta});
      }
    }
    writeCsvAtomic(out,
                   inverse ? std::vector<std::string>{"x", "y", "z"}
                           : std::vector<std::string>{"s", "l", "theta"},
                   rows);
    return 0;
  });
}
