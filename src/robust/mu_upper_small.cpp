// mu.hpp: the D–G scaling upper bound for dim <= kSmall (fixed-capacity matrices, no heap in the inner loop).
#include "robust/mu_upper_detail.hpp"

namespace dobshape::mu_detail {

MuUpperBound upper_impl_small(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                              const MuUpperBound* warm, double lower_known) {
    return upper_impl_t<SmallCMat>(M, s, use_g, o, warm, lower_known);
}

}  // namespace dobshape::mu_detail
