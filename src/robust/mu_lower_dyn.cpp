// mu.hpp: the certified lower bound for any dimension (MatrixXcd).
#include "robust/mu_lower_detail.hpp"

namespace dobshape::mu_detail {

MuLowerBound lower_impl_dyn(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuLowerBound* warm) {
    return lower_impl_t<MatrixXcd>(M, s, o, warm);
}

}  // namespace dobshape::mu_detail
