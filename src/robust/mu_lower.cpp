// mu.hpp: the certified lower bound (Young–Doyle power iteration, local certification, the
// exact two-real-block polynomial path and the exhaustive boundary scan).
#include "robust/mu.hpp"

#include "robust/mu_detail.hpp"

namespace dobshape {

using namespace mu_detail;

MuLowerBound mu_lower(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuLowerBound* warm) {
    check_matrix(M, s, "mu_lower");
    if (s.dim() <= kSmall) return lower_impl_small(M, s, o, warm);
    return lower_impl_dyn(M, s, o, warm);
}

}  // namespace dobshape
