// armscye-gmm: fit a GMM to CSV columns (EM, K by BIC) and query it by GMR.
//   armscye-gmm fit --data D.csv --columns a,b,c [--k K | --k-min 1 --k-max 12] [--seed S]
//                   --out M.json
//   armscye-gmm predict --model M.json --inputs a,b --data Q.csv --out P.csv
// predict writes the input columns, mean_<c> for each other model column c, then cov_<a>_<b>
// for every ordered pair of them. Bad input files exit with status 2.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include "engine/io/cli_support.hpp"

#include "controllers/gmm.hpp"
#include "controllers/gmr.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/model_json.hpp"

namespace {

using namespace armscye;

std::vector<std::string> splitNames(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s + ",") {
    if (c == ',') {
      if (!cur.empty())
        out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  return out;
}

int fit(const std::string& data_path, const std::string& columns, int k, int k_min, int k_max,
        std::uint64_t seed, int n_init, const std::string& out) {
  const std::vector<std::string> names = splitNames(columns);
  if (names.empty())
    throw InputError("--columns: expected a comma-separated list of names");
  const CsvTable t = readCsv(data_path, names);
  if (t.rows.empty())
    throw InputError(data_path + ": no data rows");
  Eigen::MatrixXd x(static_cast<Eigen::Index>(t.rows.size()),
                    static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto c = static_cast<std::size_t>(t.requireColumn(names[j]));
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = t.rows[i][c];
    }
  }
  GmmFitConfig config;
  config.seed = seed;
  config.n_init = n_init;
  if (k > 0)
    k_min = k_max = k;
  const BicSelection sel = selectByBic(x, k_min, k_max, config);
  std::printf("%4s %16s %16s\n", "K", "log-likelihood", "BIC");
  for (std::size_t i = 0; i < sel.k.size(); ++i) {
    std::printf("%4d %16.4f %16.4f\n", sel.k[i], sel.log_likelihood[i], sel.bic[i]);
  }
  const GmmFitResult& best = sel.best;
  std::printf("chosen K = %d (%d iterations, %s, mean log-likelihood %.6f)\n", best.k_used,
              best.iterations, best.converged ? "converged" : "not converged",
              best.log_likelihood / static_cast<double>(x.rows()));
  for (const std::string& e : best.events)
    std::printf("note: %s\n", e.c_str());
  writeGmmJson(out, {names, best.model});
  return 0;
}

int predict(const std::string& model_path, const std::string& inputs, const std::string& data_path,
            const std::string& out) {
  const NamedGmm m = readGmmJson(model_path);
  const std::vector<std::string> in_names = splitNames(inputs);
  std::vector<int> in_dims;
  for (const std::string& n : in_names) {
    const auto it = std::find(m.columns.begin(), m.columns.end(), n);
    if (it == m.columns.end())
      throw InputError(model_path + ": model has no column '" + n + "'");
    in_dims.push_back(static_cast<int>(it - m.columns.begin()));
  }
  const GmrModel<> model = makeGmr<>(m.gmm, in_dims);
  const CsvTable t = readCsv(data_path, in_names);
  std::vector<std::string> cols = in_names;
  for (int o : model.output_dims)
    cols.push_back("mean_" + m.columns[static_cast<std::size_t>(o)]);
  for (int a : model.output_dims) {
    for (int b : model.output_dims) {
      cols.push_back("cov_" + m.columns[static_cast<std::size_t>(a)] + "_" +
                     m.columns[static_cast<std::size_t>(b)]);
    }
  }
  GmrWorkspace<> ws(model);
  Eigen::VectorXd x(model.inputDim()), mean(model.outputDim());
  Eigen::MatrixXd cov(model.outputDim(), model.outputDim());
  std::vector<std::vector<double>> rows;
  for (const std::vector<double>& r : t.rows) {
    std::vector<double> row;
    for (std::size_t j = 0; j < in_names.size(); ++j) {
      x(static_cast<Eigen::Index>(j)) = r[static_cast<std::size_t>(t.requireColumn(in_names[j]))];
      row.push_back(x(static_cast<Eigen::Index>(j)));
    }
    gmr(model, ws, x, mean, &cov);
    for (Eigen::Index i = 0; i < mean.size(); ++i)
      row.push_back(mean(i));
    for (Eigen::Index a = 0; a < cov.rows(); ++a) {
      for (Eigen::Index b = 0; b < cov.cols(); ++b)
        row.push_back(cov(a, b));
    }
    rows.push_back(std::move(row));
  }
  writeCsvAtomic(out, cols, rows);
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Fit Gaussian mixture models and query them by regression (GMR).", "armscye-gmm"};
  app.require_subcommand(1);
  std::string data, out, model;
  std::vector<std::string> columns, inputs;
  int k = 0, k_min = 1, k_max = 12, n_init = 1;
  std::uint64_t seed = 0;
  CLI::App* f = app.add_subcommand("fit", "EM fit, K fixed or chosen by BIC; writes model JSON");
  f->add_option("--data", data, "CSV with a header row")->required();
  addListOption(*f, "--columns", columns, "columns to model (comma- or space-separated)")
      ->required();
  auto* k_opt = f->add_option("--k", k, "fixed number of components")->check(CLI::PositiveNumber);
  f->add_option("--k-min", k_min, "smallest K tried by BIC")
      ->excludes(k_opt)
      ->check(CLI::PositiveNumber);
  f->add_option("--k-max", k_max, "largest K tried by BIC")
      ->excludes(k_opt)
      ->check(CLI::PositiveNumber);
  f->add_option("--seed", seed, "k-means++ seed");
  f->add_option("--n-init", n_init, "initialisations per K (best kept)")
      ->check(CLI::PositiveNumber);
  f->add_option("--out", out, "model JSON")->required();
  CLI::App* p = app.add_subcommand("predict", "GMR: condition on input columns; writes CSV");
  p->add_option("--model", model, "model JSON")->required();
  addListOption(*p, "--inputs", inputs, "input columns (comma- or space-separated)")->required();
  p->add_option("--data", data, "CSV with the input columns")->required();
  p->add_option("--out", out, "output CSV")->required();
  // The fit and predict functions read the lists as comma-joined names.
  const auto join = [](const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& n : names) {
      if (!text.empty())
        text += ',';
      text += n;
    }
    return text;
  };
  return runCli(app, argc, argv, [&]() -> int {
    try {
      if (f->parsed())
        return fit(data, join(columns), k, k_min, k_max, seed, n_init, out);
      return predict(model, join(inputs), data, out);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  });
}
