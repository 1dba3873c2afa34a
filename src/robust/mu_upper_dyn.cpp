// mu.hpp: the D–G scaling upper bound for any dimension (MatrixXcd).
#include "robust/mu_upper_detail.hpp"

namespace dobshape::mu_detail {

MuUpperBound upper_impl_dyn(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                            const MuUpperBound* warm, double lower_known) {
    return upper_impl_t<MatrixXcd>(M, s, use_g, o, warm, lower_known);
}

}  // namespace dobshape::mu_detail
