#include "controllers/gmr.hpp"

namespace armscye {

template struct GmrModel<>;
template struct GmrWorkspace<>;

GmrPrediction gmr(const Gmm& gmm, const std::vector<int>& input_dims, const Eigen::VectorXd& x) {
  const GmrModel<> model = makeGmr<>(gmm, input_dims);
  if (x.size() != model.inputDim()) {
    throw std::invalid_argument("GMR: query has " + std::to_string(x.size()) +
                                " values, expected " + std::to_string(model.inputDim()));
  }
  GmrWorkspace<> ws(model);
  GmrPrediction out{Eigen::VectorXd(model.outputDim()),
                    Eigen::MatrixXd(model.outputDim(), model.outputDim())};
  gmr(model, ws, x, out.mean, &out.covariance);
  return out;
}

}  // namespace armscye
