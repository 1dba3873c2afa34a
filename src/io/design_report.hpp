#pragma once
/// \file design_report.hpp
/// \brief `dobshape report`: the design result plus data files, figures and a Markdown report.
///
/// Writes into DIR (created): result.json (as `dobshape design`), loop_shapes.dat (σ̄/σ_ min of
/// G, G_s = W2 G W1 and of the loop G K, columns: ω, G, Gs, GK), controller.dat (σ of K and
/// K∞), sensitivity.dat (σ̄ of S = (I − G K)⁻¹ and T = I − S), q.dat (|Q|, phase, SISO only),
/// step_disturbance.dat (y after a unit output step disturbance, needs sample_rate_hz:
/// the closed loop S is discretized by ZOH at the spec's rate), for SISO specs the classical DOB
/// baseline beside the loop-shaping Q: baseline.dat (|1 − Q|, |Q| of both) and, with a sample
/// rate, baseline_step.dat (both DOB loops alone after the same unit output step disturbance),
/// report.md and, if gnuplot is
/// on PATH, PNG figures. Every file goes through a temporary file and a rename.
/// Cost: one design, a few hundred frequency points per curve.
#include <ostream>
#include <string>

#include "io/spec.hpp"

namespace dobshape::io {

/// Runs the design and writes the report into out_dir; progress lines go to `progress`.
/// \throws InvalidArgument / NumericalFailure as run_design(); std::runtime_error on I/O failure.
void write_design_report(const DesignSpec& spec, const std::string& spec_path, const std::string& out_dir,
                         std::ostream& progress);

}  // namespace dobshape::io
