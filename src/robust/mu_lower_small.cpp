// mu.hpp: the certified lower bound for dim <= kSmall (fixed-capacity matrices, no heap in the inner loop).
#include "robust/mu_lower_detail.hpp"

namespace dobshape::mu_detail {

MuLowerBound lower_impl_small(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuLowerBound* warm) {
    return lower_impl_t<SmallCMat>(M, s, o, warm);
}

}  // namespace dobshape::mu_detail
