#pragma once
/// \file design.hpp
/// \brief The paper's design, computed once from the case study: both channels of
///        Eq. (12) and the block-diagonal G_s, with γ = 1.1 γ_min (step ④).
#include "case_study.hpp"
#include "synthesis/loop_shaping.hpp"

namespace dobshape::paper {

struct PaperDesign {
    LoopShapingDesign dob;  ///< DOB channel: G_x with W_DOB1, W_DOB2 (K = K_DOB)
    LoopShapingDesign x;    ///< feedback channel: G_x with W_x1, W_x2 (K = K_x)
    LoopShapingDesign full; ///< G = diag(G_x, G_x) with W1, W2 of Eq. (12)
};

/// Runs ncfsyn on the case study with the paper's γ factor (1.1). Computed on first use.
const PaperDesign& paper_design();

}  // namespace dobshape::paper
