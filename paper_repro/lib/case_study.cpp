#include "case_study.hpp"

#include "lti/interconnect.hpp"
#include "robust/uncertainty.hpp"

namespace dobshape::paper {

//! [plant]
TransferFunction plant_tf(const PlantParameters& p) {
    const double w2 = p.wn * p.wn;
    return TransferFunction({p.k * w2}, {1.0, 2.0 * p.zeta * p.wn, w2});
}
//! [plant]

//! [weights]
// Eq. (13), coefficients exactly as printed (two significant digits).
TransferFunction w_dob1_tf() { return TransferFunction({4.5e5, 1.6e7, 1.1e11}, {1.8e6, 1.4e9, 4.6e11}); }
TransferFunction w_dob2_tf() { return TransferFunction({1.0}, {1.0}); }
TransferFunction w_x1_tf() {
    return TransferFunction({1.3e4, 1.7e11, 6.2e12, 4.5e16}, {1.0, 1.2e7, 2.1e11, 4.5e14, 4.5e13});
}
TransferFunction w_x2_tf() { return TransferFunction({1.0}, {1.0}); }
//! [weights]

//! [q_printed]
// Eq. (15) as printed.
TransferFunction q_printed_tf() {
    return TransferFunction({4.9e8, 3.1e11}, {1.0, 3.3e3, 4.7e6, 2.1e9, 3.1e11});
}
//! [q_printed]

const CaseStudy& case_study() {
    static const CaseStudy cs = [] {
        CaseStudy c;
        c.Gx = to_ss(plant_tf());
        c.Wdob1 = to_ss(w_dob1_tf());
        c.Wdob2 = to_ss(w_dob2_tf());
        c.Wx1 = to_ss(w_x1_tf());
        c.Wx2 = to_ss(w_x2_tf());
        c.G = append(c.Gx, c.Gx);
        c.W1 = append(c.Wdob1, c.Wx1);
        c.W2 = append(c.Wdob2, c.Wx2);
        return c;
    }();
    return cs;
}

SecondOrderUncertainty fig9_uncertainty(const PlantParameters& p) { return {p.k, p.wn, p.zeta, kWnVariation, kZetaVariation}; }

}  // namespace dobshape::paper
