// Catalogue of malformed input files, one table per loader: each entry is a file text and the
// exact message fragment the loader must give (file, line or key, what was expected). Every
// numeric field is also tried with NaN, infinities and 1e999 (which overflows a double).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "engine/io/csv_table.hpp"
#include "engine/io/demonstration_csv.hpp"
#include "engine/io/model_json.hpp"
#include "engine/io/posture_csv.hpp"
#include "test/bad_input_support.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

// The values no loader may take for a number.
const std::vector<std::string>& nonFinite() {
  static const std::vector<std::string> v = {"nan",  "NaN",      "-nan",  "inf",
                                             "-inf", "Infinity", "1e999", "-1e999"};
  return v;
}

const std::string kPostureHeader =
    "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y,hand_z\n";
const std::string kPostureRow = "0,0,0,0,0.25,0,0,0.25,0.26,0\n";

TEST(BadInputs, CsvTable) {
  std::vector<BadInput> cases = {
      {"empty.csv", "", "{F}: empty file, expected a header row"},
      {"blank_only.csv", "\n \n\t\n", "{F}: empty file, expected a header row"},
      {"empty_header_cell.csv", "t,,x\n", "{F}:1: header column 2 is empty"},
      {"duplicate_column.csv", "t,x,x\n", "{F}:1: header names column 'x' twice"},
      {"short_row.csv", "t,x\n0,1\n1\n", "{F}:3: expected 2 cells as in the header, got 1"},
      {"long_row.csv", "t,x\n0,1,2\n", "{F}:2: expected 2 cells as in the header, got 3"},
      {"empty_cell.csv", "t,x\n0,\n", "{F}:2: column 'x': expected a finite number, got ''"},
      {"word.csv", "t,x\n0,one\n", "{F}:2: column 'x': expected a finite number, got 'one'"},
      {"trailing.csv", "t,x\n0,1m\n", "{F}:2: column 'x': expected a finite number, got '1m'"},
      {"hex.csv", "t,x\n0,0x10\n", "{F}:2: column 'x': expected a finite number, got '0x10'"},
      {"missing_t.csv", "x\n1\n", "{F}:1: missing column 't' (header is 'x')"},
  };
  for (const std::string& v : nonFinite()) {
    cases.push_back({"x_" + v + ".csv", "t,x\n0,1\n\n1," + v + "\n",
                     "{F}:4: column 'x': expected a finite number, got '" + v + "'"});
  }
  expectAllRejected<InputError>("csv_table", cases,
                                [](const std::string& p) { (void)readCsv(p, {"t"}); });
}

TEST(BadInputs, PostureCsv) {
  std::vector<BadInput> cases = {
      {"header_only.csv", kPostureHeader, "{F}: no data rows after the header"},
      {"no_hand_z.csv",
       "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y\n",
       "{F}:1: missing column 'hand_z'"},
      {"zero_upper_arm.csv", kPostureHeader + kPostureRow + "1,0,0,0,0,0,0,0.25,0.26,0\n",
       "{F}:3: columns 'elbow_*': zero-length upper arm (elbow equals shoulder)"},
      {"zero_forearm.csv", kPostureHeader + "0,0,0,0,0.25,0,0,0.25,0,0\n",
       "{F}:2: columns 'hand_*': zero-length forearm (hand equals elbow)"},
      // Finite coordinates whose segment length overflows are no posture either.
      {"overflow_segment.csv", kPostureHeader + "0,0,0,0,1e200,1e200,0,0.25,0.26,0\n",
       "{F}:2: columns 'elbow_*': upper arm length not finite"},
  };
  for (const std::string& v : nonFinite()) {
    cases.push_back({"elbow_y_" + v + ".csv",
                     kPostureHeader + "0,0,0,0,0.25," + v + ",0,0.25,0.26,0\n",
                     "{F}:2: column 'elbow_y': expected a finite number, got '" + v + "'"});
    cases.push_back({"t_" + v + ".csv", kPostureHeader + v + ",0,0,0,0.25,0,0,0.25,0.26,0\n",
                     "{F}:2: column 't': expected a finite number, got '" + v + "'"});
  }
  expectAllRejected<InputError>("posture_csv", cases,
                                [](const std::string& p) { (void)readPostureCsv(p); });
}

TEST(BadInputs, DemonstrationCsv) {
  const std::string header =
      "t,x,y,z,qx,qy,qz,qw,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y,"
      "hand_z\n";
  const std::string arm = ",0,0,0,0.253,0,0,0.253,0.264,0\n";
  const std::string row0 = "0,0.28,0.26,-0.09,0.1,0,0,0.995" + arm;
  std::vector<BadInput> cases = {
      {"one_row.csv", header + row0, "{F}: a demonstration needs at least 2 rows"},
      {"no_qw.csv", "t,x,y,z,qx,qy,qz\n", "{F}:1: missing column 'qw'"},
      {"time_repeats.csv", header + row0 + "0,0.28,0.25,-0.09,0.1,0,0,0.995" + arm,
       "{F}:3: column 't': expected a time greater than the previous row's"},
      {"time_back.csv", header + "1,0.28,0.26,-0.09,0.1,0,0,0.995" + arm + row0,
       "{F}:3: column 't': expected a time greater than the previous row's"},
      {"zero_quaternion.csv", header + row0 + "0.1,0.28,0.25,-0.09,0,0,0,0" + arm,
       "{F}:3: columns 'qx,qy,qz,qw': zero quaternion"},
      // A finite quaternion whose norm overflows would normalise to zero.
      {"huge_quaternion.csv", header + row0 + "0.1,0.28,0.25,-0.09,1e200,0,0,1e200" + arm,
       "{F}:3: columns 'qx,qy,qz,qw': quaternion norm not finite"},
      {"zero_upper_arm.csv",
       header + "0,0.28,0.26,-0.09,0.1,0,0,0.995,0,0,0,0,0,0,0.253,0.264,0\n" + row0,
       "{F}:2: columns 'elbow_*': zero-length upper arm"},
  };
  for (const std::string& v : nonFinite()) {
    cases.push_back({"qw_" + v + ".csv", header + row0 + "0.1,0.28,0.25,-0.09,0.1,0,0," + v + arm,
                     "{F}:3: column 'qw': expected a finite number, got '" + v + "'"});
    cases.push_back({"x_" + v + ".csv",
                     header + row0 + "0.1," + v + ",0.25,-0.09,0.1,0,0,0.995" + arm,
                     "{F}:3: column 'x': expected a finite number, got '" + v + "'"});
  }
  expectAllRejected<InputError>("demonstration_csv", cases,
                                [](const std::string& p) { (void)readDemonstrationCsv(p); });
}

// A valid 2-D, one-component GMM object (without format_version/type), `weight` and `mean`
// substituted as raw JSON text.
std::string gmmBody(const std::string& columns, const std::string& weight, const std::string& mean,
                    const std::string& cov = "[[0.01,0],[0,0.01]]") {
  return "\"columns\": " + columns + ", \"weights\": [" + weight + "], \"means\": [[" + mean +
         ", 0]], \"covariances\": [" + cov + "]";
}

TEST(BadInputs, GmmJson) {
  const std::string head = "{\"format_version\": 1, \"type\": \"gmm\", ";
  const std::string cols = "[\"a\", \"b\"]";
  std::vector<BadInput> cases = {
      {"empty.json", "", "{F}: not valid JSON"},
      {"truncated.json", head, "{F}: not valid JSON"},
      {"array.json", "[1, 2]", "{F}: key 'format_version': missing"},
      {"version.json", "{\"format_version\": 2, \"type\": \"gmm\"}",
       "{F}: key 'format_version': version 2 not supported (expected 1)"},
      {"version_string.json", "{\"format_version\": \"1\", \"type\": \"gmm\"}",
       "{F}: key 'format_version': version \"1\" not supported (expected 1)"},
      {"type.json", "{\"format_version\": 1, \"type\": \"policy\"}",
       "{F}: key 'type': expected \"gmm\", got \"policy\""},
      {"no_columns.json", head + "\"weights\": [1]}", "{F}: key 'columns': missing"},
      {"column_number.json", head + gmmBody("[\"a\", 2]", "1", "0") + "}",
       "{F}: key 'columns': expected strings"},
      {"weight_string.json", head + gmmBody(cols, "\"1\"", "0") + "}",
       "{F}: key 'weights[0]': expected a number, got string"},
      {"no_weights.json", head + "\"columns\": [\"a\"], \"weights\": []}",
       "{F}: key 'weights': expected at least one component"},
      {"mean_short.json",
       head + "\"columns\": " + cols +
           ", \"weights\": [1], \"means\": [[0]], \"covariances\": [[[1,0],[0,1]]]}",
       "{F}: key 'means[0]': expected an array of 2 numbers"},
      {"covariance_shape.json", head + gmmBody(cols, "1", "0", "[[0.01,0]]") + "}",
       "{F}: key 'covariances[0]': expected 2 x 2 array"},
      {"covariance_not_pd.json", head + gmmBody(cols, "1", "0", "[[1,2],[2,1]]") + "}",
       "{F}: key 'covariances': "},
  };
  // JSON has no NaN or infinity literal: those are syntax errors with a line and a column;
  // 1e999 is valid JSON syntax but no double.
  for (const std::string& v : std::vector<std::string>{"NaN", "Infinity", "-Infinity", "nan"}) {
    cases.push_back(
        {std::string("weight_") + v + ".json", head + "\n" + gmmBody(cols, v, "0") + "}",
         "{F}: not valid JSON: [json.exception.parse_error.101] parse error at line 2"});
  }
  // nlohmann::json throws out_of_range (no std::runtime_error) for these: it must come out
  // as an InputError naming the file and the number.
  for (const std::string& v : std::vector<std::string>{"1e999", "-1e999"}) {
    const std::string overflow =
        "{F}: not valid JSON: [json.exception.out_of_range.406] number overflow parsing '" + v +
        "'";
    cases.push_back({"mean_" + v + ".json", head + gmmBody(cols, "1", v) + "}", overflow});
    cases.push_back({"cov_" + v + ".json",
                     head + gmmBody(cols, "1", "0", "[[" + v + ",0],[0,1]]") + "}", overflow});
  }
  expectAllRejected<InputError>("gmm_json", cases,
                                [](const std::string& p) { (void)readGmmJson(p); });
}

TEST(BadInputs, PolicyJson) {
  const std::string tp_head = "{\"format_version\": 1, \"type\": \"tpgmm-policy\", ";
  const std::string frame_cols = "[\"tau\", \"x\", \"y\", \"z\"]";
  const std::string frame_gmm = "\"columns\": " + frame_cols +
                                ", \"weights\": [1], \"means\": [[0, 0, 0, 0]], \"covariances\": "
                                "[[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]";
  const auto frame = [&](const std::string& name) {
    return "{\"frame\": \"" + name + "\", " + frame_gmm + "}";
  };
  const std::string frames =
      "\"frames\": [" + frame("shoulder") + ", " + frame("elbow") + ", " + frame("hand") + "]";
  const auto tp = [&](const std::string& duration, const std::string& v_hint) {
    return tp_head + "\"parameters\": {\"duration\": " + duration + ", \"v_hint\": " + v_hint +
           "}, " + frames + "}";
  };
  const std::string dc_head = "{\"format_version\": 1, \"type\": \"dressing-coordinate-policy\", ";
  std::vector<BadInput> cases = {
      {"type.json", "{\"format_version\": 1, \"type\": \"gmm\", \"parameters\": {}}",
       "{F}: key 'type': expected \"dressing-coordinate-policy\" or \"tpgmm-policy\", got \"gmm\""},
      {"no_parameters.json", tp_head + frames + "}", "{F}: key 'parameters': missing"},
      {"no_duration.json", tp_head + "\"parameters\": {\"v_hint\": [0,0,1]}, " + frames + "}",
       "{F}: key 'parameters.duration': missing"},
      {"v_hint_short.json", tp("5", "[0, 1]"),
       "{F}: key 'parameters.v_hint': expected an array of 3 numbers"},
      {"two_frames.json",
       tp_head + "\"parameters\": {\"duration\": 5, \"v_hint\": [0,0,1]}, \"frames\": [" +
           frame("shoulder") + ", " + frame("elbow") + "]}",
       "{F}: key 'frames': expected 3 frames (shoulder, elbow, hand)"},
      {"frame_name.json",
       tp_head + "\"parameters\": {\"duration\": 5, \"v_hint\": [0,0,1]}, \"frames\": [" +
           frame("shoulder") + ", " + frame("wrist") + ", " + frame("hand") + "]}",
       "{F}: key 'frames[1].frame': expected \"elbow\""},
      {"dc_no_rate.json", dc_head + "\"parameters\": {}}",
       "{F}: key 'parameters.progress_rate': missing"},
  };
  for (const std::string& v : std::vector<std::string>{"1e999", "-1e999"}) {
    const std::string overflow =
        "{F}: not valid JSON: [json.exception.out_of_range.406] number overflow parsing '" + v +
        "'";
    cases.push_back({"duration_" + v + ".json", tp(v, "[0, 0, 1]"), overflow});
    cases.push_back({"v_hint_" + v + ".json", tp("5", "[0, " + v + ", 1]"), overflow});
  }
  for (const std::string& v : std::vector<std::string>{"NaN", "Infinity"}) {
    cases.push_back(
        {"duration_" + v + ".json", tp(v, "[0, 0, 1]"),
         "{F}: not valid JSON: [json.exception.parse_error.101] parse error at line 1"});
  }
  expectAllRejected<InputError>("policy_json", cases,
                                [](const std::string& p) { (void)readPolicyJson(p); });
}

}  // namespace
}  // namespace armscye
